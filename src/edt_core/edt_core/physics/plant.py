"""The simulated plant: the vehicle's state, advanced under the tether force one interval at a time.

The state is held in inertial axes; elements are reported in the geomagnetic frame (Z along the
magnetic north pole -e_m), the frame the paper's guidance works in. For the default dipole axis
(-Z) both frames coincide. With a realistic :class:`Environment` (J2, a rotating field) the elements
are equatorial-inertial (the default dipole axis, -Z, makes the two the same frame).
"""

import math
from dataclasses import dataclass

import numpy as np

from edt_core.physics import constants, dop853
from edt_core.physics.elements import elements_to_cartesian, geomagnetic_rotation, rotated_state_elements
from edt_core.physics.environment import (
    ENV_OMEGA,
    ENV_SIZE,
    ENV_THETA0,
    Environment,
    emf_and_field,
    environment_array,
    plasma_rate_rad_s,
)
from edt_core.physics.libration import Libration, libration_emf_and_field, libration_params
from edt_core.physics.model_vectors import plant_params
from edt_core.physics.plasma_environment import (
    BareTether,
    available_current_a,
    electron_density_m3,
    supply_power_on_plasma_w,
    with_plasma,
)
from edt_core.physics.tether_circuit import (
    BOUND_PLASMA,
    clip_current,
    default_tether_resistance_ohm,
    supply_power_w,
)


@dataclass(frozen=True)
class Vehicle:
    """Vehicle parameters of the paper's examples."""

    mass_kg: float = constants.DEFAULT_MASS_KG
    tether_length_km: float = constants.DEFAULT_TETHER_LENGTH_KM
    current_limit_a: float = constants.DEFAULT_CURRENT_LIMIT_A
    tether_resistance_ohm: float | None = None
    """Tether resistance [ohm]; None: from the length (1.5 mm^2 of aluminium, 280 ohm for 15 km)."""
    power_limit_w: float = math.inf
    """Peak supply-power limit P_max [W]; inf: none (the paper)."""
    tether: BareTether | None = None
    """The bare tether as a conductor (an ionosphere's OML collection); None: the default tape."""
    drag_area_m2: float = 0.0
    """The body's drag area [m^2] (the tether's own is added from its geometry)."""
    drag_coefficient: float = 2.2
    """C_D [-] of the body and the tether."""

    @property
    def resistance_ohm(self) -> float:
        if self.tether_resistance_ohm is None:
            if self.tether is not None:
                return self.tether.resistance_ohm(self.tether_length_km)
            return default_tether_resistance_ohm(self.tether_length_km)
        return self.tether_resistance_ohm

    @property
    def conductor(self) -> BareTether:
        return BareTether() if self.tether is None else self.tether


_NO_LAW = np.zeros(5)
"""The law vector of a sampled step (the integrator reads only the held current), one array for
every step. Not marked read-only: numba would compile the integrator again for that type."""


@dataclass
class StepStats:
    """What one call of the integrator did."""

    rhs_evaluations: int
    max_abs_current_a: float
    ohmic_energy_a2s: float = 0.0
    """Integral of I^2 dt over the interval [A^2 s] (times the tether resistance: the ohmic loss)."""


class TetherPlant:
    """Cartesian two-body motion plus the tether force (Eq. 17), integrated with DOP853."""

    def __init__(self, elements: np.ndarray, vehicle: Vehicle = Vehicle(),
                 dipole_axis: tuple[float, float, float] = constants.DEFAULT_DIPOLE_AXIS,
                 rtol: float = constants.DEFAULT_RTOL, atol: float = constants.DEFAULT_ATOL,
                 t0_s: float = 0.0, environment: Environment | None = None,
                 libration: Libration | None = None) -> None:
        self.vehicle = vehicle
        self.rtol = rtol
        self.atol = atol
        self.params = plant_params(vehicle.mass_kg, vehicle.tether_length_km, vehicle.current_limit_a,
                                   dipole_axis)
        self.rotation = geomagnetic_rotation(self.params[5:8])
        r_m, v_m = elements_to_cartesian(np.asarray(elements, dtype=float),
                                         constants.MU_EARTH_KM3_S2)
        self.state = np.concatenate([self.rotation.T @ r_m, self.rotation.T @ v_m])
        self.environment = Environment() if environment is None else environment
        self.env = environment_array(self.environment, vehicle.resistance_ohm, vehicle.power_limit_w)
        """Environment vector of the integrator (``np.zeros(1)``: the paper's model), with the
        ``plasma_environment`` block after it when the environment has an ionosphere or atmosphere."""
        self.env = with_plasma(self.env, self.environment, vehicle)
        self.circuit_env = (self.env if self.env.size > 1 else
                            environment_array(self.environment, vehicle.resistance_ohm,
                                              vehicle.power_limit_w, force_realistic=True))
        self.libration = libration
        self.attitude: np.ndarray | None = None
        """With ``libration``: [pitch, roll (rad), their rates (rad/s)], integrated with the orbit."""
        if libration is not None:
            if not math.isclose(libration.masses.mass_kg, vehicle.mass_kg, rel_tol=1e-12):
                raise ValueError(f"libration: the mass distribution's total ({libration.masses.mass_kg} kg) "
                                 f"is not the vehicle's mass ({vehicle.mass_kg} kg)")
            self.params = libration_params(self.params, libration.masses)
            self.env = self.circuit_env
            self.attitude = libration.initial_attitude
        self.t_s = float(t0_s)
        self.step_size_s = 0.0
        """The integrator's step size carried to the next call (0: its own first guess) [s]."""
        self.rhs_evaluations = 0
        self.ohmic_energy_a2s = 0.0
        """Integral of I^2 dt since the start [A^2 s]."""

    def warm_up(self) -> None:
        """Run the sampled integrator and the element conversion once on a copy of the state, so
        that numba loads (or compiles) them now and not on the first control step of a flight.
        Nothing of the plant changes."""
        self._integrate(1.0, _NO_LAW, dop853.MODE_SAMPLED, 0.0)
        self.elements_of(self.state)

    def emf_v(self) -> float:
        """Motional EMF V_emf = L (v_rel x B) . e_r [V] at the current state and time (along the
        tether's u with libration)."""
        if self.attitude is not None:
            return float(libration_emf_and_field(self.full_state, self.t_s, self.params, self.env)[0])
        return float(emf_and_field(self.state, self.t_s, self.params, self.circuit_env)[0])

    @property
    def full_state(self) -> np.ndarray:
        """The integrator's state: the orbit, and with libration the attitude after it."""
        if self.attitude is None:
            return self.state
        return np.concatenate([self.state, self.attitude])

    def supply(self, current_a: float) -> tuple[float, float, int]:
        """What the vehicle's own supply delivers when asked for ``current_a`` now: (the current
        within the truth's current and power limits at the truth's V_emf and resistance [A],
        that V_emf [V] (0 on the paper's plant), the limit that set it, ``tether_circuit.BOUND_*``).

        The same clip the right-hand side applies at every stage, evaluated at the state now (with
        the ionosphere, the plasma's cap along the EMF, the supply aiding within its power limit)."""
        veh = self.vehicle
        emf = self.emf_v() if self.env.size > 1 else 0.0
        current, bound = clip_current(float(current_a), emf, veh.resistance_ohm, veh.current_limit_a,
                                      veh.power_limit_w)
        if self.env.size > ENV_SIZE:
            env = self.env
            _, bx, by, bz = emf_and_field(self.state, self.t_s, self.params, env)
            capped = available_current_a(current, self.state, self.t_s, self.params, env, ENV_SIZE,
                                         env[ENV_THETA0], env[ENV_OMEGA], plasma_rate_rad_s(env), bx, by, bz,
                                         veh.power_limit_w)
            if capped != current:
                current, bound = capped, BOUND_PLASMA
        return float(current), emf, int(bound)

    def supply_power_w(self, current_a: float, emf_v: float) -> float:
        """The power [W] the supply spends delivering ``current_a`` (:meth:`supply`'s) at the state
        now with the truth's V_emf ``emf_v``: P = I (I R - V_emf), or with the ionosphere I_end V_s
        along the EMF, the supply aiding or loading the tether
        (``plasma_environment.supply_power_on_plasma_w``)."""
        veh = self.vehicle
        if self.env.size <= ENV_SIZE:
            return float(supply_power_w(current_a, emf_v, veh.resistance_ohm))
        env = self.env
        _, bx, by, bz = emf_and_field(self.state, self.t_s, self.params, env)
        return float(supply_power_on_plasma_w(current_a, emf_v, veh.resistance_ohm, self.state, self.t_s,
                                              self.params, env, ENV_SIZE, env[ENV_THETA0], env[ENV_OMEGA],
                                              plasma_rate_rad_s(env), bx, by, bz))

    def electron_density_m3(self) -> float:
        """N_e [m^-3] of the truth's ionosphere at the state now (the density :meth:`supply` caps
        the current with); 0 without an ionosphere."""
        if self.env.size <= ENV_SIZE:
            return 0.0
        env = self.env
        return float(electron_density_m3(self.state, self.t_s, env, ENV_SIZE, env[ENV_THETA0],
                                         env[ENV_OMEGA]))

    @property
    def elements(self) -> np.ndarray:
        """Osculating geomagnetic elements ``[a_km, e, i, Omega, omega, nu]`` (angles in rad)."""
        return self.elements_of(self.state)

    def elements_of(self, state: np.ndarray) -> np.ndarray:
        """The osculating geomagnetic elements of an inertial ``state`` [km, km/s] (a measured one)."""
        return rotated_state_elements(self.rotation, state, constants.MU_EARTH_KM3_S2)

    def _integrate(self, duration_s: float, law_x: np.ndarray, mode: int, current_a: float,
                   gain: float = 1.0) -> tuple:
        """``dop853.integrate`` from the plant's state and time over ``duration_s``; the plant keeps
        nothing of it (:meth:`_advance` does)."""
        return dop853.integrate(self.full_state, self.t_s, self.t_s + duration_s, self.step_size_s, self.rtol,
                                self.atol, self.params, law_x, mode, current_a, self.rotation, gain,
                                self.env)

    def _advance(self, duration_s: float, law_x: np.ndarray, mode: int, current_a: float,
                 gain: float = 1.0) -> StepStats:
        y, self.step_size_s, nfev, max_current, energy = self._integrate(duration_s, law_x, mode,
                                                                         current_a, gain)
        if mode == dop853.MODE_SAMPLED and not self.vehicle.power_limit_w < math.inf:
            energy = current_a * current_a * duration_s  # held exactly; the quadrature only rounds
        if self.attitude is None:
            self.state = y
        else:
            self.state, self.attitude = y[:6], y[6:]
        self.t_s = self.t_s + duration_s
        self.rhs_evaluations += nfev
        self.ohmic_energy_a2s += energy
        return StepStats(nfev, max_current, energy)

    def step_sampled(self, duration_s: float, current_a: float) -> StepStats:
        """Advance ``duration_s`` asking the supply for ``current_a`` [A] (sampled mode, one control
        period). Within the current limit it is held as given; the supply's power limit pulls it in
        at every stage where P = I (I R - V_emf) would exceed P_max (:meth:`supply` at the start)."""
        return self._advance(duration_s, _NO_LAW, dop853.MODE_SAMPLED, float(current_a))

    def fly_law_mean_perigee(self, duration_s: float, law_x_a: np.ndarray, argp_ref_rad: float,
                             argp_rate_rad_s: float, t_ref_s: float, fresh: bool = True) -> StepStats:
        """Like :meth:`fly_law` (K = 1), with nu measured from the mean perigee
        omega_m(t) = argp_ref + argp_rate (t - t_ref) instead of the osculating one
        (``dop853.MODE_MEAN_PERIGEE``; the realistic guidance's law). ``fresh`` False continues
        the same law with the step size carried over (a flight split into sampling intervals)."""
        law = np.concatenate([np.asarray(law_x_a, dtype=float)[:5],
                              [argp_ref_rad - argp_rate_rad_s * t_ref_s, argp_rate_rad_s]])
        if fresh:
            self.step_size_s = 0.0
        return self._advance(duration_s, law, dop853.MODE_MEAN_PERIGEE, 0.0)

    def fly_law(self, duration_s: float, law_x_a: np.ndarray, overdrive: float = 1.0,
                fresh: bool = True) -> StepStats:
        """Advance ``duration_s`` with the law of Eq. 11 evaluated continuously, times the
        overdrive K and clipped to the limit (K = 1: the paper's law; K = inf: the sign law).

        A new law is a discontinuity of the right-hand side, so the first step is selected afresh
        (as ``solve_ivp`` does for each call); ``fresh`` False continues the same law with the step
        size carried over (a flight split into sampling intervals).
        """
        gain = float(overdrive)
        if not gain >= 1.0:
            raise ValueError(f"overdrive: must be >= 1 (inf for the sign law), got {overdrive}")
        if fresh:
            self.step_size_s = 0.0
        return self._advance(duration_s, np.asarray(law_x_a, dtype=float),
                             dop853.MODE_CONTINUOUS, 0.0, gain)
