"""The numbers of a transfer report, from a recorded bag: the final errors (the bag's last elements
minus the target of the laws, or on a J2 truth its mean elements against the moving target, as
``edt transfer``), the run's parameters read from the law and elements messages, and the laws."""

import math
from dataclasses import dataclass, field

import numpy as np
from edt_core.guidance.onboard_model import PlantModel
from edt_core.guidance.target import Target, element_errors
from edt_ros.environment_parameters import ENVIRONMENT_PARAMETERS, onboard_from_parameters

from edt_tools.bag_io.reader import BagContents
from edt_tools.flight import truth_errors

ELEMENT_ROWS = (
    # key, label, unit, format, scale from the message's units
    ("a_km", "a", "km", "{:.4f}", 1.0),
    ("e", "e", "-", "{:.6f}", 1.0),
    ("i_deg", "i", "deg", "{:.5f}", math.degrees(1.0)),
    ("raan_deg", "Ω", "deg", "{:.5f}", math.degrees(1.0)),
    ("argp_deg", "ω", "deg", "{:.4f}", math.degrees(1.0)),
)
OPTIONAL_LAW_FIELDS = ("guidance_mode", "overdrive")
"""CurrentLaw fields shown when the bag's messages have them."""
COEFFICIENTS = ("X1 (DC)", "X2 cos ν", "X3 sin ν", "X4 cos 2u", "X5 sin 2u")


class ReportError(RuntimeError):
    """The bag cannot be reported (no elements, unreadable)."""


@dataclass
class Summary:
    """The numbers of ``summary.md``; angles in degrees, errors final minus target."""

    bag: str
    title: str
    topics: dict[str, str]
    message_counts: dict[str, int]
    frame_id: str
    control_period_s: float | None
    steps: int
    t0_s: float
    flight_time_s: float
    initial: dict[str, float]
    final: dict[str, float]
    target: dict[str, float] | None
    error: dict[str, float] | None
    segments: int
    current_limit_a: float | None
    max_abs_current_a: float
    saturated_steps: int
    steps_without_law: int
    final_index: int = -1
    """Index of the final elements message in the bag (see :func:`final_index`)."""
    steps_after_end: int = 0
    """Control steps recorded after the final state (0 A, no law), not part of the transfer."""
    laws: list[dict] = field(default_factory=list)
    node_parameters: dict[str, dict] = field(default_factory=dict)
    error_kind: str = "osculating"
    """``osculating`` (final - target), or with the run's parameters of a J2 truth ``mean`` (the
    truth's mean elements against the target moved with its J2 drift), as ``edt transfer``."""

    def to_json(self) -> dict:
        return dict(self.__dict__)


def _elements_deg(el: np.ndarray) -> dict[str, float]:
    return {key: float(el[k]) * scale for k, (key, _l, _u, _f, scale) in enumerate(ELEMENT_ROWS)}


def _stamp_s(t) -> float:
    return t.sec + t.nanosec * 1e-9


def final_index(bag: BagContents) -> int:
    """Index of the transfer's final elements message: the state after the last command of an
    active law. Normally the bag's last elements message; when the controller timed out waiting
    for the end-of-transfer law and commanded 0 A, the plant flew extra steps after the end, which
    this excludes."""
    last = len(bag.elements) - 1
    if not len(bag.current_step) or not np.any(bag.law_active):
        return last
    after = bag.current_step[bag.law_active][-1] + 1
    match = np.nonzero(bag.elements_step == after)[0]
    return int(match[-1]) if len(match) else last


def true_elements(bag: BagContents, k: int, bag_path: str) -> tuple[np.ndarray, np.ndarray]:
    """The truth's (elements, inertial state) at the step of elements message ``k``: that message,
    or with a navigation sensor (``elements`` the measurement) the ``elements_truth`` message of
    its step."""
    if not len(bag.truth_elements):
        return bag.elements[k], bag.elements_state[k]
    match = np.nonzero(bag.truth_step == bag.elements_step[k])[0]
    if not len(match):
        raise ReportError(f"{bag_path}: elements_truth has no message of step {int(bag.elements_step[k])}")
    return bag.truth_elements[match[-1]], bag.truth_state[match[-1]]


def truth_of(node_parameters: dict[str, dict]) -> tuple[PlantModel, bool] | None:
    """The truth's model and whether its gravity has J2, from the run's plant parameters (None
    without them: the errors are then the osculating ones)."""
    p = node_parameters.get("plant")
    if not p or any(spec.name not in p for spec in ENVIRONMENT_PARAMETERS):
        return None
    return onboard_from_parameters(p).model, p["env_gravity"] == "j2"


def summarize(bag: BagContents, bag_path: str, title: str = "",
              node_parameters: dict[str, dict] | None = None) -> Summary:
    if len(bag.elements) == 0:
        raise ReportError(f"{bag_path}: no elements messages")
    active = [law for law in bag.laws if law.active]
    t0 = _stamp_s(active[0].segment_start) if active else float(bag.elements_t_s[0])
    first_k = int(np.searchsorted(bag.elements_t_s, t0 - 1e-9))
    first_k = min(first_k, len(bag.elements) - 1)
    final_k = final_index(bag)
    final, final_state = true_elements(bag, final_k, bag_path)
    target = error = None
    kind = truth_errors.OSCULATING
    if active:
        last = active[-1]
        tgt = np.array([last.target_a_km, last.target_e, last.target_inclination_rad,
                        last.target_raan_rad, last.target_argp_rad])
        truth = truth_of(node_parameters or {})
        if truth is None:
            err = element_errors(final, Target(tgt))
        else:  # the rule of edt simulate and edt transfer (mean elements on a J2 truth)
            kind, err = truth_errors.errors_on(*truth, tgt, t0, final, final_state,
                                               float(bag.elements_t_s[final_k]))
        target = _elements_deg(tgt)
        error = _elements_deg(err)
    laws = []
    for law in active:
        entry = {"segment": int(law.segment_index) + 1, "t_start_s": _stamp_s(law.segment_start) - t0,
                 "duration_s": float(law.segment_duration_s), "tof_s": float(law.tof_s),
                 "X_A": [float(x) for x in law.x_a]}
        for name in OPTIONAL_LAW_FIELDS:  # fields newer bags carry
            if hasattr(law, name):
                value = getattr(law, name)
                entry[name] = value if isinstance(value, str) else float(value)
        laws.append(entry)
    periods = np.unique(bag.control_period_s) if len(bag.control_period_s) else np.zeros(0)
    counts = {topic: (len(bag.elements) if kind == "OrbitalElements" else
                      len(bag.current_a) if kind == "TetherCurrent" else len(bag.laws))
              for kind, topic in bag.topics.items()}
    return Summary(
        bag=str(bag_path), title=title, topics=dict(bag.topics), message_counts=counts,
        frame_id=bag.frame_id, control_period_s=float(periods[0]) if len(periods) == 1 else None,
        steps=int(bag.elements_step[final_k] - bag.elements_step[first_k]), t0_s=t0,
        flight_time_s=float(bag.elements_t_s[final_k]) - t0,
        steps_after_end=int(np.count_nonzero(bag.current_step >= bag.elements_step[final_k])),
        final_index=final_k,
        initial=_elements_deg(true_elements(bag, first_k, bag_path)[0]), final=_elements_deg(final),
        error_kind=kind,
        target=target,
        error=error, segments=int(active[-1].segment_count) if active else 0,
        current_limit_a=float(active[-1].current_limit_a) if active else None,
        max_abs_current_a=float(np.max(np.abs(bag.current_a))) if len(bag.current_a) else 0.0,
        saturated_steps=int(np.count_nonzero(bag.saturated)),
        steps_without_law=int(np.count_nonzero(~bag.law_active)),
        laws=laws, node_parameters=node_parameters or {})
