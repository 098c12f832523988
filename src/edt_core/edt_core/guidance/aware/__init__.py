"""The environment-aware guidance: its options, the vehicle's own drift, the law and its plan, the
power overdrive, the trims, the authority calibration and the schedule."""
