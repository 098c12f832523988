"""A campaign's report: the success rate with its Clopper-Pearson 95 % interval, the percentiles of
the TOF and of the true final errors, the worst runs with the command that reproduces each,
``summary.md`` and the plots (matplotlib, Agg) with the goal lines drawn."""

import math
from pathlib import Path

import numpy as np

from edt_tools.inputs.dispersions import goal_names

WORST = 5
FAILURE_KINDS = 5
"""The most distinct failure reasons ``summary.md`` and the JSON list (the commonest first)."""


def failure_text(data: dict) -> str:
    """How many runs failed and why, in one line (the commonest reasons)."""
    reasons = "; ".join(f"{f['runs']} x {f['error']}" for f in data["failures"])
    return f"{data['failed']} of {data['runs']} runs failed: {reasons}" if data["failed"] else "no run failed"


def clopper_pearson(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """The exact (Clopper-Pearson) two-sided interval of a binomial proportion."""
    from scipy.stats import beta  # here: scipy.stats costs every edt command 0.5 s of start-up

    alpha = 1.0 - confidence
    low = 0.0 if successes == 0 else float(beta.ppf(alpha / 2, successes, trials - successes + 1))
    high = 1.0 if successes == trials else float(beta.ppf(1 - alpha / 2, successes + 1, trials - successes))
    return low, high


def _percentiles(values: np.ndarray, qs: tuple[float, ...]) -> dict[str, float | None]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return {f"p{q:g}": None for q in qs}
    return {f"p{q:g}": float(np.percentile(finite, q)) for q in qs}


def summary_json(rows: dict[str, np.ndarray], scenario: str, free: tuple[str, ...]) -> dict:
    """The fixed JSON keys (less ``workers``, ``wall_s``, ``runs_per_s``, ``out``) of the rows
    (column name -> array)."""
    runs = len(rows["run"])
    succeeded = int(np.sum(rows["succeeded"]))
    tof = np.asarray(rows["tof_h"], dtype=float)
    tof_json = _percentiles(tof, (50, 95, 99))
    tof_json["max"] = float(np.nanmax(tof)) if np.isfinite(tof).any() else None
    ratio = np.asarray(rows["tof_ratio"], dtype=float)
    ratio_json = _percentiles(ratio, (50, 99))
    ratio_json["max"] = float(np.nanmax(ratio)) if np.isfinite(ratio).any() else None
    free_p99 = _percentiles(np.asarray(rows["tof_free_h"], dtype=float), (99,))["p99"]
    ratio_json["p99_over_p99"] = (tof_json["p99"] / free_p99 if tof_json["p99"] is not None and free_p99
                                  else None)
    power = {"max_power_W": _nanmax(rows["max_power_w"]),
             "at_limit_share_max": _nanmax(rows["power_at_limit_share"]),
             "above_limit_steps": _nansum(rows["power_above_limit_steps"])}
    errors = {}
    for name in goal_names(free):
        magnitude = np.abs(np.asarray(rows[f"err_{name}"], dtype=float))
        entry = _percentiles(magnitude, (50, 99))
        entry["max_abs"] = float(np.nanmax(magnitude)) if np.isfinite(magnitude).any() else None
        errors[name] = entry
    errors_text = [str(e) for e in rows["error"] if e]
    counts: dict[str, int] = {}
    for text in errors_text:
        counts[text] = counts.get(text, 0) + 1
    failures = [{"error": text, "runs": n} for text, n in sorted(counts.items(), key=lambda c: -c[1])]
    missed = int(sum(bool(m) for m in rows["missed"]))
    out = {"scenario": scenario, "runs": runs, "succeeded": succeeded, "missed": missed,
           "failed": len(errors_text),
           "failures": failures[:FAILURE_KINDS],
           "success_rate": succeeded / runs if runs else 0.0,
           "success_ci95": list(clopper_pearson(succeeded, runs)) if runs else [0.0, 1.0],
           "tof_ratio": ratio_json, "tof_h": tof_json, "power": power, "error_true": errors}
    libration = libration_summary(rows)
    if libration is not None:
        out["libration"] = libration
    return out


def libration_summary(rows: dict[str, np.ndarray]) -> dict | None:
    """The envelope statistics of a librating truth's campaign (None: a rigid tether): max |pitch|,
    p99 of |roll|, the share of runs inside the envelope, the median and largest share withheld."""
    pitch = np.asarray(rows.get("max_abs_pitch_deg", []), dtype=float)
    if not np.isfinite(pitch).any():
        return None
    roll = np.asarray(rows["max_abs_roll_deg"], dtype=float)
    inside = np.asarray(rows["inside_envelope"], dtype=float)
    withheld = np.asarray(rows["withheld_share"], dtype=float)
    return {"max_abs_pitch_deg": _nanmax(pitch), "roll_p99_deg": _percentiles(roll, (99,))["p99"],
            "inside_share": float(np.nanmean(inside)) if np.isfinite(inside).any() else None,
            "withheld_share_p50": _percentiles(withheld, (50,))["p50"],
            "withheld_share_max": _nanmax(withheld)}


def _nanmax(values) -> float | None:
    finite = np.asarray(values, dtype=float)
    finite = finite[np.isfinite(finite)]
    return float(finite.max()) if finite.size else None


def _nansum(values) -> int | None:
    finite = np.asarray(values, dtype=float)
    finite = finite[np.isfinite(finite)]
    return int(finite.sum()) if finite.size else None


def worst_runs(rows: dict[str, np.ndarray], goals: dict[str, float], free: tuple[str, ...],
               count: int = WORST) -> list[tuple[int, float]]:
    """(run, worst |error| / goal) of the ``count`` worst runs; a failed run ranks first (inf)."""
    names = goal_names(free)
    scores = []
    for index, run in enumerate(rows["run"]):
        ratios = [abs(float(rows[f"err_{n}"][index])) / goals[n] for n in names]
        finite = all(math.isfinite(r) for r in ratios) and not rows["error"][index]
        score = max(ratios) if finite else math.inf
        scores.append((int(run), score))
    return sorted(scores, key=lambda s: -s[1])[:count]


def write_plots(rows: dict[str, np.ndarray], goals: dict[str, float], free: tuple[str, ...],
                out: Path) -> list[str]:
    """``errors.png`` (the true final errors, the goals as dashed lines) and ``tof.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = goal_names(free)
    fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names), 3.0), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        values = np.asarray(rows[f"err_{name}"], dtype=float)
        ax.hist(values[np.isfinite(values)], bins=20, color="tab:blue")
        for sign in (-1, 1):
            ax.axvline(sign * goals[name], color="tab:red", linestyle="--")
        ax.set_xlabel(f"final error {name}")
    axes[0][0].set_ylabel("runs")
    fig.tight_layout()
    fig.savefig(out / "errors.png", dpi=90)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(4.5, 3.0))
    tof = np.asarray(rows["tof_h"], dtype=float)
    ax.hist(tof[np.isfinite(tof)], bins=20, color="tab:green")
    if np.isfinite(tof).any():
        ax.axvline(float(np.nanmedian(tof)) * 1.05, color="tab:red", linestyle="--", label="1.05 x median")
        ax.legend()
    ax.set_xlabel("time of flight [h]")
    ax.set_ylabel("runs")
    fig.tight_layout()
    fig.savefig(out / "tof.png", dpi=90)
    plt.close(fig)
    return ["errors.png", "tof.png"]


def _number(value: float | None, fmt: str = ".3g") -> str:
    return "-" if value is None else format(value, fmt)


def summary_markdown(data: dict, worst: list[tuple[int, float]], reproduce: dict[int, str],
                     goals: dict[str, float], plots: list[str]) -> str:
    """``summary.md``: the table the command prints, the worst runs and the plots."""
    lo, hi = data["success_ci95"]
    lines = [f"# Campaign {data['scenario']}", "",
             f"{data['succeeded']} of {data['runs']} runs within the goals: success rate "
             f"{100 * data['success_rate']:.1f} % (Clopper-Pearson 95 %: {100 * lo:.1f} to {100 * hi:.1f} %)",
             f"{data['missed']} runs ended without landing by their own judgement (column `missed`)",
             f"on {data['workers']} workers in {data['wall_s']:.1f} s ({data['runs_per_s']:.3g} runs/s)", "",
             f"{failure_text(data)}", "",
             "| | p50 | p95 | p99 | max | goal |", "|---|---|---|---|---|---|"]
    ratio = data["tof_ratio"]
    lines.insert(3, "TOF over the same truth flown without errors, per run: "
                    f"p50 {_number(ratio['p50'], '.4f')}, "
                    f"p99 {_number(ratio['p99'], '.4f')}, max {_number(ratio['max'], '.4f')} (p99 over p99: "
                    f"{_number(ratio['p99_over_p99'], '.4f')}); goal 1.05")
    power = data["power"]
    if power["max_power_W"] is not None:
        lines.insert(4, f"The truth's supply: P max {power['max_power_W']:.1f} W, at most "
                        f"{100 * power['at_limit_share_max']:.1f} % of a run's steps at the limit, "
                        f"{power['above_limit_steps']} steps above it")
    lib = data.get("libration")
    if lib is not None:  # a librating truth: the reference TOF is the rigid tether's
        lines[3] = lines[3].replace("without errors", "with the rigid tether")
        lines.insert(4, f"Libration: max |pitch| {_number(lib['max_abs_pitch_deg'], '.2f')} deg, |roll| p99 "
                        f"{_number(lib['roll_p99_deg'], '.2f')} deg, "
                        f"{100 * (lib['inside_share'] or 0.0):.1f} % of runs inside the envelope; current "
                        f"withheld p50 {_number(lib['withheld_share_p50'], '.3f')}, max "
                        f"{_number(lib['withheld_share_max'], '.3f')}")
    tof = data["tof_h"]
    lines.append(f"| TOF h | {_number(tof['p50'], '.2f')} | {_number(tof['p95'], '.2f')} | "
                 f"{_number(tof['p99'], '.2f')} | {_number(tof['max'], '.2f')} | |")
    for name, entry in data["error_true"].items():
        lines.append(f"| \\|{name}\\| | {_number(entry['p50'])} | | {_number(entry['p99'])} | "
                     f"{_number(entry['max_abs'])} | {goals[name]:g} |")
    lines += ["", "## Worst runs (worst |error| / goal)", ""]
    lines += [f"- run {run}: {score:.3g}  `{reproduce[run]}`" for run, score in worst]
    lines += ["", *[f"![{p}]({p})" for p in plots], ""]
    return "\n".join(lines)


def columns(table) -> dict[str, np.ndarray]:
    """A pyarrow table as column name -> numpy array."""
    return {name: table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names}

