"""The options of the environment-aware guidance (``aware.schedule``); the elements that may be left
free (as the paper drops an uncontrollable element) are ``element_order.FREE_ELEMENTS``."""

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class AwareOptions:
    """Options of the environment-aware guidance."""

    free: tuple[str, ...] = ()
    """Target elements left free: a subset of ('argp', 'raan')."""
    n_nu: int = 96
    """Anomaly nodes of the numerical orbit average [-]."""
    grid_step_rad: float = math.radians(1.0)
    """Step of the current-limit enumeration grid (the paper's 1 deg) [rad]."""
    trims: int = 2
    """Trim segments after the main ones [-]."""
    trim_revolutions: int = 2
    """Least revolutions of a trim segment [-]."""
    power_overdrive: float = 1.5
    """Overdrive K of the main segments' law where the power limit sets the TOF
    (``power_overdrive``): the law is K times the one within both limits everywhere and is clipped
    into them; 1: never clipped (the power-aware TOF of Eq. 16 generalised) [-]."""
    shooting_iterations: int = 3
    """Chord-Newton steps of a trim's shooting (``trim_shooting.shoot_trim``); 0: the averaged law as
    it is."""
    shot_gain_cap: float = math.inf
    """A shot trim law whose largest term exceeds this times the averaged law's largest term (plus
    1 % of the current limit) is not flown: the trim is planned one revolution longer, as for a
    shot that leaves the limits (and at last flies the averaged law). For a small correction the
    shooting can answer with a law many times the averaged one that lands exactly on the model,
    whose error then scales with that current. The terminal phase sets it; inf: never [-]."""
    calibrate_authority: bool = False
    """Plan the main segments with the matrix's a and Omega rows scaled by the authority measured
    over the main segments flown (``authority_calibration``): the onboard model's field or tether
    may be off. Off by default; a flight with the closed-loop terminal phase takes it from
    ``navigation.terminal.TerminalOptions.calibrate_authority`` (off too, see there) [-]."""
    iterations: int = 30
    """Fixed-point iterations of the TOF of one solve (``aware.solve.solve_aware``) [-]."""
