"""The request checks a scenario's guidance block and a ``Transfer`` goal share (``request_checks``).

Each case gives the field's name as its caller does and the expected first problem; the values are
bounded in the message however large the input (a hostile 300-digit integer or 1 MB string).
"""

import math

import pytest
from edt_core.guidance.request_checks import MAX_SEGMENTS, free_problem, options_problem, segments_problem

SEGMENTS = [(1, None), (MAX_SEGMENTS, None), (0, "segments: must be >= 1, got 0"),
            (-3, "segments: must be >= 1, got -3"),
            (MAX_SEGMENTS + 1, f"segments: must be at most {MAX_SEGMENTS}, got {MAX_SEGMENTS + 1}")]


@pytest.mark.parametrize("segments, expected", SEGMENTS, ids=[str(s) for s, _ in SEGMENTS])
def test_segments(segments: int, expected: str | None) -> None:
    assert segments_problem(segments) == expected


FREE = [((), None), (("argp",), None), (("raan", "argp"), None),
        (("nu",), "guidance.free: unknown element 'nu' (allowed: argp, raan)"),
        (("argp", "argp"), "guidance.free: repeated element in ['argp', 'argp']")]


@pytest.mark.parametrize("free, expected", FREE, ids=["none", "argp", "both", "unknown", "repeated"])
def test_free_elements(free: tuple[str, ...], expected: str | None) -> None:
    assert free_problem(free, "guidance.free") == expected


OPTIONS = [({"mode": "precise", "law": "costate", "overdrive": math.inf}, None),
           ({"mode": "fast"}, "guidance_mode: must be one of paper, precise"),
           ({"mode": "paper", "law": "costate"}, "law: costate needs the precise guidance"),
           ({"overdrive": 0.5}, "overdrive: must be >= 1"),
           ({"overdrive": math.nan}, "overdrive: must be >= 1")]


@pytest.mark.parametrize("options, expected", OPTIONS,
                         ids=["valid", "mode", "costate on paper", "K < 1", "NaN"])
def test_guidance_options_named_as_the_caller_names_them(options: dict, expected: str | None) -> None:
    problem = options_problem(options, {"mode": "guidance_mode"})
    assert problem == expected if expected is None else problem.startswith(expected), problem


def test_hostile_values_are_quoted_bounded() -> None:
    huge = 10**300
    assert len(segments_problem(huge)) < 120
    assert len(segments_problem(10**5000)) < 120  # beyond Python's int-to-str limit: no traceback
    assert len(free_problem(["x" * 1_000_000])) < 160
