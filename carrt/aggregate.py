"""Many run dirs -> percentile curves, the summary table and the comparisons.

    python -m carrt.aggregate outputs/multiruns/2026-01-01_12-00-00
    python -m carrt.aggregate outputs/multiruns/a outputs/multiruns/b --out outputs/aggregate
    python -m carrt.aggregate DIR --grid 401

Every run dir (a dir holding `run.json`, see `carrt.records`) under the given dirs is read;
runs are grouped by (env, env_id, planner). Written, atomically, into the first DIR or --out:

- `curves.parquet`: per group, positions found against iterations on a grid, as the 5th, 50th
  and 95th percentiles across runs (the paper's Figures 3-5: median line, 5th-95th band);
- `summary.csv` / `summary.md`: per group, saturation iterations, the share of runs saturated,
  positions found at the budget, costs, and the reduction in median saturation iterations
  against weighted RRT (the paper's headline);
- `comparisons.csv` (and lines in `summary.md`): every planner against weighted RRT in the same
  env, with a bootstrap CI of the difference in median saturation iterations and the
  probability that a random run of one saturates before a random run of the other.

On CascadingLockDoor the same statistics are also given for the iterations to the first locked
door (a run's 37th position), the paper's headline there. Percentiles are numpy's default
(linear interpolation) everywhere; a run that did not saturate counts as +inf in them (see
`summary_frame`), and as budget + 1 in the bootstrap (see `comparisons_frame`).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from carrt import records

PERCENTILES = (5, 50, 95)
DEFAULT_GRID = 201
BASELINE = "weighted_rrt"  # the paper's headline compares every planner with weighted RRT
BOOTSTRAP_RESAMPLES = 10_000
BOOTSTRAP_SEED = 0
CONFIDENCE = 0.95
# Paper order first (Figures 3-5, then the extra baselines); planners and envs not listed follow
# in alphabetical order.
PLANNER_ORDER = ("rrt", "weighted_rrt", "hs_rrt", "ca_rrt", "go_explore", "oracle")
ENV_ORDER = (
    "dual_hallway",
    "sideways",
    "distractors",
    "distractors_obstacles",
    "cascading_lock_door",
)

# Positions the paper marks on an env's curve, by env_id prefix: (count, label). On
# CascadingLockDoor the first locked door is the 37th position (Sec. V-B, Figure 5), and
# reaching it is the paper's headline there ("reached the second room").
MILESTONES = {"CARRT/CascadingLockDoor": (37, "first locked door")}

CURVES = "curves.parquet"
SUMMARY_CSV = "summary.csv"
SUMMARY_MD = "summary.md"
COMPARISONS_CSV = "comparisons.csv"
OUTPUTS = (CURVES, SUMMARY_CSV, SUMMARY_MD, COMPARISONS_CSV)
INPUTS = (records.RUN_JSON, records.DISCOVERIES, records.COVERAGE)  # never among OUTPUTS

RecordError = records.RecordError

CURVE_COLUMNS = [
    "env",
    "env_id",
    "planner",
    "iteration",
    "p05",
    "p50",
    "p95",
    "runs",
    "reachable_total",
]


class AggregateError(ValueError):
    """Nothing to aggregate, or a bad argument: the message names the bad value."""


class IncompleteRunWarning(UserWarning):
    """Run dirs without a run.json (a run that did not finish) were skipped."""


@dataclass
class Run:
    """One complete run: its dir, its record and the sorted iterations of its discoveries."""

    dir: Path
    record: dict[str, Any]
    found_at: np.ndarray  # iteration of every discovery, sorted (0: seeded)

    @property
    def env(self) -> str:
        # `env` is not in records.REQUIRED_KEYS; carrt.run writes it, others may not
        return str(self.record.get("env") or self.record["env_id"])

    @property
    def saturation(self) -> float:
        """The saturation iteration; +inf for a run that did not saturate within its budget."""
        sat = self.record["saturated_at"]
        return math.inf if sat is None else float(sat)

    @property
    def milestone_at(self) -> float:
        """The iteration of the env's milestone position; +inf if not reached, NaN if none."""
        mark = milestone(self.record["env_id"])
        if mark is None:
            return math.nan
        return float(self.found_at[mark[0] - 1]) if len(self.found_at) >= mark[0] else math.inf


def milestone(env_id: str) -> tuple[int, str] | None:
    """(position count, label) of the env's milestone, or None."""
    for prefix, mark in MILESTONES.items():
        if env_id.startswith(prefix):
            return mark
    return None


@dataclass
class Aggregate:
    runs: pd.DataFrame  # one row per run
    curves: pd.DataFrame
    summary: pd.DataFrame
    comparisons: pd.DataFrame
    inputs: list[Path] = field(default_factory=list)
    skipped: list[Path] = field(default_factory=list)


# ---------------------------------------------------------------------------------- reading


def find_run_dirs(dirs: Iterable[Path]) -> tuple[list[Path], list[Path]]:
    """(complete, incomplete) run dirs under `dirs`, recursively, each once, sorted.

    Complete: holds run.json. Incomplete: holds discoveries.parquet or Hydra's .hydra but no
    run.json (a run still going, or killed)."""
    complete: set[Path] = set()
    incomplete: set[Path] = set()
    for top in dirs:
        top = Path(top)
        if not top.is_dir():
            raise AggregateError(f"{top}: no such directory (expected a run dir or a sweep dir)")
        for here, subdirs, files in os.walk(top):
            path = Path(here).resolve()
            if records.RUN_JSON in files:
                complete.add(path)
                subdirs.clear()  # a run dir holds no other runs
                continue
            if records.DISCOVERIES in files or ".hydra" in subdirs:
                incomplete.add(path)
            subdirs[:] = sorted(d for d in subdirs if not d.startswith("."))
    return sorted(complete), sorted(incomplete - complete)


def read_run(run_dir: Path) -> Run:
    """A complete run; RecordError naming the file if its record or discoveries are unreadable."""
    record = records.read_record(run_dir)
    path = Path(run_dir) / records.DISCOVERIES
    try:
        frame = records.read_discoveries(run_dir)
    except FileNotFoundError as e:
        raise RecordError(f"{path}: missing, yet {records.RUN_JSON} marks the run complete") from e
    except Exception as e:  # pyarrow raises several types for a damaged file
        raise RecordError(f"{path}: not a readable discoveries table ({e})") from e
    if "iteration" not in frame.columns:
        raise RecordError(f"{path}: no 'iteration' column (columns: {list(frame.columns)})")
    if len(frame) != record["positions_found"]:
        raise RecordError(
            f"{path}: {len(frame)} discoveries, but {Path(run_dir) / records.RUN_JSON} says "
            f"positions_found={record['positions_found']}"
        )
    found_at = np.sort(frame["iteration"].to_numpy(dtype=np.int64))
    return Run(Path(run_dir), record, found_at)


def read_runs(dirs: Sequence[Path]) -> tuple[list[Run], list[Path]]:
    """Every complete run under `dirs` (duplicates of one config dropped) and the skipped dirs."""
    complete, incomplete = find_run_dirs(dirs)
    if incomplete:
        names = "\n  ".join(str(d) for d in incomplete)
        warnings.warn(
            f"skipped {len(incomplete)} incomplete run dir(s) (no {records.RUN_JSON}: the run "
            f"did not finish):\n  {names}",
            IncompleteRunWarning,
            stacklevel=2,
        )
    runs, seen = [], {}
    for run_dir in complete:
        run = read_run(run_dir)
        key = run.record["config_hash"]
        if key in seen:
            # equal config hashes are the same run (carrt.run.config_hash): counting it twice
            # would weigh it twice in every percentile
            warnings.warn(
                f"{run_dir} repeats the run in {seen[key]} (config_hash {key}); counted once",
                UserWarning,
                stacklevel=2,
            )
            continue
        seen[key] = run_dir
        runs.append(run)
    if not runs:
        where = ", ".join(str(d) for d in dirs)
        raise AggregateError(f"no complete run dirs (with {records.RUN_JSON}) under {where}")
    return runs, incomplete


# ------------------------------------------------------------------------------ statistics


def percentiles(values: Sequence[float], qs: Sequence[float] = PERCENTILES) -> np.ndarray:
    """numpy's linear percentiles, where values may be +inf (a run that never saturated).

    A percentile whose interpolation gives any weight to an infinite value is +inf; every other
    one equals np.percentile of the same values exactly."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return np.full(len(qs), np.nan)
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return np.full(len(qs), np.inf)
    top = finite.max()
    # a stand-in above every finite value: interpolating towards it lands above `top`
    out = np.percentile(np.where(np.isfinite(values), values, top + 1.0), qs)
    return np.where(out > top, np.inf, out)


def order_key(order: Sequence[str]):
    return lambda name: (order.index(name), "") if name in order else (len(order), name)


def make_grid(budgets: Iterable[int], points: int) -> np.ndarray:
    """`points` integer iterations from 0 to the largest budget, plus every budget itself."""
    budgets = np.asarray(sorted(set(budgets)), dtype=np.int64)
    grid = np.rint(np.linspace(0, budgets.max(), points)).astype(np.int64)
    return np.unique(np.concatenate([grid, budgets]))


def run_curve(run: Run, grid: np.ndarray) -> np.ndarray:
    """Positions found at each grid iteration: discoveries with iteration <= t.

    A run that saturated (and stopped there) stays at its final count up to any budget; a run
    that did not saturate is known only up to its own budget (NaN beyond it)."""
    counts = np.searchsorted(run.found_at, grid, side="right").astype(float)
    if run.record["saturated_at"] is None:
        counts[grid > run.record["budget"]] = np.nan
    return counts


def curves_frame(runs: list[Run], grid_points: int) -> pd.DataFrame:
    """Per (env, env_id, planner): the 5th/50th/95th percentiles of positions found across runs
    on a grid shared by every planner of that env (0 to the env's largest budget)."""
    frames = []
    by_env: dict[tuple[str, str], list[Run]] = {}
    for run in runs:
        by_env.setdefault((run.env, run.record["env_id"]), []).append(run)
    for (env, env_id), env_runs in by_env.items():
        grid = make_grid((r.record["budget"] for r in env_runs), grid_points)
        by_planner: dict[str, list[Run]] = {}
        for run in env_runs:
            by_planner.setdefault(run.record["planner"], []).append(run)
        for planner, group in by_planner.items():
            matrix = np.vstack([run_curve(r, grid) for r in group])
            backing = (~np.isnan(matrix)).sum(axis=0)
            keep = backing > 0
            p05, p50, p95 = np.nanpercentile(matrix[:, keep], PERCENTILES, axis=0)
            frames.append(
                pd.DataFrame(
                    {
                        "env": env,
                        "env_id": env_id,
                        "planner": planner,
                        "iteration": grid[keep],
                        "p05": p05,
                        "p50": p50,
                        "p95": p95,
                        "runs": backing[keep].astype(np.int64),
                        "reachable_total": float(
                            np.median([r.record["reachable_total"] for r in group])
                        ),
                    }
                )
            )
    curves = pd.concat(frames, ignore_index=True)[CURVE_COLUMNS]
    return sort_frame(curves, extra=["iteration"])


def sort_frame(frame: pd.DataFrame, extra: Sequence[str] = ()) -> pd.DataFrame:
    env_key, planner_key = order_key(ENV_ORDER), order_key(PLANNER_ORDER)
    keys = frame.apply(lambda r: (env_key(r["env"]), r["env_id"], planner_key(r["planner"])), 1)
    frame = frame.assign(_key=keys).sort_values(["_key", *extra], kind="stable")
    return frame.drop(columns="_key").reset_index(drop=True)


def runs_frame(runs: list[Run]) -> pd.DataFrame:
    rows = []
    for run in runs:
        r = run.record
        rows.append(
            {
                "env": run.env,
                "env_id": r["env_id"],
                "planner": r["planner"],
                "seed": r["seed"],
                "instance": r["instance"],
                "budget": int(r["budget"]),
                "saturated_at": run.saturation,  # +inf: not saturated within the budget
                "milestone_at": run.milestone_at,  # +inf: not reached; NaN: env has none
                "positions_found": int(r["positions_found"]),
                "positions_seeded": int(r["positions_seeded"]),
                "reachable_total": int(r["reachable_total"]),
                "iterations": int(r["iterations"]),
                "env_steps": int(r["env_steps"]),
                "wall_s": float(r["wall_s"]),
                "run_dir": str(run.dir),
            }
        )
    return sort_frame(pd.DataFrame(rows), extra=["seed", "instance"])


def reduction(planner_median: float, baseline_median: float) -> float:
    """1 - median(planner) / median(weighted_rrt): the paper's "x% fewer iterations".

    NaN when either median is not reached (+inf): the ratio is then only bounded, and
    summary.md states the bound."""
    if not (math.isfinite(planner_median) and math.isfinite(baseline_median)):
        return math.nan
    if baseline_median == 0:
        return math.nan
    return 1.0 - planner_median / baseline_median


def _iteration_stats(values: np.ndarray, prefix: str, reached: str) -> dict[str, float]:
    p05, p50, p95 = percentiles(values)
    return {
        reached: int(np.isfinite(values).sum()),
        f"{reached}_share": float(np.isfinite(values).mean()),
        f"{prefix}_p05": p05,
        f"{prefix}_p50": p50,
        f"{prefix}_p95": p95,
    }


def summary_frame(runs: pd.DataFrame) -> pd.DataFrame:
    """Per (env, env_id, planner): the summary table (see summary.md's footer for the rules).

    Saturation percentiles are over *all* runs, a run that did not saturate within its budget
    counting as +inf: a planner that rarely saturates is not flattered by dropping its failures,
    and a percentile that reaches the unsaturated runs is reported as not reached (+inf). The
    share of runs saturated stands beside them. Milestones (the first locked door) likewise."""
    rows = []
    for (env, env_id, planner), g in runs.groupby(["env", "env_id", "planner"], sort=False):
        row = {
            "env": env,
            "env_id": env_id,
            "planner": planner,
            "runs": len(g),
            "instances": g["instance"].nunique(),
            "budget": int(g["budget"].max()),
            "budget_min": int(g["budget"].min()),
            **_iteration_stats(g["saturated_at"].to_numpy(), "sat", "saturated"),
            "found_at_budget_p50": float(g["positions_found"].median()),
            "seeded_p50": float(g["positions_seeded"].median()),
            "reachable_total": float(g["reachable_total"].median()),
            "reachable_min": int(g["reachable_total"].min()),
            "reachable_max": int(g["reachable_total"].max()),
            "wall_s_p50": float(g["wall_s"].median()),
            "env_steps_p50": float(g["env_steps"].median()),
        }
        mark = milestone(env_id)
        row["milestone"] = mark[1] if mark else ""
        row["milestone_position"] = mark[0] if mark else np.nan
        if mark:
            row.update(_iteration_stats(g["milestone_at"].to_numpy(), "milestone", "reached"))
        rows.append(row)
    summary = pd.DataFrame(rows)
    for prefix in ("sat", "milestone"):
        if f"{prefix}_p50" not in summary:
            continue
        base = summary[summary["planner"] == BASELINE].set_index(["env", "env_id"])
        base = base[f"{prefix}_p50"]
        summary[f"{prefix}_reduction_vs_{BASELINE}"] = [
            math.nan
            if row.planner == BASELINE or (row.env, row.env_id) not in base.index
            else reduction(getattr(row, f"{prefix}_p50"), base[(row.env, row.env_id)])
            for row in summary.itertuples()
        ]
    return sort_frame(summary)


def pairwise_wins(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """wins[i, j] = 1 if a[i] < b[j] (A's run i is first), 1/2 on a tie, else 0."""
    a, b = np.asarray(a, float)[:, None], np.asarray(b, float)[None, :]
    return (a < b) + 0.5 * (a == b)


def probability_first(a: np.ndarray, b: np.ndarray) -> float:
    """P(a random run of A gets there before a random run of B), ties counting half."""
    return float(pairwise_wins(a, b).mean())


def bootstrap_comparison(
    a: np.ndarray,
    b: np.ndarray,
    resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
    confidence: float = CONFIDENCE,
) -> dict[str, float]:
    """Percentile-bootstrap CIs for median(a) - median(b), for 1 - median(a)/median(b) and for
    P(a run of A gets there before a run of B); A and B resampled independently (stratified).

    `a` and `b` must be finite: the caller censors unsaturated runs first. numpy only (scipy is
    not installed); scipy.stats.bootstrap(method="percentile") computes the same intervals."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    rng = np.random.default_rng(seed)
    ia = rng.integers(0, len(a), (resamples, len(a)))
    ib = rng.integers(0, len(b), (resamples, len(b)))
    med_a, med_b = np.median(a[ia], axis=1), np.median(b[ib], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        red = 1.0 - med_a / med_b
    # P(first) of every resample at once, from how often each run is drawn into it
    prob = ((_counts(ia, len(a)) @ pairwise_wins(a, b)) * _counts(ib, len(b))).sum(axis=1)
    prob /= len(a) * len(b)
    out = {
        "median_a": float(np.median(a)),
        "median_b": float(np.median(b)),
        "prob_a_first": probability_first(a, b),
    }
    out["diff"] = out["median_a"] - out["median_b"]
    out["reduction"] = reduction(out["median_a"], out["median_b"])
    tails = 100 * np.array([(1 - confidence) / 2, (1 + confidence) / 2])
    for name, sample in (("diff", med_a - med_b), ("reduction", red), ("prob", prob)):
        sample = sample[np.isfinite(sample)]
        low, high = np.percentile(sample, tails) if sample.size else (np.nan, np.nan)
        out[f"{name}_ci_low"], out[f"{name}_ci_high"] = float(low), float(high)
    return out


def _counts(index: np.ndarray, n: int) -> np.ndarray:
    """counts[r, i] = how many times run i is drawn into resample r."""
    rows = np.repeat(np.arange(index.shape[0]), index.shape[1])
    flat = np.bincount(rows * n + index.ravel(), minlength=index.shape[0] * n)
    return flat.reshape(index.shape[0], n).astype(float)


def _censored(stats: dict[str, float], censor: int) -> str:
    a, b = stats["median_a"] >= censor, stats["median_b"] >= censor
    return {(False, False): "none", (True, False): "planner", (False, True): "baseline"}.get(
        (a, b), "both"
    )


def comparisons_frame(runs: pd.DataFrame) -> pd.DataFrame:
    """Every planner against weighted RRT in the same env, on saturation and on the env's
    milestone (if it has one).

    Runs that did not get there count as C = (the largest budget among the two planners' runs)
    + 1: later than any iteration either could record, so medians, orderings and P(first) are
    those of "+inf", while the bootstrap stays finite. A median difference that rests on such
    runs is a bound: the true difference is at least that large, in that direction."""
    rows = []
    for (env, env_id), g in runs.groupby(["env", "env_id"], sort=False):
        base = g[g["planner"] == BASELINE]
        if base.empty:
            continue
        mark = milestone(env_id)
        metrics = [("saturation", "saturated_at")] + ([(mark[1], "milestone_at")] if mark else [])
        for metric, column in metrics:
            for planner, other in g[g["planner"] != BASELINE].groupby("planner", sort=False):
                censor = int(max(other["budget"].max(), base["budget"].max())) + 1
                a = np.minimum(other[column].to_numpy(), censor)
                b = np.minimum(base[column].to_numpy(), censor)
                stats = bootstrap_comparison(a, b)
                rows.append(
                    {
                        "env": env,
                        "env_id": env_id,
                        "metric": metric,
                        "planner": planner,
                        "baseline": BASELINE,
                        "runs": len(a),
                        "baseline_runs": len(b),
                        "not_reached": int((a == censor).sum()),
                        "baseline_not_reached": int((b == censor).sum()),
                        "censored_at": censor,
                        # which median rests on runs that did not get there (a bound then)
                        "median_censored": _censored(stats, censor),
                        "p50": stats["median_a"],
                        "baseline_p50": stats["median_b"],
                        "p50_diff": stats["diff"],
                        "diff_ci_low": stats["diff_ci_low"],
                        "diff_ci_high": stats["diff_ci_high"],
                        "reduction": stats["reduction"],
                        "reduction_ci_low": stats["reduction_ci_low"],
                        "reduction_ci_high": stats["reduction_ci_high"],
                        "prob_first": stats["prob_a_first"],
                        "prob_ci_low": stats["prob_ci_low"],
                        "prob_ci_high": stats["prob_ci_high"],
                        "resamples": BOOTSTRAP_RESAMPLES,
                        "bootstrap_seed": BOOTSTRAP_SEED,
                    }
                )
    if not rows:
        return pd.DataFrame(columns=["env", "env_id", "metric", "planner", "baseline"])
    return sort_frame(pd.DataFrame(rows))


def aggregate(dirs: Sequence[Path | str], grid: int = DEFAULT_GRID) -> Aggregate:
    """Read every complete run dir under `dirs` and aggregate it (nothing is written)."""
    if isinstance(grid, bool) or not isinstance(grid, int) or grid < 2:
        raise AggregateError(f"grid={grid!r} is not valid: it must be an integer >= 2")
    dirs = [Path(d) for d in dirs]
    if not dirs:
        raise AggregateError("no dirs given: pass one or more run or sweep dirs")
    runs, skipped = read_runs(dirs)
    table = runs_frame(runs)
    return Aggregate(
        runs=table,
        curves=curves_frame(runs, grid),
        summary=summary_frame(table),
        comparisons=comparisons_frame(table),
        inputs=dirs,
        skipped=skipped,
    )


# ---------------------------------------------------------------------------------- writing


def _iters(value: float, budget: int) -> str:
    """An iteration count for the table; +inf reads as "not reached within the budget"."""
    if math.isinf(value):
        return f">{budget}"
    return _num(value)


def _pct(value: float) -> str:
    return f"{100 * value:.0f}%"


def _num(value: float) -> str:
    return f"{value:.0f}" if float(value).is_integer() else f"{value:.1f}"


def _reduction_text(row: pd.Series, base: pd.Series | None, prefix: str) -> str:
    if row["planner"] == BASELINE or base is None:
        return ""
    value = row[f"{prefix}_reduction_vs_{BASELINE}"]
    if math.isfinite(value):
        return _pct(value)
    mine, theirs = row[f"{prefix}_p50"], base[f"{prefix}_p50"]
    # one median not reached within its budget: the reduction is only bounded
    if math.isfinite(mine) and theirs > 0:
        return f">{_pct(1 - mine / base['budget'])}"
    if math.isfinite(theirs) and theirs > 0:
        return f"<{_pct(1 - row['budget'] / theirs)}"
    return ""


def _table(header: list[str], rows: list[list[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines + [""]


def _share(n: float, runs: int, share: float) -> str:
    return f"{int(n)}/{runs} ({_pct(share)})"


def summary_markdown(agg: Aggregate, command: str) -> str:
    s = agg.summary
    skipped = f" ({len(agg.skipped)} incomplete run dirs skipped)" if agg.skipped else ""
    lines = ["# carrt aggregate", "", f"Made by `{command}` from {len(agg.runs)} runs{skipped}."]
    lines.append("")
    vs = f"fewer iterations than {BASELINE} (medians)"
    for (env, env_id), g in s.groupby(["env", "env_id"], sort=False):
        budgets = sorted({*g["budget_min"], *g["budget"]})
        lines += [f"## {env} (`{env_id}`), budget {'/'.join(map(str, budgets))}", ""]
        base = g[g["planner"] == BASELINE]
        base = base.iloc[0] if len(base) else None
        header = ["planner", "runs (instances)", "saturated", "saturation iteration: median"]
        header += ["5th pct", "95th pct", vs, "positions found at budget (median)", "reachable"]
        header += ["seeded (median)", "env steps (median)", "wall s/run (median)"]
        rows = []
        for _, row in g.iterrows():
            reach = _num(row["reachable_total"])
            if row["reachable_min"] != row["reachable_max"]:
                reach += f" ({row['reachable_min']}-{row['reachable_max']})"
            rows.append(
                [
                    row["planner"],
                    f"{row['runs']} ({row['instances']})",
                    _share(row["saturated"], row["runs"], row["saturated_share"]),
                    _iters(row["sat_p50"], row["budget"]),
                    _iters(row["sat_p05"], row["budget"]),
                    _iters(row["sat_p95"], row["budget"]),
                    _reduction_text(row, base, "sat"),
                    _num(row["found_at_budget_p50"]),
                    reach,
                    _num(row["seeded_p50"]),
                    _num(row["env_steps_p50"]),
                    f"{row['wall_s_p50']:.2f}",
                ]
            )
        lines += _table(header, rows)
        mark = milestone(env_id)
        if mark:
            lines += [f"Iterations to the {mark[1]} (the {_ordinal(mark[0])} position):", ""]
            header = ["planner", "runs", "reached", "median", "5th pct", "95th pct", vs]
            rows = [
                [
                    row["planner"],
                    row["runs"],
                    _share(row["reached"], row["runs"], row["reached_share"]),
                    _iters(row["milestone_p50"], row["budget"]),
                    _iters(row["milestone_p05"], row["budget"]),
                    _iters(row["milestone_p95"], row["budget"]),
                    _reduction_text(row, base, "milestone"),
                ]
                for _, row in g.iterrows()
            ]
            lines += _table(header, rows)
        comps = agg.comparisons
        comps = comps[(comps["env"] == env) & (comps["env_id"] == env_id)]
        for metric, c in comps.groupby("metric", sort=False):
            what = "saturation" if metric == "saturation" else f"the {metric}"
            lines += [f"Against {BASELINE}, iterations to {what} (95% bootstrap CIs):", ""]
            lines += [comparison_line(row) for _, row in c.iterrows()] + [""]
    lines += ["---", "", *FOOTER]
    return "\n".join(lines) + "\n"


def _ordinal(n: int) -> str:
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def comparison_line(c: pd.Series) -> str:
    def missed(n: int) -> str:
        return (
            ""
            if not n
            else f", {n} " + ("unsaturated" if c["metric"] == "saturation" else "never there")
        )

    verb = "saturates first" if c["metric"] == "saturation" else f"reaches the {c['metric']} first"

    def runs(n: int) -> str:
        return f"{n} run" if n == 1 else f"{n} runs"

    who = (
        f"- **{c['planner']}** ({runs(c['runs'])}{missed(c['not_reached'])}) vs "
        f"{c['baseline']} ({runs(c['baseline_runs'])}{missed(c['baseline_not_reached'])}): "
    )
    prob = (
        f"P({c['planner']} {verb}) = {c['prob_first']:.2f} "
        f"[{c['prob_ci_low']:.2f}, {c['prob_ci_high']:.2f}]"
    )
    censored = c["median_censored"]
    if censored == "both":
        return who + "neither median is reached within the budget; " + prob
    # a median resting on runs that did not get there makes the difference a bound
    diff_op, red_op = {"none": ("", ""), "baseline": ("<=", ">="), "planner": (">=", "<=")}[
        censored
    ]
    note = "" if censored == "none" else f" ({c[censored]}'s median is not reached: a bound)"
    return who + (
        f"median difference {diff_op}{c['p50_diff']:+.0f} [{c['diff_ci_low']:+.0f}, "
        f"{c['diff_ci_high']:+.0f}]{note}, {red_op}{_pct(c['reduction'])} fewer iterations "
        f"[{_pct(c['reduction_ci_low'])}, {_pct(c['reduction_ci_high'])}]; " + prob
    )


FOOTER = [
    "How to read this:",
    "",
    "- *Saturation iteration*: the iteration (RRT expansion) at which a run had found every "
    "reachable position of its map instance. Median, 5th and 95th percentiles (numpy, linear) "
    "over **all** runs of the row, a run that did not saturate within its budget counting as "
    "+inf: a percentile shown as `>B` is not reached within the budget B. *Saturated*: the runs "
    "saturated within their budget, and their share. Milestones are read the same way: on "
    "CascadingLockDoor, the iteration at which a run's count reaches 37 positions (room 1 holds "
    "36, so the run has opened the first locked door; the paper's 'second room').",
    f"- *Fewer iterations than {BASELINE}*: 1 - median / median of {BASELINE} in the same env "
    f"(the paper's headline). Blank for {BASELINE} itself, where it has no runs, or where "
    "neither median is reached; `>x`/`<x` where only one is (a bound).",
    "- *Positions found at budget*: the run's final count (a saturated run stays at the "
    "reachable total). *Reachable*: median over instances (min-max where it varies). *Seeded*: "
    "positions found before the first iteration (iteration 0). *Env steps* count every "
    "simulator step, seeding included.",
    f"- *Comparisons*: percentile bootstrap, {BOOTSTRAP_RESAMPLES:,} resamples of each "
    f"planner's runs independently, seed {BOOTSTRAP_SEED}; for the comparisons a run that did "
    "not get there within its budget counts as (largest budget of the two planners) + 1, so a "
    "median difference resting on such runs is a bound. *P(A first)* = P(A's iterations < B's) "
    "+ 1/2 P(equal) over all pairs of runs (two runs that never got there tie), as rliable's "
    "probability of improvement. A median difference < 0: A gets there in fewer iterations.",
    "- Curves (curves.parquet): positions found at iteration t = discoveries at iteration <= t "
    "(iteration 0: seeded); 5th/50th/95th percentiles across the runs backing each point "
    "(`runs`); a run that saturated stays at its final count, an unsaturated one ends at its "
    "budget.",
]


def write(agg: Aggregate, out: Path, command: str = "python -m carrt.aggregate") -> list[Path]:
    """Write the aggregate's files into `out`, each atomically; returns their paths."""
    out = Path(out)
    targets = {name: out / name for name in OUTPUTS}
    inputs = {Path(r) / name for r in agg.runs["run_dir"] for name in INPUTS}
    clash = [p for p in targets.values() if p.resolve() in inputs]
    if clash:  # cannot happen by name (see OUTPUTS), kept as the guarantee it is
        raise AggregateError(f"refusing to overwrite run files: {clash}")
    md = summary_markdown(agg, command)
    records.atomic_write(targets[CURVES], lambda t: agg.curves.to_parquet(t, index=False))
    records.atomic_write(targets[SUMMARY_CSV], lambda t: agg.summary.to_csv(t, index=False))
    records.atomic_write(targets[COMPARISONS_CSV], lambda t: agg.comparisons.to_csv(t, index=False))
    records.atomic_write(targets[SUMMARY_MD], lambda t: t.write_text(md))
    return list(targets.values())


# ------------------------------------------------------------------------------ command line


def _print_warning(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"carrt.aggregate: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m carrt.aggregate",
        description="Aggregate carrt run dirs: percentile curves, summary table, comparisons.",
    )
    parser.add_argument("dirs", nargs="+", type=Path, help="run dirs or sweep dirs (recursive)")
    parser.add_argument("--out", type=Path, help="output dir (default: the first DIR)")
    parser.add_argument(
        "--grid", type=int, default=DEFAULT_GRID, help="grid points per curve (default 201)"
    )
    args = parser.parse_args(argv)
    command = "python -m carrt.aggregate " + " ".join(sys.argv[1:] if argv is None else list(argv))
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = _print_warning
        try:
            agg = aggregate(args.dirs, grid=args.grid)
            paths = write(agg, args.out or args.dirs[0], command)
        except (AggregateError, RecordError) as e:
            print(f"carrt.aggregate: error: {e}", file=sys.stderr)
            return 2
    print(summary_markdown(agg, command), end="")
    for path in paths:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
