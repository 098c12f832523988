"""Bad input to the ``edt`` command line in a process of its own: every case exits 2 with
one line on stderr that names the field and the reason, before any graph starts, and creates no
file or directory.

Each case runs in a directory of its own (the working directory, its outputs, and ``TMPDIR``, where
``edt transfer`` would make its run directory), listed before and after. The cases marked
``through_edt`` (one or more of each command) run the real ``./edt``, which writes its set-up's own
lines (``[setup.sh] ...``) to stderr first; the command's output is what follows them. The others
run what ``./edt`` runs after its set-up, ``python -m edt_tools``, in a process forked from one that
imported the command line once (:mod:`forked_cli`): a fresh interpreter costs 0.8 s of CPU a case.
"""

import json
import os
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from edt_tools.flight import result_format
from edt_tools.graph.dds_network import with_discovery_range
from edt_tools.inputs import bounded_yaml
from edt_tools.inputs.scenario import load_scenario, shipped_scenarios
from forked_cli import run_edt
from support.ros_domains import unique_domain
from test_bad_input import BAD_FILES, PHYSICS

ROOT = Path(__file__).resolve().parents[2]
BASE = {"initial": {"a_km": 6878, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30},
        "change": {"a_km": 200}, "guidance": {"segments": 1}}
BASE_TEXT = yaml.safe_dump(BASE, default_flow_style=None)
BIG_INT = "1" * 300
SHIPPED = ("--scenario", "orbit_raising")


@dataclass
class Case:
    """One bad input: ``argv`` after ``./edt``, the files to write first, and the start of the
    error line after ``edt <command>: error: `` (the field) and a part of the reason."""

    id: str
    argv: list[str]
    starts: str
    reason: str = ""
    files: dict[str, str | bytes] = field(default_factory=dict)
    through_edt: bool = False


def scenario_text(**blocks) -> str:
    """BASE with whole blocks replaced, as YAML text."""
    return yaml.safe_dump({**BASE, **blocks}, default_flow_style=None)


def with_value(dotted: str, yaml_value: str) -> str:
    """BASE as YAML text with the value at ``dotted`` written as ``yaml_value`` verbatim."""
    data = json.loads(json.dumps(BASE))
    *parents, key = dotted.split(".")
    node = data
    for p in parents:
        node = node.setdefault(p, {})
    node[key] = "__VALUE__"
    return yaml.safe_dump(data, default_flow_style=None).replace("__VALUE__", yaml_value)


def laughs(levels: int = 9) -> str:
    """A billion laughs in one flow sequence: level k holds nine aliases of level k - 1 (about
    1 KB of text, 9**9 strings expanded)."""
    parts = ["&l0 [" + ", ".join(["lol"] * 9) + "]"]
    parts += [f"&l{k} [" + ", ".join([f"*l{k - 1}"] * 9) + "]" for k in range(1, levels)]
    return "[" + ", ".join(parts) + "]"


def config_case(case_id: str, text: str | bytes, starts: str, reason: str = "",
                command: str = "simulate", extra: tuple[str, ...] = (), through_edt: bool = False) -> Case:
    return Case(case_id, [command, "--config", "s.yaml", *extra], starts, reason, {"s.yaml": text},
                through_edt)


def output_case(case_id: str, command: str, option: str, value: str, reason: str) -> Case:
    return Case(f"{command}-{case_id}", [command, *SHIPPED, option, value], option, reason)


BINARY = b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256))
CASES: list[Case] = [
    config_case("binary file", BINARY, "config:", "not UTF-8 text", through_edt=True),
    config_case("binary file (transfer)", BINARY, "config:", "not UTF-8 text", "transfer", through_edt=True),
    config_case("100000 [", "[" * 100_000, "config:", "nested more than 32 levels"),
    config_case("3000 nested keys", "{a: " * 3000 + "1" + "}" * 3000, "config:",
                "nested more than 32 levels"),
    *(config_case(f"billion laughs in {dotted}", with_value(dotted, laughs()), dotted,
                  "more than 10000 values once its aliases are expanded")
      for dotted in ("guidance.free", "name", "environment.gravity", "guidance.matrix", "guidance.segments",
                     "initial.a_km")),
    config_case("duplicate change", BASE_TEXT + "change: {a_km: -200}\n", "change:", "duplicate key"),
    config_case("change.a_km 1e308", with_value("change.a_km", "1.0e+308"), "change.a_km:", "above 50000 km"),
    config_case("mass_kg 1e308", with_value("vehicle.mass_kg", "1.0e+308"), "vehicle.mass_kg:",
                "must be in [1, 1e+06] kg"),
    config_case("current_limit_A 1e308", with_value("vehicle.current_limit_A", "1.0e+308"),
                "vehicle.current_limit_A:", "must be in [0.001, 1000] A"),
    config_case("current_limit_A 1e308 (plan)", with_value("vehicle.current_limit_A", "1.0e+308"),
                "vehicle.current_limit_A:", "must be in", "plan", through_edt=True),
    config_case("tether_length_km 1e308", with_value("vehicle.tether_length_km", "1.0e+308"),
                "vehicle.tether_length_km:", "must be in [0.01, 1000] km"),
    config_case("300-digit integer a_km", with_value("initial.a_km", BIG_INT), "initial.a_km:",
                "integer of 300 digits"),
    config_case("300-digit integer segments", with_value("guidance.segments", BIG_INT), "guidance.segments:",
                "integer of 300 digits"),
    config_case("300-digit float mass", with_value("vehicle.mass_kg", BIG_INT + ".0"), "vehicle.mass_kg:",
                "must be in"),
    config_case("a_km 1e308", with_value("initial.a_km", "1.0e+308"), "initial.a_km:", "above 50000 km"),
    config_case("segments 1e9", with_value("guidance.segments", "1000000000"), "guidance.segments:",
                "at most 1000"),
    config_case("segments 1e9 (transfer)", with_value("guidance.segments", "1000000000"),
                "guidance.segments:", "at most 1000", "transfer"),
    config_case("a two-year flight", with_value("vehicle.mass_kg", "1.0e+6"), "change:",
                "planned time of flight"),
    config_case("raan 1e20 deg", with_value("initial.raan_deg", "1.0e+20"), "initial.raan_deg:",
                "must be in [-360, 360] deg"),
    config_case("grid step 1e-9 deg", with_value("guidance.grid_step_deg", "1.0e-9"),
                "guidance.grid_step_deg:", "must be in [0.01, 30]"),
    config_case("a 100 KB epoch string", with_value("environment.epoch_utc", '"' + "x" * 100_000 + '"'),
                "environment.epoch_utc:", "Invalid isoformat string"),
    config_case("control characters in name", with_value("name", '"red\\x1b[31m\\x07"'), "name:",
                "no control characters"),
    Case("--segments 1e9", ["simulate", *SHIPPED, "--segments", "1000000000"],
         "argument --segments:", "must be in [1, 1000]"),
    *(Case(f"{command} --control-period {value}",
           [command, *SHIPPED, "--control-period", value], "--control-period:",
           "at most 1/20 of the orbit period")
      for command in ("simulate", "transfer") for value in ("1e9", "1e-9")),
    Case("simulate --control-period 0.01 (2e7 steps)",
         ["simulate", *SHIPPED, "--control-period", "0.01"], "--control-period:",
         "control steps, more than"),
    *(output_case(case_id, command, "--json", value, reason)
      for command in ("simulate", "transfer")
      for case_id, value, reason in (("json read-only", "/proc/edt_result.json", "cannot write in /proc"),
                                     ("json directory", ".", "is a directory"),
                                     ("json missing directory", "nowhere/result.json", "does not exist"),
                                     ("json /dev/full", "/dev/full", "not a regular file"))),
    output_case("json empty", "plan", "--json", "", "empty path"),
    Case("--config /dev/zero", ["simulate", "--config", "/dev/zero"], "config:", "a character device"),
    Case("--config a FIFO", ["transfer", "--config", "fifo.yaml"], "config:", "a FIFO",
         {"fifo.yaml": "FIFO"}, through_edt=True),
    Case("--config a directory", ["simulate", "--config", "."], "config:", "a directory"),
    Case("--config missing", ["simulate", "--config", "absent.yaml"], "config:", "No such file"),
    Case("--namespace with a space", ["transfer", *SHIPPED, "--namespace", "bad ns"], "--namespace:",
         "must not contain characters other than alphanumerics"),
    Case("--bag empty", ["transfer", *SHIPPED, "--bag", ""], "--bag:", "empty path"),
    Case("--bag exists", ["transfer", *SHIPPED, "--bag", "."], "--bag:", "exists already"),
    Case("--run-dir read-only", ["transfer", *SHIPPED, "--run-dir", "/proc/edt_run"],
         "--run-dir:", "cannot write in /proc"),
    Case("--report read-only", ["transfer", *SHIPPED, "--report", "/proc/edt_report"],
         "--report:", "cannot write in /proc"),
    Case("--report a file", ["transfer", *SHIPPED, "--report", "f.txt"], "--report:",
         "is not a directory", {"f.txt": "x"}),
    Case("report truncated MCAP", ["report", "cut_bag", "--out", "rep"], "cut_bag: truncated:",
         "metadata.yaml lists 4003 messages, the MCAP file ends early", through_edt=True),
    Case("report counts differ", ["report", "miscounted", "--out", "rep"],
         "miscounted: truncated or damaged:",
         "metadata.yaml lists 3000 messages on /edt/elements, the MCAP file holds 2001"),
    Case("report no bag", ["report", "nope", "--out", "rep"], "nope:", "not a rosbag2 bag"),
    Case("report no bag, default --out", ["report", "nope"], "nope:", "not a rosbag2 bag"),
    Case("report binary MCAP", ["report", "binary_bag", "--out", "rep"], "binary_bag:", "not an MCAP file"),
    Case("report metadata billion laughs", ["report", "laughs_bag", "--out", "rep"],
         "laughs_bag: metadata.yaml:", "aliases are expanded"),
    Case("report --out read-only", ["report", "cut_bag", "--out", "/proc/edt_rep"], "--out:",
         "cannot write in /proc"),
    Case("transfer --run is no prefix of --run-dir", ["transfer", *SHIPPED, "--run", "0"],
         "unrecognized arguments:", "--run 0", through_edt=True),
    Case("campaign --run is no prefix of --runs",
         ["campaign", "--scenario", "orbit_raising_realistic_campaign", "--run", "5"],
         "unrecognized arguments:", "--run 5", through_edt=True),
    Case("simulate --run -1", ["simulate", "--scenario", "orbit_raising_realistic_campaign", "--run", "-1"],
         "argument --run:", "must be in [0, 99999] (runs count from 0), got -1"),
    config_case("flat onboard_igrf_degree on a dipole", scenario_text(dispersions={"onboard_igrf_degree": 3}),
                "dispersions.onboard_igrf_degree:", "the onboard field is aligned_dipole, not igrf"),
    output_case("json long name", "plan", "--json", "j" * 300 + ".json", "a file name of 305 bytes"),
    Case("--bag long name", ["transfer", *SHIPPED, "--bag", "b" * 300], "--bag:", "a file name of 300 bytes"),
    Case("report long bag name", ["report", "c" * 300], "BAG_DIR:", "a file name of 300 bytes"),
    Case("report control bytes in the path", ["report", "bag\x1b[31m\x07"], "bag\\x1b[31m\\x07:",
         "not a rosbag2 bag"),
    Case("bound too coarse", ["bound", *SHIPPED, "--n-u", "2"], "--n-u:", "must be at least 16",
         through_edt=True),
    Case("bound grid too large", ["bound", *SHIPPED, "--n-u", "1000", "--n-theta", "1000"],
         "--n-u x --n-theta:", "1000000 grid nodes, more than 131072"),
    Case("report --max-points text", ["report", "cut_bag", "--max-points", "many"], "argument --max-points:",
         "invalid int value"),
]
# docs/faults.md's bad scenario files and requests the tether cannot serve, one of each kind here
# (test_bad_input.py runs every one of them, in-process, through simulate and transfer)
CASES += [config_case(f"faults.md: {case}", data if isinstance(data, str) else yaml.safe_dump(data), start)
          for case, data, start in BAD_FILES + PHYSICS
          if case in ("unknown nested key", "NaN", "not YAML", "perigee below 100 km", "Delta i at i = 0")]
IDS = [c.id for c in CASES]
assert len(set(IDS)) == len(IDS), "unique case ids"


def bags(folder: Path) -> None:
    """The bags of the report cases: a truncated MCAP whose metadata.yaml remains, a complete one
    whose metadata.yaml lists more messages, a binary MCAP, and a billion-laughs metadata.yaml."""
    from report.synthetic_bag import write_synthetic_bag

    write_synthetic_bag(folder / "good", 2000)
    shutil.copytree(folder / "good", folder / "miscounted")
    meta = folder / "miscounted" / "metadata.yaml"
    meta.write_text(meta.read_text().replace("message_count: 2001", "message_count: 3000"))
    (folder / "miscounted" / "good.mcap").rename(folder / "miscounted" / "miscounted.mcap")
    meta.write_text(meta.read_text().replace("good.mcap", "miscounted.mcap"))
    (folder / "good" / "good.mcap").rename(folder / "good" / "cut_bag.mcap")
    (folder / "good").rename(folder / "cut_bag")
    meta = folder / "cut_bag" / "metadata.yaml"
    meta.write_text(meta.read_text().replace("good.mcap", "cut_bag.mcap"))
    mcap = folder / "cut_bag" / "cut_bag.mcap"
    os.truncate(mcap, mcap.stat().st_size // 2)
    (folder / "binary_bag").mkdir()
    shutil.copy(meta, folder / "binary_bag" / "metadata.yaml")
    (folder / "binary_bag" / "binary_bag.mcap").write_bytes(BINARY * 20)
    (folder / "laughs_bag").mkdir()
    (folder / "laughs_bag" / "metadata.yaml").write_text(f"rosbag2_bagfile_information: {laughs()}\n")


def tree(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def run_case(case: Case, folder: Path, domain: int) -> dict:
    folder.mkdir()
    (folder / "tmp").mkdir()
    for name, content in case.files.items():
        if content == "FIFO":
            os.mkfifo(folder / name)
        elif isinstance(content, bytes):
            (folder / name).write_bytes(content)
        else:
            (folder / name).write_text(content)
    if case.argv[0] == "report":
        bags(folder)
    before = tree(folder)
    env = with_discovery_range(dict(os.environ, TMPDIR=str(folder / "tmp"), ROS_DOMAIN_ID=str(domain)))
    if case.through_edt:
        proc = subprocess.run([str(ROOT / "edt"), *case.argv], capture_output=True, cwd=folder, env=env,
                              timeout=120)
        code, stdout, stderr = proc.returncode, proc.stdout, proc.stderr
    else:
        code, stdout, stderr = run_edt(case.argv, folder, env, folder.with_name(folder.name + ".streams"))
    return {"code": code, "stdout": stdout, "stderr": stderr,
            "created": sorted(tree(folder) - before), "removed": sorted(before - tree(folder))}


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory) -> dict[str, dict]:
    """Every case run once, two at a time."""
    root = tmp_path_factory.mktemp("bad_input_table")
    domain = unique_domain()  # no graph starts; were one to, it would stay in a domain of its own
    with ThreadPoolExecutor(max_workers=2) as pool:
        futures = {c.id: pool.submit(run_case, c, root / f"case{k:03d}", domain) for k, c in enumerate(CASES)}
        return {case_id: future.result() for case_id, future in futures.items()}


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_bad_input_is_one_line_exit_2_and_creates_nothing(case: Case, outcomes) -> None:
    out = outcomes[case.id]
    stderr = out["stderr"].decode("utf-8", "replace")
    lines = [line for line in stderr.splitlines() if line.strip() and not line.startswith("[setup.sh] ")]
    assert out["code"] == 2, f"{case.id}: exit {out['code']}: {stderr}"
    assert len(lines) == 1, f"{case.id}: one line, got {lines}"
    command = "report" if case.argv[0] == "report" else case.argv[0]
    head = f"edt {command}: error: "
    assert lines[0].startswith(head + case.starts), f"{case.id}: {lines[0]}"
    assert case.reason in lines[0], f"{case.id}: {lines[0]}"
    assert "Traceback" not in stderr
    assert len(lines[0]) <= 500, f"{case.id}: a bounded line, got {len(lines[0])} characters"
    assert out["created"] == [] and out["removed"] == [], f"{case.id}: created {out['created']}"
    assert out["stdout"] == b"", f"{case.id}: nothing on stdout"
    assert not any(b < 0x20 and b not in (0x0A,) for b in out["stderr"]), \
        f"{case.id}: a raw control character on the terminal: {out['stderr']!r}"


def test_every_command_of_the_table_runs_through_the_real_edt() -> None:
    assert {c.argv[0] for c in CASES if c.through_edt} == {c.argv[0] for c in CASES}


def test_exponent_numbers_are_numbers(tmp_path: Path) -> None:
    """``7e3``, ``2e2``, ``-5E-1``: the README's numbers load as YAML 1.2 floats (YAML 1.1 reads
    them as strings), the same scenario as the plain numbers."""
    path = tmp_path / "e.yaml"
    path.write_text("initial: {a_km: 6.878e3, e: 2e-2, i_deg: 3E1, raan_deg: 0, argp_deg: 30}\n"
                    "change: {a_km: 2e2, i_deg: -5E-1}\nvehicle: {mass_kg: 1e3}\n")
    plain = tmp_path / "plain.yaml"
    plain.write_text("initial: {a_km: 6878, e: 0.02, i_deg: 30, raan_deg: 0, argp_deg: 30}\n"
                     "change: {a_km: 200, i_deg: -0.5}\nvehicle: {mass_kg: 1000}\n")
    a, b = load_scenario(path=path), load_scenario(path=plain)
    assert (a.initial == b.initial).all() and (a.target.elements == b.target.elements).all()
    assert a.vehicle == b.vehicle
    assert bounded_yaml.load("[7e3, 1_000, '7e3', 7.0e3, .5e1, e3, 1e]") == [7000.0, 1000, "7e3", 7000.0, 5.0,
                                                                           "e3", "1e"]


def test_the_bounds_refuse_nothing_that_is_shipped_or_merged() -> None:
    """Every shipped scenario loads within the bounds, and a merge key (<<) is no duplicate."""
    for name in shipped_scenarios():
        load_scenario(name=name)
    assert bounded_yaml.load("base: &b {x: 1, y: 2}\nmore: {<<: *b, y: 3}\n")["more"] == {"x": 1, "y": 3}


def test_a_result_that_cannot_be_written_is_one_error_naming_json() -> None:
    """What a flight's end meets on a full disk (the path itself was checked before the flight)."""
    full = r"^--json: cannot write /dev/full: No space left on device$"
    with pytest.raises(result_format.OutputError, match=full):
        result_format.write_json({"a_km": 1.0}, "/dev/full")
