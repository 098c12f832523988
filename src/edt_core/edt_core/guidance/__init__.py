"""ROS-free flight software: the ``Guidance`` interface and ``select_guidance`` (``guidance``), the
request (``request``, ``request_checks``), and the schemes by concern: ``law`` (the law in hand and
the controller), ``paper``, ``aware``, ``costate`` and ``navigation``.

Units as in ``edt_core.physics``: km, s, kg, A, rad. Change vectors follow the paper's order
Delta = [Delta a, Delta e, Delta omega, Delta i, Delta Omega] (Eq. 14).
"""
