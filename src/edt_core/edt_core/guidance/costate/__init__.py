"""The costate guidance: the least-time-of-flight LP and the main-segment planner on its costates."""
