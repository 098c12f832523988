"""``edt transfer``'s result: the graph's answer (the ``Transfer`` result, the laws and the truth's
final elements) as the JSON ``edt simulate`` writes, plus the graph's own figures; and whether
the flight ended as a transfer that has a result (:func:`check_flown`).

The accuracy is measured on the truth: the plant's final elements (with navigation its
``elements_truth``, the flight software's being the measured ones), never the flight software's.
"""

from pathlib import Path

import numpy as np
from edt_core.guidance.request import LawKind
from edt_core.physics.sim_time import NS_PER_S
from edt_ros.message_conversions import elements_vector, stamp_ns, state_vector

from edt_msgs.action import Transfer
from edt_tools.flight import result_format, truth_errors
from edt_tools.graph.processes import Graph, last_error_line
from edt_tools.graph.transfer_errors import TransferError
from edt_tools.inputs.scenario import Scenario

FLOWN_TO_THE_END = (Transfer.Result.SUCCESS, Transfer.Result.MISSED)
"""The result codes of a transfer flown to its end: it has final elements and a result."""


def flown(result: Transfer.Result) -> bool:
    return result.error_code in FLOWN_TO_THE_END


def check_flown(result: Transfer.Result, codes: dict[str, int], graph: Graph) -> None:
    """A :class:`TransferError` unless ``result`` is of a transfer flown to its end and every
    node process exited with code 0 (``codes``), naming the first one that did not."""
    if not flown(result):
        raise TransferError(f"transfer failed (error code {result.error_code}): {result.message}")
    bad = {n: c for n, c in codes.items() if c != 0}
    if bad:
        name, code = next(iter(bad.items()))
        raise TransferError(f"node {name} exited with code {code}: "
                            f"{last_error_line(graph.nodes[name].log_path)}")


def laws_json(active: list) -> list[dict]:
    """The active ``CurrentLaw`` messages, in order, as ``edt simulate``'s ``laws``."""
    return [{"t_start_s": stamp_ns(law.segment_start) / NS_PER_S, "duration_s": law.segment_duration_s,
             "tof_s": law.tof_s, "X_A": list(law.x_a), "law": law.law_kind or LawKind.EQ11,
             "costates": list(law.costates)} for law in active]


def transfer_json(scenario: Scenario, segments: int, control_period_s: float, result, laws: list,
                  truth_final, restarts: dict[str, int], wall_s: float, bag: Path | None) -> dict:
    """The JSON of a flown transfer: ``result`` (a ``Transfer.Result`` flown to its end), every
    ``CurrentLaw`` received (``laws``), the truth's final ``OrbitalElements`` (``truth_final``),
    the guidance's ``restarts`` and the wall time of the flight [s]."""
    fe = truth_final
    final = elements_vector(fe)
    kind, errors = truth_errors.final_errors(scenario, final, state_vector(fe),
                                             stamp_ns(fe.header.stamp) / NS_PER_S)
    data = result_format.base_json(scenario, segments, control_period_s)
    data.update(result_format.guidance_json(scenario.options))
    active = [law for law in laws if law.active]
    data["laws"] = laws_json(active)
    data["X_A"] = list(active[0].x_a) if active else []
    data["tof_s"] = result.flight_time_s
    if restarts.get("guidance") and active:  # from the first goal's start, not the resent one's
        data["tof_s"] = (stamp_ns(fe.header.stamp) - stamp_ns(active[0].segment_start)) / NS_PER_S
    data["final"] = result_format.elements_json(final)
    data["error"] = result_format.errors_json(errors)
    data["error_kind"] = kind
    if scenario.navigation is not None:  # what the flight software believed (its estimate)
        data["estimated_error"] = result_format.errors_json(
            np.array([result.error_a_km, result.error_e, result.error_inclination_rad, result.error_raan_rad,
                      result.error_argp_rad]))
    data["max_abs_current_A"] = result.max_abs_current_a
    missed = result.error_code == Transfer.Result.MISSED
    data["missed"] = result.message.removeprefix("missed: ") if missed else None
    data["wall_s"] = wall_s
    steps = int(round(data["tof_s"] / control_period_s))
    data["restarts"] = dict(restarts)
    data["bag"] = str(bag) if bag is not None else None
    data["power"] = None if bag is None else supply_json(bag, scenario)
    data["steps"] = steps
    data["steps_per_s"] = steps / wall_s if wall_s > 0 else None
    return data


def supply_json(bag: Path, scenario: Scenario) -> dict | None:
    """The truth's supply figures of the recorded flight (None if the bag has no such field)."""
    from edt_tools.bag_io.reader import read_bag
    from edt_tools.flight.realistic_result import supply_figures

    powers = read_bag(bag, raw=False).supply_power_w
    return supply_figures(powers, scenario.vehicle.power_limit_w) if powers.size else None
