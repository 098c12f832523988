"""ROS-free plant core: two-body motion under the electrodynamic-tether force.

Unit system of the whole core (``edt_core.physics`` and ``edt_core.guidance``): km, s, kg, A, T and rad.
In these units the tether acceleration L I (e_r x B) / m comes out in km/s^2 with L in km, because
the factor 1000 of L in m cancels the factor 1000 of m/s^2 in km/s^2.
"""
