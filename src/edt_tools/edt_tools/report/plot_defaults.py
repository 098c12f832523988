"""Defaults of the report's plots, apart from the report module (rclpy, rosbags, matplotlib), so that
the command line can show them without importing it."""

DEFAULT_MAX_POINTS = 4000
"""Points per plotted curve (``transfer_plots.envelope``); the numbers use every message [-]."""
