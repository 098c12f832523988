"""The fit of the supply's resistance and EMF (``supply_estimate``) on synthetic telemetry made
here from a known circuit: V_s = R I - (k V_o + b). It recovers (R, k, b) from exciting data, and
stays finite, bounded and true to the data through a long stretch in which the current is a
function of the EMF alone (the bang-bang at the power limit), where a covariance-form recursive
fit winds up and diverges."""

import math

import numpy as np
import pytest
from edt_core.guidance.law.supply_estimate import LIMITS, SupplyEstimate
from numpy.testing import assert_allclose

TRUE = (290.0, 1.07, 25.0)  # R [ohm], k [-], b [V]


class _Model:
    resistance_ohm = 280.0


def _v_supply(current_a: np.ndarray, model_emf_v: np.ndarray) -> np.ndarray:
    r, k, b = TRUE
    return r * current_a - (k * model_emf_v + b)


def test_exciting_telemetry_gives_the_circuit() -> None:
    rng = np.random.default_rng(4)
    fit = SupplyEstimate(_Model())
    current = rng.uniform(-5.0, 5.0, 3000)
    emf = 1500.0 * np.sin(np.arange(3000) * 2.0 * math.pi / 580.0) + rng.normal(0.0, 50.0, 3000)
    for i, v, y in zip(current, emf, _v_supply(current, emf), strict=True):
        fit.update(np.array([i, -v, -1.0]), float(y))
    assert_allclose([fit.resistance_ohm, fit.emf_scale, fit.emf_bias_v], TRUE, rtol=1e-3)


@pytest.mark.parametrize("steps", [20_000, 100_000])
def test_a_long_unexcited_stretch_never_winds_up(steps: int) -> None:
    """Current at the power limit, a fixed function of V_emf, for ``steps`` periods after a short
    exciting start, with a part of the EMF no fit explains: the fit stays finite, within its limits,
and reproduces the telemetry to about that part."""
    rng = np.random.default_rng(9)
    fit = SupplyEstimate(_Model())
    for _ in range(200):
        i, v = rng.uniform(-5.0, 5.0), rng.uniform(-2000.0, 2000.0)
        fit.update(np.array([i, -v, -1.0]), float(_v_supply(np.array(i), np.array(v))))
    phase = np.arange(steps) * 2.0 * math.pi / 580.0
    emf = 1500.0 * np.sin(phase)
    current = 2000.0 / (280.0 * 2.0 + np.abs(emf)) * np.sign(emf)  # the band's end: I(V)
    # what no (R, k, b) explains: a model field of low degree misses harmonics along the orbit
    unexplained = 30.0 * np.sin(3.0 * phase + 0.4) + rng.normal(0.0, 2.0, steps)
    for i, v, y in zip(current, emf, _v_supply(current, emf) + unexplained, strict=True):
        fit.update(np.array([i, -v, -1.0]), float(y))
        assert np.all(np.isfinite(fit.theta))
    (r_lo, r_hi), (k_lo, k_hi), b_max = LIMITS
    assert r_lo * 280.0 <= fit.resistance_ohm <= r_hi * 280.0
    assert k_lo <= fit.emf_scale <= k_hi and abs(fit.emf_bias_v) <= b_max
    predicted = fit.resistance_ohm * current - (fit.emf_scale * emf + fit.emf_bias_v)
    assert np.max(np.abs(predicted - _v_supply(current, emf))) < 60.0  # volts, of some 1,500
