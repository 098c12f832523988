"""The law in hand: the law the guidance hands the controller, its evaluation and its checks (Eq. 11,
the mean-perigee form, the costate law), and the current controller."""
