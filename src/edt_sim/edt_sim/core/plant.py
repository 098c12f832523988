"""The simulated plant: the vehicle's state, advanced under the tether force one interval at a time.

The state is held in inertial axes; elements are reported in the geomagnetic frame (Z along the
magnetic north pole -e_m), the frame the paper's guidance works in. For the default dipole axis
(-Z) both frames coincide.
"""

from dataclasses import dataclass

import numpy as np

from edt_sim.core import constants, dop853
from edt_sim.core.elements import cartesian_to_elements, elements_to_cartesian, geomagnetic_rotation


@dataclass(frozen=True)
class Vehicle:
    """Vehicle parameters of the paper's examples."""

    mass_kg: float = constants.DEFAULT_MASS_KG
    tether_length_km: float = constants.DEFAULT_TETHER_LENGTH_KM
    current_limit_a: float = constants.DEFAULT_CURRENT_LIMIT_A


@dataclass
class StepStats:
    """What one call of the integrator did."""

    rhs_evaluations: int
    max_abs_current_a: float


class TetherPlant:
    """Cartesian two-body motion plus the tether force (Eq. 17), integrated with DOP853."""

    def __init__(self, elements: np.ndarray, vehicle: Vehicle = Vehicle(),
                 dipole_axis: tuple[float, float, float] = constants.DEFAULT_DIPOLE_AXIS,
                 rtol: float = constants.DEFAULT_RTOL, atol: float = constants.DEFAULT_ATOL,
                 t0_s: float = 0.0) -> None:
        axis = np.asarray(dipole_axis, dtype=float)
        axis = axis / np.linalg.norm(axis)
        self.vehicle = vehicle
        self.rtol = rtol
        self.atol = atol
        self.rotation = geomagnetic_rotation(axis)
        self.params = np.array([constants.MU_EARTH_KM3_S2, constants.MU_MAGNETIC_T_KM3,
                                vehicle.tether_length_km, vehicle.mass_kg,
                                vehicle.current_limit_a, *axis])
        r_m, v_m = elements_to_cartesian(np.asarray(elements, dtype=float),
                                         constants.MU_EARTH_KM3_S2)
        self.state = np.concatenate([self.rotation.T @ r_m, self.rotation.T @ v_m])
        self.t_s = float(t0_s)
        self._h_s = 0.0
        self.rhs_evaluations = 0

    @property
    def elements(self) -> np.ndarray:
        """Osculating geomagnetic elements ``[a_km, e, i, Omega, omega, nu]`` (angles in rad)."""
        return cartesian_to_elements(self.rotation @ self.state[:3], self.rotation @ self.state[3:],
                                     constants.MU_EARTH_KM3_S2)

    def _advance(self, duration_s: float, law_x: np.ndarray, mode: int, current_a: float) -> StepStats:
        t1 = self.t_s + duration_s
        y, self._h_s, nfev, max_current = dop853.integrate(
            self.state, self.t_s, t1, self._h_s, self.rtol, self.atol, self.params, law_x, mode,
            current_a, self.rotation)
        self.state = y
        self.t_s = t1
        self.rhs_evaluations += nfev
        return StepStats(nfev, max_current)

    def step_sampled(self, duration_s: float, current_a: float) -> StepStats:
        """Advance ``duration_s`` holding ``current_a`` [A] constant (sampled mode, one control period).

        The current is used as given; limiting it is the controller's job.
        """
        return self._advance(duration_s, np.zeros(5), dop853.MODE_SAMPLED, float(current_a))

    def fly_law(self, duration_s: float, law_x_a: np.ndarray) -> StepStats:
        """Advance ``duration_s`` with the law of Eq. 11 evaluated continuously, clipped to the limit.

        A new law is a discontinuity of the right-hand side, so the first step is selected afresh
        (as ``solve_ivp`` does for each call).
        """
        self._h_s = 0.0
        return self._advance(duration_s, np.asarray(law_x_a, dtype=float),
                             dop853.MODE_CONTINUOUS, 0.0)
