"""The librating tether in a graph's bag (``edt report``; docs/libration.md): the figures and the
section of ``summary.md``.

Everything comes from what the bag holds: the pitch and roll of each step's ``LibrationState``
(what the flight software saw: the attitude sensor's measurement with a navigation sensor, the
truth's attitude without), the command the controller flew (``TetherCurrent.current_a``, shaped),
and from the controller's ``/diagnostics`` statuses the envelope's limits and the share of the
law's current withheld so far (``pitch_limit_deg``, ``roll_limit_deg``, ``withheld_share``). Without
those statuses the envelope is the run's controller parameters (``--run-dir``), and the share is
not known.
"""

import math
from dataclasses import dataclass

import numpy as np

from edt_tools.bag_io.health import Health
from edt_tools.bag_io.reader import BagContents
from edt_tools.bag_io.steps import first_of_each_step
from edt_tools.report.libration_plot import LibrationDrawing

CONTROLLER = "current_controller"
"""The name (last part) of the controller node whose statuses carry the envelope's values."""
PERCENTILE = 99.0
"""The percentile of |pitch| and |roll| over the steps in the summary [%]."""


@dataclass
class LibrationFigures:
    attitude: str
    """``measured`` (the attitude sensor's, with a navigation sensor) or ``truth``."""
    steps: int
    """Steps with a LibrationState (a re-published step counted once)."""
    max_abs_pitch_deg: float
    max_abs_roll_deg: float
    p99_abs_pitch_deg: float
    p99_abs_roll_deg: float
    envelope_deg: tuple[float, float] | None
    envelope_from: str
    """Where the limits come from: ``/diagnostics``, the run's parameters, or ``none``."""
    inside_envelope: bool | None
    withheld_share: float | None
    """The controller's last ``withheld_share``; None without its statuses."""

    def to_json(self) -> dict:
        out = dict(self.__dict__)
        out["envelope_deg"] = None if self.envelope_deg is None else list(self.envelope_deg)
        return out


@dataclass(frozen=True)
class LibrationRows:
    """What the figures and the drawing read of the bag's libration (:func:`libration_rows`)."""

    first: np.ndarray
    """Index of each step's first LibrationState (a re-published step counted once)."""
    statuses: list
    """The statuses with the envelope's values of the controller of the bag's graph (the
    namespace of its LibrationState topic), in the order recorded."""


def libration_rows(bag: BagContents, health: Health | None) -> LibrationRows | None:
    """The bag's libration steps and envelope statuses (None without a LibrationState topic)."""
    if "LibrationState" not in bag.topics or not len(bag.libration_step):
        return None
    node = bag.topics["LibrationState"].rsplit("/", 1)[0] + "/" + CONTROLLER
    statuses = [] if health is None else health.statuses
    return LibrationRows(first_of_each_step(bag.libration_step),
                         [s for s in statuses if s.node == node and "withheld_share" in s.values])


def _envelope_of_parameters(node_parameters: dict[str, dict]) -> tuple[float, float] | None:
    p = node_parameters.get(CONTROLLER) or {}
    pitch, roll = p.get("envelope_pitch_limit_rad", 0.0), p.get("envelope_roll_limit_rad", 0.0)
    return (math.degrees(pitch), math.degrees(roll)) if pitch and roll else None


def libration_figures(bag: BagContents, rows: LibrationRows,
                      node_parameters: dict[str, dict]) -> LibrationFigures:
    """The figures of the bag's libration."""
    angles = np.abs(np.degrees(bag.libration[rows.first, :2]))
    statuses = rows.statuses
    if statuses:
        last = statuses[-1].values
        envelope = (float(last["pitch_limit_deg"]), float(last["roll_limit_deg"]))
        where, withheld = "/diagnostics", float(last["withheld_share"])
    else:
        envelope, withheld = _envelope_of_parameters(node_parameters), None
        where = "none" if envelope is None else "run parameters"
    max_pitch, max_roll = (float(v) for v in angles.max(axis=0))
    return LibrationFigures(
        attitude="measured" if len(bag.truth_step) else "truth", steps=len(angles),
        max_abs_pitch_deg=max_pitch, max_abs_roll_deg=max_roll,
        p99_abs_pitch_deg=float(np.percentile(angles[:, 0], PERCENTILE)),
        p99_abs_roll_deg=float(np.percentile(angles[:, 1], PERCENTILE)),
        envelope_deg=envelope, envelope_from=where,
        inside_envelope=(None if envelope is None
                         else bool(max_pitch <= envelope[0] and max_roll <= envelope[1])),
        withheld_share=withheld)


ATTITUDE_LABELS = {"measured": "measured by the attitude sensor", "truth": "the truth's attitude"}


def libration_drawing(bag: BagContents, rows: LibrationRows, f: LibrationFigures,
                      t0_s: float) -> LibrationDrawing:
    """The bag's libration as the report draws it (``libration_plot.draw_libration``)."""
    first = rows.first
    steps = bag.libration_step[first]
    el_first = first_of_each_step(bag.elements_step)
    t_of_step = dict(zip(bag.elements_step[el_first].tolist(), bag.elements_t_s[el_first].tolist(),
                         strict=True))
    t_h = (np.array([t_of_step.get(int(k), np.nan) for k in steps]) - t0_s) / 3600.0
    pitch, roll = np.degrees(bag.libration[first, 0]), np.degrees(bag.libration[first, 1])
    cmd = first_of_each_step(bag.current_step)
    statuses = rows.statuses
    withheld = None
    if statuses:
        withheld = (np.array([s.t_ns * 1e-9 for s in statuses]) - t0_s) / 3600.0, \
            np.array([float(s.values["withheld_share"]) for s in statuses])
    share = "n/a" if f.withheld_share is None else f"{100.0 * f.withheld_share:.1f} %"
    return LibrationDrawing(
        t_h=t_h, pitch_deg=pitch, roll_deg=roll, envelope_deg=f.envelope_deg,
        attitude_label=f.attitude,
        title=(f"LibrationState ({ATTITUDE_LABELS[f.attitude]}): max |pitch| {f.max_abs_pitch_deg:.2f} deg, "
               f"max |roll| {f.max_abs_roll_deg:.2f} deg; law's current withheld {share}"),
        currents=[("commanded (shaped)", (bag.current_t_s[cmd] - t0_s) / 3600.0, bag.current_a[cmd],
                   "tab:blue")],
        withheld=withheld)


def _num(value: float | None, fmt: str) -> str:
    return "n/a" if value is None else fmt.format(value)


def libration_markdown(f: LibrationFigures, image: str) -> str:
    """The ``Libration`` section of ``summary.md``."""
    env = f.envelope_deg
    lines = ["", "## Libration", "",
             f"Pitch and roll of each step's `LibrationState` ({ATTITUDE_LABELS[f.attitude]}; "
             f"{f.steps} steps), the envelope (from {f.envelope_from}) and the share of the law's current "
             "the controller withheld (its last `withheld_share` on /diagnostics).", "",
             "| figure | value |", "|---|---:|",
             f"| max abs(pitch) [deg] | {f.max_abs_pitch_deg:.3f} |",
             f"| max abs(roll) [deg] | {f.max_abs_roll_deg:.3f} |",
             f"| p{PERCENTILE:g} abs(pitch) [deg] | {f.p99_abs_pitch_deg:.3f} |",
             f"| p{PERCENTILE:g} abs(roll) [deg] | {f.p99_abs_roll_deg:.3f} |",
             f"| envelope pitch, roll [deg] | {'n/a' if env is None else f'{env[0]:g}, {env[1]:g}'} |",
             f"| inside the envelope | {'n/a' if f.inside_envelope is None else f.inside_envelope} |",
             f"| law's current withheld | {_num(f.withheld_share, '{:.4f}')} |",
             "", f"![libration]({image})"]
    return "\n".join(lines) + "\n"
