"""Messages to the core's arrays and back, once for every node (the core never sees a message)."""

import numpy as np
from edt_core.physics.sim_time import NS_PER_S

from edt_msgs.msg import OrbitalElements


def stamp_ns(stamp) -> int:
    """A ``builtin_interfaces/Time`` as integer nanoseconds of sim time."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def elements_vector(msg: OrbitalElements) -> np.ndarray:
    """[a_km, e, i, Omega, omega, nu] (rad) of an elements message."""
    return np.array([msg.a_km, msg.e, msg.inclination_rad, msg.raan_rad, msg.argp_rad,
                     msg.true_anomaly_rad])


def state_vector(msg: OrbitalElements) -> np.ndarray:
    """The inertial state [km, km/s] of an elements message."""
    return np.array([*msg.position_km, *msg.velocity_km_s], dtype=float)
