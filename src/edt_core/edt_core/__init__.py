"""The ROS-free core of the EDT workspace, on bare floats in one unit system (km, s, rad, A, V, W, kg).

- ``edt_core.physics``: the truth's model: orbit elements, gravity (point, J2), the geomagnetic
  field (dipoles, IGRF), the tether circuit and power, the plant and its DOP853 integrator, the
  navigation sensor, sim time.
- ``edt_core.guidance``: the flight software: the paper's current law (Eqs. 11, 14-16), the segment
  schemes, the environment-aware and costate guidance, estimation, the terminal phase, the
  ``Guidance`` interface and the ``CurrentController``.

Nothing here imports rclpy, edt_msgs or any node package (tests/static/test_package_layers.py).
"""
