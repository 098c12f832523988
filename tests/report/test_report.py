"""``edt report`` and ``edt transfer --report``: the files, the numbers, the speed on a long bag."""

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from edt_core.guidance.target import Target, element_errors
from edt_tools.bag_io.reader import read_bag
from edt_tools.report.transfer_plots import envelope
from edt_tools.report.transfer_report import write_report
from graph_runner import ROOT, GraphRun, run_transfer
from synthetic_bag import write_synthetic_bag

PNG = b"\x89PNG\r\n\x1a\n"
IMAGES = ("elements.png", "current.png", "current_closeup.png", "law.png")
KEYS = ("a_km", "e", "i_deg", "raan_deg", "argp_deg")
LABELS = {"a": "a_km", "e": "e", "i": "i_deg", "Ω": "raan_deg", "ω": "argp_deg"}
DEG = math.degrees(1.0)


@pytest.fixture(scope="module")
def flight(tmp_path_factory: pytest.TempPathFactory) -> tuple[GraphRun, Path]:
    """orbit_raising, 1 segment at 60 s (about 3,500 steps) through the composed graph (the report
    reads the bag, whatever process the nodes ran in), with --report."""
    tmp = tmp_path_factory.mktemp("report_flight")
    report = tmp / "report"
    run = run_transfer(tmp, "orbit_raising", 1, 60.0, extra=["--report", str(report), "--compose"])
    assert run.returncode == 0, f"edt transfer --report exited {run.returncode}: {run.stderr[-3000:]}"
    return run, report


def summary_table(text: str) -> dict[str, dict[str, float]]:
    """The 'Final errors' table of summary.md: element key -> initial/target/final/error."""
    rows = {}
    for line in text.split("## Final errors", 1)[1].split("##", 1)[0].splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and cells[0] in LABELS:
            rows[LABELS[cells[0]]] = dict(zip(("initial", "target", "final", "error"),
                                              map(float, cells[2:]), strict=True))
    return rows


def test_report_files_are_written(flight) -> None:
    run, report = flight
    for name in IMAGES:
        data = (report / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 20_000, name
    assert (report / "summary.md").is_file() and (report / "summary.json").is_file()
    assert f"report {report / 'summary.md'}" in run.stdout
    text = (report / "summary.md").read_text()
    for name in IMAGES:
        assert f"]({name})" in text


def test_summary_numbers_are_the_bags_last_elements_minus_the_target(flight) -> None:
    run, report = flight
    bag = read_bag(run.bag)
    # the state after the last command of an active law: the bag's last elements message, unless
    # the controller timed out waiting for the end-of-transfer law and the plant flew on at 0 A
    after = bag.current_step[bag.law_active][-1] + 1
    (k,) = np.nonzero(bag.elements_step == after)[0][-1:]
    assert k == len(bag.elements) - 1 or not np.any(bag.law_active[after:]), "a law after the end"
    final = bag.elements[k]
    target = np.array([run.result["target"][k] for k in KEYS]) / np.array([1, 1, DEG, DEG, DEG])
    expected_error = element_errors(final, Target(target))
    expected_final = final[:5] * np.array([1, 1, DEG, DEG, DEG])
    # full precision: summary.json
    data = json.loads((report / "summary.json").read_text())
    for k, key in enumerate(KEYS):
        scale = 1.0 if k < 2 else DEG
        assert data["final"][key] == pytest.approx(expected_final[k], abs=1e-12, rel=1e-13), key
        assert data["error"][key] == pytest.approx(expected_error[k] * scale, abs=1e-12), key
        # and the guidance's own Transfer result agrees
        assert data["final"][key] == pytest.approx(run.result["final"][key], abs=1e-9), key
        assert data["error"][key] == pytest.approx(run.result["error"][key], abs=1e-9), key
    # as printed: summary.md, to the printed digits
    table = summary_table((report / "summary.md").read_text())
    assert set(table) == set(KEYS)
    for k, key in enumerate(KEYS):
        scale = 1.0 if k < 2 else DEG
        digits = {"a_km": 4, "e": 6, "i_deg": 5, "raan_deg": 5, "argp_deg": 4}[key]
        half = 0.5 * 10.0**-digits + 1e-12
        assert abs(table[key]["final"] - expected_final[k]) <= half, key
        assert abs(table[key]["error"] - expected_error[k] * scale) <= half, key
        assert abs(table[key]["target"] - run.result["target"][key]) <= half, key
    assert data["steps"] == run.result["steps"] and data["segments"] == 1
    assert data["control_period_s"] == 60.0
    assert data["flight_time_s"] == pytest.approx(run.result["tof_s"], abs=1e-6)


def test_summary_lists_the_run_parameters(flight) -> None:
    run, report = flight
    text = (report / "summary.md").read_text()
    assert "| control period [s] | 60 |" in text and "| guidance segments N | 1 |" in text
    assert "### plant" in text and "| control_period_s | 60.0 |" in text  # from the run's parameter files
    laws = json.loads((report / "summary.json").read_text())["laws"]
    assert [law["X_A"] for law in laws] == [law["X_A"] for law in run.result["laws"]]


def test_edt_report_cli_gives_the_same_summary(flight, tmp_path: Path) -> None:
    run, report = flight
    out = tmp_path / "again"
    proc = subprocess.run([sys.executable, "-m", "edt_tools", "report", str(run.bag), "--out", str(out),
                           "--run-dir", str(run.run_dir), "--title", "orbit_raising"],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "summary.json").read_text()) == json.loads((report / "summary.json").read_text())
    assert re.search(r"a_km\s+6878\.0000\s+7078\.0000", proc.stdout), proc.stdout


def bag_level_changes(bag: Path) -> tuple[int, dict[str, list[tuple[str, str]]]]:
    """(statuses, each node's changes of (level, reason) in bag order) of the bag's /diagnostics,
    read from the raw CDR (not the report's reader)."""
    from edt_ros.diagnostics_cdr import read_statuses
    from edt_tools.bag_io.recovery import open_reader

    names = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}
    changes: dict[str, list[tuple[str, str]]] = {}
    count = 0
    with open_reader(bag) as reader:
        wanted = [c for c in reader.connections if c.topic == "/diagnostics"]
        for _, _, data in reader.messages(connections=wanted):
            for status in read_statuses(bytes(data))[1]:
                count += 1
                mine = changes.setdefault(status.name, [])
                if not mine or mine[-1] != (names[status.level], status.message):
                    mine.append((names[status.level], status.message))
    return count, changes


def test_the_report_draws_each_nodes_levels_and_lists_their_changes(flight) -> None:
    run, report = flight
    text = (report / "summary.md").read_text()
    assert "## Node health (/diagnostics)" in text and "](health.png)" in text
    assert (report / "health.png").read_bytes().startswith(PNG)
    rows: dict[str, list[tuple[str, str]]] = {}
    for line in text.split("## Node health (/diagnostics)", 1)[1].split("\n## ", 1)[0].splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and cells[1].startswith("/"):
            rows.setdefault(cells[1], []).append((cells[2].rsplit(" -> ", 1)[-1], cells[3]))
    count, changes = bag_level_changes(run.bag)
    managed = {name for name in changes if name.rsplit("/", 1)[-1] in
               ("plant", "guidance", "current_controller")}
    assert len(managed) == 3, sorted(changes)
    assert rows == changes, (rows, changes)
    # a status a step (about 3,500 steps) from the plant and the controller, one a step it reads from
    # the guidance; the table lists the changes only
    assert count >= 2 * run.result["steps"] and sum(map(len, rows.values())) < count / 100
    for name in managed:
        assert rows[name][-1] == ("OK", "shut down"), rows[name]
        assert {level for level, _ in rows[name]} == {"OK"}, rows[name]


def test_node_logs_honour_the_default_log_level(flight) -> None:
    run, _ = flight
    for log in run.run_dir.glob("*.log"):
        assert "[DEBUG]" not in log.read_text(), log.name


def _todays_report(bag: Path, summary, health_image: bool) -> tuple[set[str], str]:
    """The files and the summary.md of the report without a plasma or a libration: the errors
    report's own sections and, with /diagnostics, the health section (nothing else)."""
    from edt_tools.bag_io.health import read_health
    from edt_tools.report.health_timeline import health_markdown
    from edt_tools.report.summary_markdown import summary_markdown

    text = summary_markdown(summary, list(IMAGES))
    if health_image:
        text += health_markdown(read_health(bag), "health.png")
    return {*IMAGES, *(["health.png"] if health_image else []), "summary.md", "summary.json"}, text


@pytest.mark.parametrize("source", ["graph bag (density 0, /diagnostics)", "synthetic bag"])
def test_a_bag_without_plasma_or_libration_gives_todays_report(source: str, flight, tmp_path: Path) -> None:
    """No plasma.png or libration.png, no new section, no new key in summary.json."""
    from dataclasses import fields

    from edt_tools.report.transfer_summary import Summary

    if source.startswith("graph"):
        run, report = flight
        bag = run.bag
        assert not np.any(read_bag(bag).electron_density_m3)  # the field is there, all 0
        summary, files = write_report(bag, tmp_path / "again", run_dir=run.run_dir)
    else:
        bag = tmp_path / "bag"
        write_synthetic_bag(bag, 2000)
        summary, files = write_report(bag, tmp_path / "report")
    names, text = _todays_report(bag, summary, health_image=source.startswith("graph"))
    out = files["summary"].parent
    assert {p.name for p in out.iterdir()} == names
    images = {name.removesuffix(".png") for name in names if name.endswith(".png")}
    assert set(files) == images | {"summary", "json"}
    assert files["summary"].read_text() == text
    data = json.loads(files["json"].read_text())
    assert set(data) == {f.name for f in fields(Summary)}
    assert data == json.loads(json.dumps(summary.to_json()))


def test_report_of_a_missing_bag_is_an_error(tmp_path: Path) -> None:
    proc = subprocess.run([sys.executable, "-m", "edt_tools", "report", str(tmp_path / "nope")],
                          capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert proc.returncode == 2 and "not a rosbag2 bag" in proc.stderr and "Traceback" not in proc.stderr


def test_envelope_keeps_every_extreme_and_the_ends() -> None:
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.5, 1.5, 300_001))
    y = np.sin(t / 7.0) + 0.1 * rng.standard_normal(t.size)
    tt, yy = envelope(t, y, 4000)
    assert len(tt) <= 4002 and np.all(np.diff(tt) >= 0)
    assert (tt[0], yy[0], tt[-1], yy[-1]) == (t[0], y[0], t[-1], y[-1])
    assert yy.max() == y.max() and yy.min() == y.min()
    assert set(yy) <= set(y)
    short_t, short_y = envelope(t[:100], y[:100], 4000)
    assert np.array_equal(short_y, y[:100])


def test_a_300000_step_bag_reports_from_every_message(tmp_path: Path) -> None:
    """The numbers come from every message; only the plots are decimated (the time it takes is
    printed by benchmarks/bench_report.py, not asserted here)."""
    info = write_synthetic_bag(tmp_path / "bag", 300_000)
    summary, files = write_report(tmp_path / "bag", tmp_path / "report")
    assert summary.steps == 300_000 and summary.message_counts["/edt/elements"] == 300_001
    expected = element_errors(info["final"], Target(info["target"]))
    for k, key in enumerate(KEYS):
        assert summary.error[key] == pytest.approx(expected[k] * (1.0 if k < 2 else DEG), abs=1e-12), key
    for name in IMAGES:
        assert files[name.removesuffix(".png")].read_bytes().startswith(PNG)
