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

A game without ground truth (Atari, carrt.games) has no saturation: its runs have tables of
their own (`game_curves_frame`, `game_summary_frame`, `game_comparisons_frame`, the files
GAME_OUTPUTS), its cells and rooms found against frames, at the same frames for every planner,
and the minigrid tables never see them.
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
# The files of a games' aggregate (runs without ground truth)
GAME_CURVES = "games_curves.parquet"
GAME_SUMMARY_CSV = "games_summary.csv"
GAME_COMPARISONS_CSV = "games_comparisons.csv"
GAME_OUTPUTS = (GAME_CURVES, GAME_SUMMARY_CSV, GAME_COMPARISONS_CSV)
# What a game's run is measured by: the rooms it reached (a game with a room byte) and the cells
GAME_MEASURES = ("rooms", "cells")
# The shares of the frame budget at which games_summary.csv gives the coverage: the budget and
# two earlier points, so that a table shows how the curves run as well as where they end
GAME_CHECKPOINTS = (0.25, 0.5, 1.0)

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
    # the runs of games without ground truth, and their frames (empty without such runs)
    game_runs: pd.DataFrame = field(default_factory=pd.DataFrame)  # `game_runs_frame`
    game_curves: pd.DataFrame = field(default_factory=pd.DataFrame)
    game_summary: pd.DataFrame = field(default_factory=pd.DataFrame)
    game_comparisons: pd.DataFrame = field(default_factory=pd.DataFrame)

    @property
    def has_minigrid(self) -> bool:
        return not self.curves.empty

    @property
    def has_games(self) -> bool:
        return not self.game_curves.empty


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
    planner = kept.get("planner")
    if isinstance(planner, dict):  # a game's key, null on minigrid: as before the key (ditto)
        kept["planner"] = {
            k: v
            for k, v in planner.items()
            if not (k in records.GAME_ONLY_PLANNER_KEYS and v is None)
        }
    return hashlib.sha256(json.dumps(kept, sort_keys=True, default=str).encode()).hexdigest()[:12]


def check_groups(runs: pd.DataFrame, keys: Sequence[str] = ("env", "env_id", "planner")) -> None:
    """Warn where one group (of `keys`, the planner last) holds runs of different recipes
    (MixedGroupWarning)."""
    if "recipe" not in runs:
        return
    for (env, env_id, *more, planner), g in runs.groupby(list(keys), sort=False):
        if g["recipe"].nunique() > 1:
            where = ", ".join(
                [env_id, *(f"{k} {v}" for k, v in zip(keys[2:-1], more, strict=True))]
            )
            warnings.warn(
                f"{env} ({where}) / {planner}: {g['recipe'].nunique()} different configs in one "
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


def paired_comparison(
    other: pd.DataFrame, base: pd.DataFrame, column: str, cap: float | None = None
) -> tuple[np.ndarray, np.ndarray, bool, dict[str, float]]:
    """`other`'s runs against `base`'s on the measure `column` (each value at most `cap` where
    it is given), paired by instance where `paired_samples` pairs them: (a, b, paired,
    `bootstrap_comparison`'s statistics of a against b), a holding a row per instance where
    `other` ran each instance several times. The comparisons of minigrid and of the games
    alike."""
    other, base, paired = paired_samples(other, base)
    a, b = other[column].to_numpy(), base[column].to_numpy()
    if cap is not None:
        a, b = np.minimum(a, cap), np.minimum(b, cap)
    if paired and len(a) > len(b):  # several runs per instance: its row of them
        a = a.reshape(len(b), -1)
    return a, b, paired, bootstrap_comparison(a, b, paired=paired)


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
    censor = int(max(other["budget"].max(), base["budget"].max())) + 1
    a, b, paired, stats = paired_comparison(other, base, column, cap=censor)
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


# what a game's group is, beside a minigrid group's (env, env_id, planner): its cell kind too,
# since two cell kinds count different things
GAME_KEYS = ("env", "env_id", "cell", "planner")


def _game_groups(runs: list[Run]) -> dict[tuple[str, str, str], dict[str, list[Run]]]:
    """The runs by game (env, env_id, cell kind), then by planner label, in the runs' order."""
    out: dict[tuple[str, str, str], dict[str, list[Run]]] = {}
    for run in runs:
        key = (run.env, run.record["env_id"], str(run.game.get("cell", "")))
        out.setdefault(key, {}).setdefault(label(run.record["planner"], run.variant), []).append(
            run
        )
    return out


def found_by(run: Run, measure: str, frames: np.ndarray) -> np.ndarray:
    """The run's `measure` ("cells" or "rooms") found within each of `frames`; NaN beyond the
    frames it was known for, and NaN for rooms on a game without. A run is known up to the
    frames it played, or, where it ended on its own before its budget (a planner with nothing
    left to try: Frontier with every pair tried), up to its whole frame budget: what it found
    is all it would have found, as a minigrid run's coverage stays flat past its saturation."""
    frames = np.asarray(frames, dtype=np.int64)
    found = run.cell_frames if measure == "cells" else run.room_frames
    if found is None:
        return np.full(frames.shape, np.nan)
    counts = np.searchsorted(np.sort(found), frames, side="right").astype(float)
    counts[frames > run.known_frames] = np.nan
    return counts


def _game_grid(group: dict[str, list[Run]], points: int) -> np.ndarray:
    """0 to the game's largest frame budget in `points` steps, with every run's frame budget
    and every checkpoint of it (GAME_CHECKPOINTS) on the grid."""
    budgets = {r.frame_budget for runs in group.values() for r in runs}
    marks = {int(round(share * b)) for b in budgets for share in GAME_CHECKPOINTS}
    return np.unique(np.concatenate([make_grid(budgets, points), sorted(marks)]))


def game_runs_frame(runs: list[Run]) -> pd.DataFrame:
    """One row per run of a game without ground truth: what it found within its frame budget
    and in all, and what it cost."""
    rows = []
    for run in runs:
        r, g = run.record, run.game
        budget = np.array([run.frame_budget])
        rows.append(
            {
                "env": run.env,
                "env_id": r["env_id"],
                "game": str(g.get("game", r["env_id"])),
                "cell": str(g.get("cell", "")),
                "planner": label(r["planner"], run.variant),
                "planner_name": r["planner"],
                "variant": run.variant,
                "seed": r["seed"],
                "instance": r["instance"],
                "budget": int(r["budget"]),
                "frame_budget": run.frame_budget,
                "frames": run.frames,
                "cells_at_budget": float(found_by(run, "cells", budget)[0]),
                "rooms_at_budget": float(found_by(run, "rooms", budget)[0]),
                "cells_found": int(r["positions_found"]),
                "rooms_found": np.nan if g.get("rooms_found") is None else int(g["rooms_found"]),
                "best_score": float(g.get("best_score", np.nan)),
                "lives_lost": float(g.get("lives_lost", np.nan)),
                "iterations": int(r["iterations"]),
                "env_steps": int(r["env_steps"]),
                "wall_s": float(r["wall_s"]),
                "run_dir": str(run.dir),
                "recipe": recipe(r.get("config") or {}),
            }
        )
    return sort_frame(pd.DataFrame(rows), extra=["cell", "seed", "instance"])


def game_curves_frame(runs: list[Run], grid_points: int) -> pd.DataFrame:
    """Per game (env, env_id, cell kind), planner and measure: the 5th/50th/95th percentiles
    of what the runs found against frames, on a grid shared by every planner of that game (0 to
    its largest frame budget), over the runs that played that far."""
    frames = []
    for (env, env_id, cell), group in _game_groups(runs).items():
        grid = _game_grid(group, grid_points)
        for planner, part in group.items():
            for measure in GAME_MEASURES:
                matrix = np.vstack([found_by(r, measure, grid) for r in part])
                backing = (~np.isnan(matrix)).sum(axis=0)
                keep = backing > 0
                if not keep.any():  # rooms of a game without a room byte
                    continue
                p05, p50, p95 = np.nanpercentile(matrix[:, keep], PERCENTILES, axis=0)
                frames.append(
                    pd.DataFrame(
                        {
                            "env": env,
                            "env_id": env_id,
                            "game": str(part[0].game.get("game", env_id)),
                            "cell": cell,
                            "planner": planner,
                            "variant": part[0].variant,
                            "measure": measure,
                            "frames": grid[keep],
                            "p05": p05,
                            "p50": p50,
                            "p95": p95,
                            "runs": backing[keep].astype(np.int64),
                            "frame_budget": max(r.frame_budget for r in part),
                        }
                    )
                )
    curves = pd.concat(frames, ignore_index=True)
    measure = curves["measure"].map(GAME_MEASURES.index)
    curves = curves.assign(_measure=measure)
    return sort_frame(curves, extra=["cell", "_measure", "frames"]).drop(columns="_measure")


def game_summary_frame(runs: list[Run]) -> pd.DataFrame:
    """Per game, planner and checkpoint (the shares GAME_CHECKPOINTS of the planner's frame
    budget): the 5th/50th/95th percentiles over runs of the rooms and cells found within those
    frames, and the runs' whole-run medians (best score, lives lost, frames, wall time)."""
    rows = []
    for (env, env_id, cell), group in _game_groups(runs).items():
        for planner, part in group.items():
            budget = max(r.frame_budget for r in part)
            marks = np.array([int(round(s * budget)) for s in GAME_CHECKPOINTS])
            found = {m: np.vstack([found_by(r, m, marks) for r in part]) for m in GAME_MEASURES}
            for k, share in enumerate(GAME_CHECKPOINTS):
                row = {
                    "env": env,
                    "env_id": env_id,
                    "game": str(part[0].game.get("game", env_id)),
                    "cell": cell,
                    "planner": planner,
                    "planner_name": part[0].record["planner"],
                    "variant": part[0].variant,
                    "share": share,
                    "frames": int(marks[k]),
                    "frame_budget": budget,
                    "budget": max(int(r.record["budget"]) for r in part),
                    "runs": int((~np.isnan(found["cells"][:, k])).sum()),
                    "instances": len({r.record["instance"] for r in part}),
                }
                for measure, matrix in found.items():
                    values = matrix[:, k][~np.isnan(matrix[:, k])]
                    qs = np.percentile(values, PERCENTILES) if values.size else [np.nan] * 3
                    for q, v in zip(PERCENTILES, qs, strict=True):
                        row[f"{measure}_p{q:02d}"] = float(v)
                for name, values in (
                    ("best_score", [r.game.get("best_score", np.nan) for r in part]),
                    ("lives_lost", [r.game.get("lives_lost", np.nan) for r in part]),
                    ("run_frames", [r.frames for r in part]),
                    ("wall_s", [r.record["wall_s"] for r in part]),
                ):
                    row[f"{name}_p50"] = float(np.median(np.asarray(values, dtype=float)))
                rows.append(row)
    return sort_frame(pd.DataFrame(rows), extra=["cell", "share"])


def game_comparisons_frame(runs: list[Run]) -> pd.DataFrame:
    """Every planner of a game against the baseline of its variant (`baseline_of`) on that
    game, on the rooms and the cells found within the same frames (the smaller of the two
    planners' frame budgets), paired by instance where both ran the same instances
    (`paired_samples`), with `bootstrap_comparison`'s CIs: the median difference, the gain
    (median / baseline's median - 1, the reduction's opposite: more is better here) and the
    probability that a run of the planner finds more than the baseline's (ties half)."""
    rows = []
    for (env, env_id, cell), group in _game_groups(runs).items():
        for planner, part in group.items():
            baseline = baseline_of(part[0].variant, list(group))
            if planner == baseline or baseline not in group:
                continue
            base = group[baseline]
            frames = min(r.frame_budget for r in (*part, *base))
            for measure in GAME_MEASURES:
                row = _game_compared(part, base, measure, frames)
                if row is not None:
                    where = {"env": env, "env_id": env_id, "game": str(part[0].game.get("game"))}
                    rows.append(
                        {**where, "cell": cell, "planner": planner, "baseline": baseline, **row}
                    )
    if not rows:
        return pd.DataFrame(columns=["env", "env_id", "cell", "measure", "planner", "baseline"])
    frame = pd.DataFrame(rows)
    frame = frame.assign(_measure=frame["measure"].map(GAME_MEASURES.index))
    return sort_frame(frame, extra=["cell", "_measure"]).drop(columns="_measure")


def _game_compared(part: list[Run], base: list[Run], measure: str, frames: int) -> dict | None:
    """One row of `game_comparisons_frame`, None where neither found any (a game without
    rooms) or a run did not play that far."""

    def frame(group: list[Run]) -> pd.DataFrame:
        values = [float(found_by(r, measure, np.array([frames]))[0]) for r in group]
        return pd.DataFrame(
            {
                "instance": [r.record["instance"] for r in group],
                "variant": [r.variant for r in group],
                "value": values,
            }
        )

    other, theirs = frame(part), frame(base)
    if other["value"].isna().any() or theirs["value"].isna().any():
        return None
    a, b, paired, stats = paired_comparison(other, theirs, "value")
    # the statistics are of "a before b" (fewer iterations); here more is better, so the gain
    # is the reduction's opposite and P(more) the complement of P(first)
    return {
        "measure": measure,
        "frames": frames,
        "paired": paired,
        "runs": a.size,
        "baseline_runs": len(b),
        "p50": stats["median_a"],
        "baseline_p50": stats["median_b"],
        "p50_diff": stats["diff"],
        "diff_ci_low": stats["diff_ci_low"],
        "diff_ci_high": stats["diff_ci_high"],
        # + 0.0: no negative zero
        "gain": -stats["reduction"] + 0.0,
        "gain_ci_low": -stats["reduction_ci_high"] + 0.0,
        "gain_ci_high": -stats["reduction_ci_low"] + 0.0,
        "prob_more": 1.0 - stats["prob_a_first"],
        "prob_ci_low": 1.0 - stats["prob_ci_high"],
        "prob_ci_high": 1.0 - stats["prob_ci_low"],
        "resamples": BOOTSTRAP_RESAMPLES,
        "bootstrap_seed": BOOTSTRAP_SEED,
    }


def aggregate(
    dirs: Sequence[Path | str], grid: int = DEFAULT_GRID, planners: Sequence[str] | None = None
) -> Aggregate:
    """Read every complete run dir under `dirs` and aggregate it (nothing is written): the runs
    with ground truth (minigrid) into the curves, summary and comparisons, those of games
    without it (Atari) into the game frames. `planners`: only the runs of these (`make paper`:
    the paper's own, where `make figures` has filed every planner's runs beside them)."""
    integer("grid", grid, minimum=2, error=AggregateError)
    dirs = [Path(d) for d in dirs]
    if not dirs:
        raise AggregateError("no dirs given: pass one or more run or sweep dirs")
    every, skipped = read_runs(dirs)
    if planners is not None:
        there = sorted({r.record["planner"] for r in every})
        unknown = [p for p in planners if p not in there]
        if unknown:
            raise AggregateError(
                f"--planners: {', '.join(unknown)} has no runs under "
                f"{', '.join(str(d) for d in dirs)}: choose among {', '.join(there)}"
            )
        every = [r for r in every if r.record["planner"] in planners]
    runs = [r for r in every if r.has_ground_truth]
    games = [r for r in every if not r.has_ground_truth]
    out = Aggregate(
        runs=pd.DataFrame(),
        curves=pd.DataFrame(),
        summary=pd.DataFrame(),
        comparisons=pd.DataFrame(),
        inputs=dirs,
        skipped=skipped,
    )
    if runs:
        table = runs_frame(runs)
        check_groups(table)
        pooled = with_pools(table)
        out.runs = table
        out.curves = curves_frame(runs, grid)
        out.summary = summary_frame(pooled)
        out.comparisons = comparisons_frame(pooled)
        out.explorers = explorers_frame(pooled)
    if games:
        table = game_runs_frame(games)
        check_groups(table, GAME_KEYS)
        out.game_runs = table
        out.game_curves = game_curves_frame(games, grid)
        out.game_summary = game_summary_frame(games)
        out.game_comparisons = game_comparisons_frame(games)
    return out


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
    missing = [d for d in dirs if not (d / CURVES).is_file() and not (d / GAME_CURVES).is_file()]
    if missing:
        where = ", ".join(str(d) for d in missing)
        raise AggregateError(
            f"no run dirs (with {records.RUN_JSON}) and no {CURVES} or {GAME_CURVES} (from "
            f"python -m carrt.aggregate) under {where}"
        )

    def parquet(name: str) -> pd.DataFrame:
        frames = [pd.read_parquet(d / name) for d in dirs if (d / name).is_file()]
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()

    def both(name: str) -> pd.DataFrame:
        frames = [read_csv(d / name) for d in dirs if (d / name).is_file()]
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()

    curves = parquet(CURVES)
    if not curves.empty and "variant" not in curves:  # an aggregate from before variants
        curves["variant"] = ""
    game_curves = parquet(GAME_CURVES)
    return Aggregate(
        runs=pd.DataFrame(),
        curves=sort_frame(curves) if not curves.empty else curves,
        summary=both(SUMMARY_CSV),
        comparisons=both(COMPARISONS_CSV),
        explorers=both(EXPLORERS_CSV),
        game_curves=game_curves,
        game_summary=both(GAME_SUMMARY_CSV),
        game_comparisons=both(GAME_COMPARISONS_CSV),
    )
