"""The scenario's ``navigation:`` block: the sensor between the truth and the flight software.

Format (every key optional; without the block the flight software sees the truth)::

    navigation: {position_sigma_m: 10, velocity_sigma_m_s: 0.05, period_s: 10,
                 position_bias_m: 0, dropout_probability: 0, seed: 1, propagation: kepler}

Sigmas are per axis (default GPS-grade); the bias is added to every position axis; a fix is lost
with ``dropout_probability``; between fixes the flight software propagates the last one on a Kepler
orbit (``kepler``) or holds it (``hold``). Errors are ValueError naming ``navigation.<key>``.
"""

from typing import Any

from edt_core.bounded_text import bounded_repr
from edt_core.physics.navigation import PROPAGATIONS, NavigationConfig

from edt_tools.inputs.limits import check_range, finite_number

MAX_SEED = 2**63 - 1
BOUNDS: dict[str, tuple[tuple[float, float], str]] = {
    "position_sigma_m": ((0.0, 1.0e6), "m"),
    "velocity_sigma_m_s": ((0.0, 1.0e3), "m/s"),
    "period_s": ((1.0e-3, 1.0e5), "s"),
    "position_bias_m": ((-1.0e6, 1.0e6), "m"),
    "dropout_probability": ((0.0, 0.99), ""),
}
KEYS: set[str] = set(BOUNDS) | {"seed", "propagation"}


def navigation_from_dict(block: Any) -> NavigationConfig:
    """The validated ``navigation:`` mapping (missing keys take the defaults)."""
    if not isinstance(block, dict):
        raise ValueError(f"navigation: must be a mapping, got {type(block).__name__}")
    unknown = sorted(set(block) - KEYS, key=str)
    if unknown:
        name = unknown[0] if isinstance(unknown[0], str) else bounded_repr(unknown[0])
        raise ValueError(f"navigation.{name}: unknown key "
                         f"(allowed: {', '.join(sorted(KEYS))})")
    values: dict[str, Any] = {}
    for key, (bounds, unit) in BOUNDS.items():
        if key in block:
            value = finite_number(block[key], f"navigation.{key}")
            check_range(value, bounds, f"navigation.{key}", unit)
            values[key] = value
    if "seed" in block:
        seed = block["seed"]
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
            raise ValueError(f"navigation.seed: must be an integer in [0, 2^63 - 1], "
                             f"got {bounded_repr(seed)}")
        values["seed"] = seed
    if "propagation" in block:
        value = block["propagation"]
        if not isinstance(value, str) or value not in PROPAGATIONS:
            raise ValueError(f"navigation.propagation: must be one of {', '.join(PROPAGATIONS)}, "
                             f"got {bounded_repr(value)}")
        values["propagation"] = value
    return NavigationConfig(**values)
