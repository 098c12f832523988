"""The in-process flight against the physics it must pay, and campaigns against a baseline.

Three ratios, measured in one run of this script:

1. **in-process / integration**: one campaign run (``--scenario``, run ``--run`` of ``--seed``,
   ``--control-period``; a scenario without ``dispersions:`` flies its nominal) flown by the
   engine (``edt_tools.flight.engine.fly``, the loop's own ``wall_s``), over the same steps with
   the same currents replayed through the truth's integrator alone (``TetherPlant.step_sampled``
   with each flown command clipped as the supply clips it; on a librating truth the shaped
   command, the attitude integrated with the orbit).
   The replay is checked to end on the engine's final state to the bit.
2. **runs/s against a baseline checkout**: ``edt campaign`` of ``--campaign-runs`` runs on
   ``--workers`` workers in this checkout and in ``--baseline DIR`` (another checkout, e.g.
   ``git worktree add /tmp/baseline c3133cb``), one after the other, each with this venv's
   Python and the checkout's ``src/`` packages first on ``PYTHONPATH``; each side first flies a
   1-run campaign so that both start with numba's cache filled.
3. **1 -> 2 workers**: ``edt campaign`` of ``--speedup-runs`` runs in this checkout on 1 and on 2
   workers (the command's ``runs_per_s``, cluster start included).

``--skip N`` (repeatable: ``replay``, ``baseline``, ``speedup``) leaves a measurement out.
``--max-flight-s S`` cuts the flight of ratio 1 after S of sim time (a flight that does not end,
such as ``landsat_plasma_campaign``'s); ``--python-loop`` flies it with every step in the
engine's Python pass (``stretch.python_steps``, what the compiled stretch is measured against). The
load average is printed with each figure: other jobs on the machine take cores from the flights.

Run: ``python benchmarks/bench_in_process_speed.py [--scenario NAME] [--run K] [--seed S]
[--control-period S] [--max-flight-s S] [--python-loop] [--baseline DIR] [--campaign-runs N]
[--workers W] [--speedup-runs N] [--skip WHAT ...]``.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from bench_campaign import load_average
from edt_core.physics.lockstep import LockstepPlant
from edt_core.physics.plant import TetherPlant
from edt_core.physics.sim_time import NS_PER_S, control_period_ns
from edt_tools.campaign.run import run_scenario
from edt_tools.flight import engine
from edt_tools.flight.stretch import python_steps, recording
from edt_tools.inputs.scenario import load_scenario_data, scenario_from_dict

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("edt_core", "edt_ros", "edt_sim", "edt_guidance", "edt_tools")


class _Recording(LockstepPlant):
    commands: list[float]

    def command(self, step: int, current_a: float) -> str:
        self.commands.append(current_a)
        return super().command(step, current_a)


def _timed_updates(guidance, spent: list[float]):
    """``guidance`` with the wall time of each of its updates (the events) added to ``spent``."""
    update = guidance.update

    def timed(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return update(*args, **kwargs)
        finally:
            spent.append(time.perf_counter() - t0)

    guidance.update = timed
    return guidance


def fly_recording(scenario, control_period_s: float, max_flight_s: float = engine.MAX_FLIGHT_S,
                  python_loop: bool = False):
    """(the engine's result, the currents it commanded step by step, the wall time of the
    guidance's updates [s]); ``python_loop``: every step in the engine's Python pass."""
    commands: list[float] = []
    spent: list[float] = []

    def lockstep(plant, dt_ns):
        made = _Recording(plant, dt_ns)
        made.commands = commands
        return made

    def flight_software(*args, **kwargs):
        guidance, controller = made_software(*args, **kwargs)
        return _timed_updates(guidance, spent), controller

    original, made_software = engine.LockstepPlant, engine.flight_software
    engine.LockstepPlant, engine.flight_software = lockstep, flight_software
    try:
        result = engine.fly(scenario, control_period_s=control_period_s, max_flight_s=max_flight_s,
                            steps=python_steps if python_loop else recording(commands))
    finally:
        engine.LockstepPlant, engine.flight_software = original, made_software
    return result, commands, sum(spent)


def replay(scenario, control_period_s: float, commands: list[float]) -> tuple[float, np.ndarray]:
    """(wall s, final elements) of the commands flown through the integrator alone."""
    plant = TetherPlant(scenario.initial, scenario.vehicle, environment=scenario.environment,
                        libration=scenario.libration)
    dt_s = control_period_ns(control_period_s) / NS_PER_S
    limit = scenario.vehicle.current_limit_a
    t0 = time.perf_counter()
    for current in commands:
        plant.step_sampled(dt_s, min(max(current, -limit), limit))
    return time.perf_counter() - t0, plant.elements


def measure_replay(args) -> float:
    data, _ = load_scenario_data(name=args.scenario)
    scenario = (run_scenario(data, args.scenario, args.seed, args.run)[0] if "dispersions" in data else
                scenario_from_dict(data, args.scenario))
    flight = (scenario, args.control_period, args.max_flight_s, args.python_loop)
    result, commands, _ = fly_recording(*flight)  # also fills the caches
    replay(scenario, args.control_period, commands[:100])
    result, commands, events_s = fly_recording(*flight)
    replay_s, final = replay(scenario, args.control_period, commands)
    same = bool(np.array_equal(final, result.final))
    ratio = result.wall_s / replay_s
    loop = "every step in Python" if args.python_loop else "compiled stretch"
    print(f"1. {args.scenario} run {args.run} seed {args.seed} at {args.control_period:g} s ({loop}): "
          f"{result.steps} steps; in-process {result.wall_s:.2f} s, integration alone {replay_s:.2f} s "
          f"({replay_s / result.steps * 1e6:.1f} us/step, final state "
          f"{'identical' if same else 'DIFFERENT'}); ratio {ratio:.2f}x  [load {load_average()}]", flush=True)
    steps_s = result.wall_s - events_s
    print(f"1. of the in-process loop: the guidance's updates (re-plans, estimation) {events_s:.2f} s, the "
          f"steps between them {steps_s:.2f} s ({steps_s / replay_s:.2f}x the integration alone)", flush=True)
    return ratio


def checkout_env(checkout: Path) -> dict:
    env = dict(os.environ)
    kept = [p for p in env.get("PYTHONPATH", "").split(os.pathsep)
            if p and not any(p.rstrip("/").endswith(f"src/{name}") for name in PACKAGES)]
    env["PYTHONPATH"] = os.pathsep.join([str(checkout / "src" / name) for name in PACKAGES] + kept)
    return env


def campaign(checkout: Path, args, runs: int, workers: int) -> dict:
    """The JSON of ``edt campaign`` run from ``checkout`` (a new --out each time)."""
    with tempfile.TemporaryDirectory(prefix="bench_speed_") as tmp:
        argv = [sys.executable, "-m", "edt_tools", "campaign", "--scenario", args.scenario, "--runs",
                str(runs), "--seed", str(args.seed), "--control-period", f"{args.control_period:g}",
                "--workers", str(workers), "--out", str(Path(tmp) / "out"), "--json", "-"]
        proc = subprocess.run(argv, capture_output=True, text=True, env=checkout_env(checkout), cwd=checkout)
    if proc.returncode not in (0, 3) or not proc.stdout.strip():
        raise RuntimeError(f"campaign in {checkout} exited {proc.returncode}: {proc.stderr.strip()[-400:]}")
    return json.loads(proc.stdout)


def measure_baseline(args) -> float:
    figures = {}
    for name, checkout in (("baseline", Path(args.baseline).resolve()), ("this", ROOT)):
        commit = subprocess.run(["git", "-C", str(checkout), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True).stdout.strip()
        campaign(checkout, args, 1, 1)  # numba's cache of that checkout filled
        data = campaign(checkout, args, args.campaign_runs, args.workers)
        figures[name] = data["runs_per_s"]
        print(f"2. {name} ({checkout}, {commit}): {args.campaign_runs} runs on {args.workers} workers, "
              f"{data['wall_s']:.1f} s, {data['runs_per_s']:.4f} runs/s  [load {load_average()}]", flush=True)
    ratio = figures["this"] / figures["baseline"]
    print(f"2. runs/s this / baseline: {ratio:.2f}x", flush=True)
    return ratio


def measure_speedup(args) -> float:
    rate = {}
    for workers in (1, 2):
        data = campaign(ROOT, args, args.speedup_runs, workers)
        rate[workers] = data["runs_per_s"]
        print(f"3. {args.speedup_runs} runs on {workers} worker(s): {data['wall_s']:.1f} s, "
              f"{data['runs_per_s']:.4f} runs/s  [load {load_average()}]", flush=True)
    print(f"3. speed-up 1 -> 2 workers: {rate[2] / rate[1]:.2f}x", flush=True)
    return rate[2] / rate[1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default="landsat_realistic_campaign")
    parser.add_argument("--run", type=int, default=0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--control-period", type=float, default=10.0)
    parser.add_argument("--max-flight-s", type=float, default=engine.MAX_FLIGHT_S)
    parser.add_argument("--python-loop", action="store_true")
    parser.add_argument("--baseline", default=None, help="another checkout (e.g. at c3133cb)")
    parser.add_argument("--campaign-runs", type=int, default=200)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--speedup-runs", type=int, default=24)
    parser.add_argument("--skip", action="append", default=[], choices=("replay", "baseline", "speedup"))
    args = parser.parse_args()
    ratios = {}
    if "replay" not in args.skip:
        ratios["in_process_over_integration"] = measure_replay(args)
    if "baseline" not in args.skip:
        if args.baseline is None:
            parser.error("--baseline DIR: a checkout to compare with (or --skip baseline)")
        ratios["runs_per_s_over_baseline"] = measure_baseline(args)
    if "speedup" not in args.skip:
        ratios["speedup_1_to_2_workers"] = measure_speedup(args)
    print(json.dumps({k: round(v, 3) for k, v in ratios.items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
