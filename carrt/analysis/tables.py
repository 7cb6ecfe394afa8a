"""The aggregate's tables: runs, percentile curves, the summary and the comparisons.

Imports `runs` and `stats` below it. Runs are grouped by (env, env_id, planner), where a run
of an experiment that varies something else (its config's `variant`, e.g. `weights=fwd30`)
stands as the planner `label(planner, variant)`, "weighted_rrt [weights=fwd30]". Every planner
is compared with BASELINE of its own variant in the same env where there is one, else with
BASELINE (the paper's headline: CA-RRT against weighted RRT), paired by instance where both ran
the same instances. A run that did not saturate counts as +inf in the percentiles (see
`summary_frame`), at the budget in the censored mean, and as budget + 1 in the bootstrap (see
`comparisons_frame`). On CascadingLockDoor the same statistics are also given for the
iterations to the first locked door (`runs.MILESTONES`), and on a map with regions (Distractors'
hallways) for each region's saturation.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from carrt import records
from carrt.analysis.runs import AggregateError, Run, find_run_dirs, milestone, read_runs
from carrt.analysis.stats import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    PERCENTILES,
    bootstrap_comparison,
    censored_mean,
    make_grid,
    percentiles,
    reduction,
    run_curve,
)
from carrt.checks import integer

DEFAULT_GRID = 201
# The paper's method and the baseline its headline compares it with; every planner is compared
# with BASELINE.
METHOD = "ca_rrt"
BASELINE = "weighted_rrt"
# Paper order first (Figures 3-5, then the extra baselines); planners and envs not listed follow
# in alphabetical order.
# Go-Explore as its authors ran it: the presets of the reference code's phase-1 scripts
# (conf/planner/go_explore_ref_*.yaml), shown beside carrt's variant `go_explore`
GO_EXPLORE_REFERENCE = (
    "go_explore_ref_montezuma",
    "go_explore_ref_pitfall",
    "go_explore_ref_downscaled",
)
PLANNER_ORDER = (
    "rrt",
    "weighted_rrt",
    "hs_rrt",
    "ca_rrt",
    "go_explore",
    *GO_EXPLORE_REFERENCE,
    "ca_go_explore",
    "frontier",
    "ca_frontier",
    "oracle",
)
# the reference every planner's median saturation is divided by ("x oracle")
ORACLE = "oracle"
ENV_ORDER = (
    "dual_hallway",
    "sideways",
    "distractors",
    "distractors_obstacles",
    "cascading_lock_door",
)

# The files of an aggregate dir
CURVES = "curves.parquet"
SUMMARY_CSV = "summary.csv"
SUMMARY_MD = "summary.md"
COMPARISONS_CSV = "comparisons.csv"
EXPLORERS_CSV = "explorers.csv"
OUTPUTS = (CURVES, SUMMARY_CSV, SUMMARY_MD, COMPARISONS_CSV, EXPLORERS_CSV)
# CA-RRT's two ideas (rollouts as the first states, the smoothed prior) on an explorer -> the
# explorer without them: what `explorers_frame` compares (issue #13)
ON_EXPLORER = {"ca_frontier": "frontier", "ca_go_explore": "go_explore"}
INPUTS = (records.RUN_JSON, records.DISCOVERIES, records.COVERAGE)  # never among OUTPUTS

CURVE_COLUMNS = [
    "env",
    "env_id",
    "planner",
    "variant",
    "iteration",
    "p05",
    "p50",
    "p95",
    "runs",
    "reachable_total",
]


@dataclass
class Aggregate:
    runs: pd.DataFrame  # one row per run
    curves: pd.DataFrame
    summary: pd.DataFrame
    comparisons: pd.DataFrame
    explorers: pd.DataFrame = field(default_factory=pd.DataFrame)  # `explorers_frame`
    inputs: list[Path] = field(default_factory=list)
    skipped: list[Path] = field(default_factory=list)


def label(planner: str, variant: str) -> str:
    """How the tables name a planner's runs of a variant: "ca_rrt [bc.seed=3]"."""
    return f"{planner} [{variant}]" if variant else planner


def baseline_of(variant: str, planners: Sequence[str]) -> str:
    """The baseline a variant's planners are compared with: BASELINE of the same variant where
    it ran, else BASELINE itself."""
    mine = label(BASELINE, variant)
    return mine if mine in planners else BASELINE


def order_key(order: Sequence[str]):
    return lambda name: (order.index(name), "") if name in order else (len(order), name)


def _name_and_variant(planner: str) -> tuple[str, str]:
    name, _, variant = planner.partition(" [")
    return name, variant.rstrip("]")


def sort_frame(frame: pd.DataFrame, extra: Sequence[str] = ()) -> pd.DataFrame:
    env_key, planner_key = order_key(ENV_ORDER), order_key(PLANNER_ORDER)

    def key(r):
        name, variant = _name_and_variant(r["planner"])
        return (env_key(r["env"]), r["env_id"], variant != "", variant, planner_key(name))

    keys = frame.apply(key, 1)
    frame = frame.assign(_key=keys).sort_values(["_key", *extra], kind="stable")
    return frame.drop(columns="_key").reset_index(drop=True)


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
            by_planner.setdefault(label(run.record["planner"], run.variant), []).append(run)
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
                        "variant": group[0].variant,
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


def runs_frame(runs: list[Run]) -> pd.DataFrame:
    rows = []
    for run in runs:
        r = run.record
        rows.append(
            {
                "env": run.env,
                "env_id": r["env_id"],
                "planner": label(r["planner"], run.variant),
                "planner_name": r["planner"],
                "variant": run.variant,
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
                "recipe": recipe(r.get("config") or {}),
                **{f"{REGION}{name}_at": at for name, at in run.regions.items()},
            }
        )
    return sort_frame(pd.DataFrame(rows), extra=["seed", "instance"])


# Variants pooled into one more group each: a policy's training seed. The runs of a planner
# under every `bc.seed=<k>` variant, and its runs without a variant (bc.seed 0: conf/bc/*.yaml),
# are also summarized together as "<planner> [bc.seed=pooled]": the spread across policies is
# in the per-seed rows, the pooled median beside them.
POOLED_SEED = "bc.seed=pooled"


def with_pools(runs: pd.DataFrame) -> pd.DataFrame:
    """`runs` and the pooled groups' rows (POOLED_SEED) where a planner ran under bc.seed
    variants."""
    seeded = runs["variant"].str.fullmatch(r"bc\.seed=\d+")
    pools = []
    for name in runs.loc[seeded, "planner_name"].unique():
        mine = runs[(runs["planner_name"] == name) & (seeded | (runs["variant"] == ""))]
        for _, group in mine.groupby(["env", "env_id"], sort=False):
            if (group["variant"] == "").any():
                pools.append(group.assign(planner=label(name, POOLED_SEED), variant=POOLED_SEED))
    return runs if not pools else sort_frame(pd.concat([runs, *pools], ignore_index=True))


# what may differ between the runs of one group: the map, the stream, where it was filed
PER_RUN = ("seed", "instance", "figure", "scale", "progress", "coverage")


class MixedGroupWarning(UserWarning):
    """Runs grouped together (same env, planner and variant) were made with different configs:
    a variant that was not named (e.g. weights=paper_fit run without `variant`)."""


def recipe(config: dict) -> str:
    """A run's config without what varies from run to run of one experiment (PER_RUN)."""
    import hashlib
    import json

    kept = {k: v for k, v in config.items() if k not in PER_RUN}
    if not (kept.get("bug") or {}).get("kinds"):
        # no bugs planted: the same run as a record from before the key (carrt.run.config_hash)
        kept.pop("bug", None)
    return hashlib.sha256(json.dumps(kept, sort_keys=True, default=str).encode()).hexdigest()[:12]


def check_groups(runs: pd.DataFrame) -> None:
    """Warn where one group holds runs of different recipes (MixedGroupWarning)."""
    if "recipe" not in runs:
        return
    for (env, env_id, planner), g in runs.groupby(["env", "env_id", "planner"], sort=False):
        if g["recipe"].nunique() > 1:
            warnings.warn(
                f"{env} ({env_id}) / {planner}: {g['recipe'].nunique()} different configs in one "
                "group "
                f"(e.g. {g['run_dir'].iloc[0]} and "
                f"{g.loc[g['recipe'] != g['recipe'].iloc[0], 'run_dir'].iloc[0]}): name what "
                "differs in the config's `variant`",
                MixedGroupWarning,
                stacklevel=2,
            )


# runs_frame's column of a region's saturation: f"{REGION}{name}_at"
REGION = "region_"


def regions(frame: pd.DataFrame) -> list[str]:
    """The regions some run of `frame` reports (runs_frame's region columns), sorted."""
    return sorted(c[len(REGION) : -3] for c in frame.columns if c.startswith(REGION))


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
        sat = g["saturated_at"].to_numpy()
        mean, censored = censored_mean(sat, float(g["budget"].max()))
        row = {
            "env": env,
            "env_id": env_id,
            "planner": planner,
            "planner_name": g["planner_name"].iloc[0],
            "variant": g["variant"].iloc[0],
            "runs": len(g),
            "instances": g["instance"].nunique(),
            "budget": int(g["budget"].max()),
            "budget_min": int(g["budget"].min()),
            **_iteration_stats(sat, "sat", "saturated"),
            # unsaturated runs counted at the budget: a lower bound when sat_mean_censored > 0
            "sat_mean": mean,
            "sat_mean_censored": censored,
            "found_at_budget_p50": float(g["positions_found"].median()),
            "seeded_p50": float(g["positions_seeded"].median()),
            "seeded_mean": float(g["positions_seeded"].mean()),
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
        for name in regions(g):
            values = g[f"{REGION}{name}_at"].to_numpy()
            if not np.isnan(values).all():
                row.update(_iteration_stats(values, f"{REGION}{name}", f"{REGION}{name}_saturated"))
        rows.append(row)
    summary = pd.DataFrame(rows)
    medians = summary.set_index(["env", "env_id", "planner"])
    prefixes = ["sat", "milestone"] + [f"{REGION}{name}" for name in regions(runs)]
    for prefix in prefixes:
        if f"{prefix}_p50" not in summary:
            continue
        column = []
        for row in summary.itertuples():
            planners = summary[(summary.env == row.env) & (summary.env_id == row.env_id)].planner
            base = baseline_of(row.variant, list(planners))
            key = (row.env, row.env_id, base)
            column.append(
                math.nan
                if row.planner == base or key not in medians.index
                else reduction(getattr(row, f"{prefix}_p50"), medians.loc[key, f"{prefix}_p50"])
            )
        # against the baseline of its own variant (baseline_of), like the comparisons
        summary[f"{prefix}_reduction_vs_{BASELINE}"] = column
    summary["sat_x_oracle"] = x_oracle(runs, summary)
    return sort_frame(summary)


def x_oracle(runs: pd.DataFrame, summary: pd.DataFrame) -> list[float]:
    """Per summary row: the planner's median saturation iteration divided by the oracle's median
    on the same instances of the same env (+inf where the planner's median is not reached; NaN
    where the oracle saturated on none of them, or did not run)."""
    oracle = runs[runs["planner"] == ORACLE]
    out = []
    for row in summary.itertuples():
        mine = runs[
            (runs["env"] == row.env)
            & (runs["env_id"] == row.env_id)
            & (runs["planner"] == row.planner)
        ]
        theirs = oracle[
            (oracle["env"] == row.env)
            & (oracle["env_id"] == row.env_id)
            & oracle["instance"].isin(mine["instance"])
        ]["saturated_at"].to_numpy(dtype=float)
        theirs = theirs[np.isfinite(theirs)]
        if not len(theirs):
            out.append(math.nan)
            continue
        out.append(float(row.sat_p50) / float(np.median(theirs)))
    return out


def _censored(a: np.ndarray, b: np.ndarray, censor: int) -> str:
    """Which median rests on runs that did not get there: at least half of a sample censored
    (with an even count and exactly half, the median averages a censored value in)."""
    ca, cb = 2 * (a >= censor).sum() >= a.size, 2 * (b >= censor).sum() >= b.size
    return {(False, False): "none", (True, False): "planner", (False, True): "baseline"}.get(
        (bool(ca), bool(cb)), "both"
    )


def paired_samples(a: pd.DataFrame, b: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame, bool]:
    """(a, b, paired): the two planners' runs aligned by instance when both ran the same
    instances, b once each and a the same number of times each (once in the paper's sweeps,
    seed = instance; once per training seed in a pooled group), a sorted by instance;
    otherwise as they are, unpaired (HS-RRT runs on one instance only)."""
    ia, ib = a["instance"], b["instance"]
    counts = ia.value_counts()
    if ib.is_unique and set(ia) == set(ib) and len(ib) > 1 and counts.nunique() == 1:
        order = ["instance", "variant"] if "variant" in a else ["instance"]
        return a.sort_values(order, kind="stable"), b.sort_values("instance"), True
    return a, b, False


def comparisons_frame(runs: pd.DataFrame) -> pd.DataFrame:
    """Every planner against the baseline of its variant (`baseline_of`) in the same env, on
    saturation, on the env's milestone (if it has one) and on each region's saturation.

    Runs that did not get there count as C = (the largest budget among the two planners' runs)
    + 1: later than any iteration either could record, so medians, orderings and P(first) are
    those of "+inf", while the bootstrap stays finite. A median difference that rests on such
    runs is a bound: the true difference is at least that large, in that direction. Planners
    that ran the same instances are compared pair by pair (`paired_samples`)."""
    rows = []
    for (env, env_id), g in runs.groupby(["env", "env_id"], sort=False):
        mark = milestone(env_id)
        metrics = [("saturation", "saturated_at")] + ([(mark[1], "milestone_at")] if mark else [])
        metrics += [
            (f"{REGION}{name}", f"{REGION}{name}_at")
            for name in regions(g)
            if not g[f"{REGION}{name}_at"].isna().all()
        ]
        planners = list(g["planner"].unique())
        for metric, column in metrics:
            for planner, other in g.groupby("planner", sort=False):
                baseline = baseline_of(other["variant"].iloc[0], planners)
                base = g[g["planner"] == baseline]
                if planner == baseline or base.empty:
                    continue
                rows.append(_compared(env, env_id, metric, column, planner, other, baseline, base))
    if not rows:
        return pd.DataFrame(columns=["env", "env_id", "metric", "planner", "baseline"])
    return sort_frame(pd.DataFrame(rows))


def explorers_frame(runs: pd.DataFrame) -> pd.DataFrame:
    """Each planner that puts CA-RRT's two ideas on an explorer against that explorer
    (`ON_EXPLORER`), in every env both ran, on saturation: does behaviour cloning still help
    a strong explorer? Compared as `comparisons_frame` compares (pair by pair on the same
    instances, unsaturated runs censored)."""
    rows = []
    for (env, env_id), g in runs.groupby(["env", "env_id"], sort=False):
        for planner, explorer in ON_EXPLORER.items():
            other, base = g[g["planner"] == planner], g[g["planner"] == explorer]
            if not other.empty and not base.empty:
                args = (planner, other, explorer, base)
                rows.append(_compared(env, env_id, "saturation", "saturated_at", *args))
    if not rows:
        return pd.DataFrame(columns=["env", "env_id", "metric", "planner", "baseline"])
    return sort_frame(pd.DataFrame(rows))


def _compared(env, env_id, metric, column, planner, other, baseline, base) -> dict[str, Any]:
    """One row of `comparisons_frame`: `planner`'s runs (`other`) against `baseline`'s (`base`)
    on `column`."""
    other, base, paired = paired_samples(other, base)
    censor = int(max(other["budget"].max(), base["budget"].max())) + 1
    a = np.minimum(other[column].to_numpy(), censor)
    b = np.minimum(base[column].to_numpy(), censor)
    if paired and len(a) > len(b):  # several runs per instance: its row of them
        a = a.reshape(len(b), -1)
    stats = bootstrap_comparison(a, b, paired=paired)
    return {
        "env": env,
        "env_id": env_id,
        "metric": metric,
        "planner": planner,
        "baseline": baseline,
        "paired": paired,
        "runs": a.size,
        "baseline_runs": len(b),
        "not_reached": int((a == censor).sum()),
        "baseline_not_reached": int((b == censor).sum()),
        "censored_at": censor,
        # which median rests on runs that did not get there (a bound then)
        "median_censored": _censored(a, b, censor),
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


def aggregate(dirs: Sequence[Path | str], grid: int = DEFAULT_GRID) -> Aggregate:
    """Read every complete run dir under `dirs` and aggregate it (nothing is written)."""
    integer("grid", grid, minimum=2, error=AggregateError)
    dirs = [Path(d) for d in dirs]
    if not dirs:
        raise AggregateError("no dirs given: pass one or more run or sweep dirs")
    runs, skipped = read_runs(dirs)
    table = runs_frame(runs)
    check_groups(table)
    pooled = with_pools(table)
    return Aggregate(
        runs=table,
        curves=curves_frame(runs, grid),
        summary=summary_frame(pooled),
        comparisons=comparisons_frame(pooled),
        explorers=explorers_frame(pooled),
        inputs=dirs,
        skipped=skipped,
    )


def read_csv(path: Path) -> pd.DataFrame:
    """An aggregate's csv, with its text columns as written: the empty variant stays ""."""
    frame = pd.read_csv(path)
    if "variant" in frame:
        frame["variant"] = frame["variant"].astype(object).where(frame["variant"].notna(), "")
    return frame


def load(
    dirs: Sequence[Path | str], grid: int = DEFAULT_GRID, from_aggregate: bool = False
) -> Aggregate:
    """The aggregate of `dirs`: recomputed from their run dirs (the records are the source of
    truth), or, where they hold none or `from_aggregate` says so, read from aggregate dirs
    (curves.parquet, summary.csv, comparisons.csv, explorers.csv, as `carrt.aggregate` wrote
    them)."""
    dirs = [Path(d) for d in dirs]
    for d in dirs:
        if not d.is_dir():
            raise AggregateError(f"{d}: no such directory (expected run, sweep or aggregate dir)")
    if not from_aggregate:
        complete, incomplete = find_run_dirs(dirs)
        if complete or incomplete:
            return aggregate(dirs, grid)
    missing = [d for d in dirs if not (d / CURVES).is_file()]
    if missing:
        where = ", ".join(str(d) for d in missing)
        raise AggregateError(
            f"no run dirs (with {records.RUN_JSON}) and no {CURVES} (from python -m "
            f"carrt.aggregate) under {where}"
        )
    curves = pd.concat([pd.read_parquet(d / CURVES) for d in dirs], ignore_index=True)
    if "variant" not in curves:  # an aggregate from before variants
        curves["variant"] = ""

    def both(name: str) -> pd.DataFrame:
        frames = [read_csv(d / name) for d in dirs if (d / name).is_file()]
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()

    return Aggregate(
        runs=pd.DataFrame(),
        curves=sort_frame(curves),
        summary=both(SUMMARY_CSV),
        comparisons=both(COMPARISONS_CSV),
        explorers=both(EXPLORERS_CSV),
    )
