"""The paper's three examples (Eqs. 18-29) flown end to end in continuous mode.

The printed laws and times of flight are compared digit by digit (to their rounding); the final
errors within the short-period bands of ``paper_bands``. Run with ``-s`` to see the table.
"""

import numpy as np
import pytest
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario
from numpy.testing import assert_allclose
from support.paper_bands import (
    ERRATA_HALF_AMPLITUDE,
    NAMES,
    PAPER,
    TO_PRINTED,
    Flown,
    half_amplitude,
    verdict,
)


@pytest.fixture(scope="module")
def flights() -> dict[tuple[str, int], Flown]:
    out = {}
    for name in ("orbit_raising", "inclination_change", "landsat"):
        scenario = load_scenario(name=name)
        for segments in (1, 5):
            result = fly(scenario, segments=segments)
            out[(name, segments)] = Flown(scenario, result, result.errors * TO_PRINTED,
                                          half_amplitude(scenario, result))
    return out


# First laws (Eqs. 19, 23, 28) and TOFs: (X1..X5 [A], TOF [h], TOF tolerance [min])
FIRST_LAW = {
    "orbit_raising": ((1.65, -0.04, -0.02, -3.31, 0.0), 58 + 10 / 60, 2.0),
    "inclination_change": ((0.0, -0.01, 0.02, 4.98, 0.0), 803 + 32 / 60, 35.0),  # paper notes: 804 h 01
    "landsat": ((-0.43, 0.0, -0.03, 0.90, 4.45), 825 + 2 / 60, 2.0),
}


@pytest.mark.parametrize("name", list(FIRST_LAW))
def test_first_law_and_tof(flights: dict, name: str) -> None:
    printed_x, printed_tof_h, tof_tol_min = FIRST_LAW[name]
    law = flights[(name, 1)].result.laws[0]
    assert_allclose(law.x_a, printed_x, rtol=0, atol=0.011, err_msg=name)
    tof_h = law.tof_s / 3600.0
    assert abs(tof_h - printed_tof_h) * 60.0 <= tof_tol_min, \
        f"{name}: TOF {tof_h:.4f} h vs printed {printed_tof_h:.4f} h"
    assert_allclose(flights[(name, 1)].result.flight_time_s, law.tof_s, rtol=1e-12, err_msg=name)
    assert_allclose(flights[(name, 5)].result.laws[0].x_a, law.x_a, rtol=1e-12, err_msg=name)


def test_inclination_tof_is_the_matrix_value(flights: dict) -> None:
    """docs/paper_notes.md: with the paper's A this TOF is 804 h 01 min (0.06 % above the printed value)."""
    tof_min = flights[("inclination_change", 1)].result.laws[0].tof_s / 60.0
    assert abs(tof_min - (804 * 60 + 1)) <= 1.0, f"{tof_min / 60:.4f} h"


def test_orbit_raising_segments_are_roughly_12_h_apart(flights: dict) -> None:
    """The paper: five calculations of the law "spaced out roughly 12 h apart" over the printed TOF
    (58 h 10 min, Eq. 20): the first segment is a fifth of it, each within 12 h +- 1 h, and the
    segments add up to the flight."""
    flown = flights[("orbit_raising", 5)].result
    durations_h = np.array([law.duration_s / 3600.0 for law in flown.laws])
    printed_tof_h, tof_tol_min = FIRST_LAW["orbit_raising"][1:]
    assert len(durations_h) == 5
    assert abs(durations_h[0] - printed_tof_h / 5.0) * 60.0 <= tof_tol_min / 5.0, durations_h
    assert np.all(np.abs(durations_h - 12.0) <= 1.0), f"segment durations {durations_h} h"
    assert_allclose(durations_h.sum(), flown.flight_time_s / 3600.0, rtol=1e-9)


def _table(flights: dict) -> str:
    lines = ["", f"{'case':<24}{'element':<13}{'ours':>12}{'paper':>12}{'h':>11}{'|d|/2h':>8}"
                 f"  verdict"]
    for key, paper in PAPER.items():
        flown = flights[key]
        for k in range(5):
            ours, printed, h = flown.errors[k], paper.values[k], flown.half_amplitude[k]
            lines.append(f"{key[0] + ' x' + str(key[1]):<24}{NAMES[k]:<13}{ours:>12.5g}"
                         f"{printed:>12.5g}{h:>11.3g}{abs(ours - printed) / (2 * h):>8.2f}"
                         f"  {verdict(key, k, ours, h)}")
    return "\n".join(lines)


@pytest.mark.parametrize("key", list(PAPER), ids=lambda k: f"{k[0]}-{k[1]}seg")
def test_final_errors_within_short_period_bands(flights: dict, key: tuple[str, int]) -> None:
    flown = flights[key]
    paper = PAPER[key]
    if key == next(iter(PAPER)):
        print(_table(flights))
    for k in range(5):
        ours, printed, h = flown.errors[k], paper.values[k], flown.half_amplitude[k]
        case = f"{key} {paper.equation} {NAMES[k]}: ours {ours:.5g}, paper {printed:.5g}, h {h:.3g}"
        assert np.isfinite(ours) and np.isfinite(h) and h > 0.0, case
        assert verdict(key, k, ours, h) != "FAIL", case


def test_orbit_raising_half_amplitudes_match_errata(flights: dict) -> None:
    h = flights[("orbit_raising", 5)].half_amplitude
    ratio = h / ERRATA_HALF_AMPLITUDE
    assert np.all((ratio >= 1 / 1.5) & (ratio <= 1.5)), \
        f"h {h} vs ERRATA {ERRATA_HALF_AMPLITUDE} (ratio {ratio})"


def test_multi_segment_improves_the_changed_element(flights: dict) -> None:
    """Fig. 2's point: re-planning shrinks the error of the element being changed."""
    for name, k in (("orbit_raising", 0), ("inclination_change", 2)):
        one, five = flights[(name, 1)].errors[k], flights[(name, 5)].errors[k]
        assert abs(five) < 0.25 * abs(one), f"{name} {NAMES[k]}: 1 seg {one}, 5 seg {five}"
