"""The parameter vector of the numba core (``dop853``, ``environment``), built in one place.

``params`` = [mu_E [km^3/s^2], mu_m [T km^3], tether length [km], mass [kg], current limit [A],
e_m (3, the dipole's unit axis)]; the environment vector is :func:`environment.environment_array`.
"""

import numpy as np

from edt_core.physics import constants


def plant_params(mass_kg: float, tether_length_km: float, current_limit_a: float,
                 dipole_axis: tuple[float, float, float] = constants.DEFAULT_DIPOLE_AXIS) -> np.ndarray:
    """The ``params`` vector of a vehicle; ``dipole_axis`` is made a unit vector."""
    axis = np.asarray(dipole_axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    return np.array([constants.MU_EARTH_KM3_S2, constants.MU_MAGNETIC_T_KM3, tether_length_km, mass_kg,
                     current_limit_a, *axis])
