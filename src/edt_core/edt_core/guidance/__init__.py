"""ROS-free guidance core: the orbit-averaged matrix, the current law and the segment scheme.

Units as in ``edt_core.physics``: km, s, kg, A, rad. Change vectors follow the paper's order
Delta = [Delta a, Delta e, Delta omega, Delta i, Delta Omega] (Eq. 14).
"""
