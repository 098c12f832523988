"""Orchestration of the ROS 2 node graph: processes, parameter overlays, goals, recorder."""
