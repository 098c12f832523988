"""The flight software as one: the guidance and the controller assembled on the onboard model, and
an action goal made the guidance's request."""
