"""summary.md, and an aggregate dir written whole: curves.parquet, summary.csv/.md,
comparisons.csv, explorers.csv, and for the games without ground truth games_curves.parquet,
games_summary.csv and games_comparisons.csv.

Imports `tables`, `markdown` and `games` below it (and `stats` for the bootstrap's settings).
The rules for reading the tables are the footers, `templates/summary_footer.md` and
`templates/summary_games_footer.md`. An aggregate without runs of one kind writes none of that
kind's files, and removes those an earlier aggregate left in the dir: the dir holds the
aggregate of the runs it was given.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from carrt import records
from carrt.analysis import games
from carrt.analysis import markdown as md
from carrt.analysis.runs import AggregateError, milestone
from carrt.analysis.stats import BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED
from carrt.analysis.tables import (
    BASELINE,
    COMPARISONS_CSV,
    CURVES,
    EXPLORERS_CSV,
    GAME_COMPARISONS_CSV,
    GAME_CURVES,
    GAME_OUTPUTS,
    GAME_SUMMARY_CSV,
    INPUTS,
    OUTPUTS,
    REGION,
    SUMMARY_CSV,
    SUMMARY_MD,
    Aggregate,
)


def _reduction_text(row: pd.Series, comps: pd.DataFrame, metric: str) -> str:
    """The row's reduction against the baseline of its variant on `metric`, as REPORT.md gives
    it: the comparison's (comparisons.csv), a bound where one median rests on runs that did not
    get there within the budget."""
    c = comps if comps.empty else comps[(comps.metric == metric) & (comps.planner == row.planner)]
    if c.empty:
        return ""
    return md.reduction(c.iloc[0]["reduction"], c.iloc[0]["median_censored"])


def _mean(row: pd.Series) -> str:
    """The censored mean, `>=` when it rests on unsaturated runs counted at the budget."""
    if "sat_mean" not in row:
        return ""
    return md.censored_mean(row["sat_mean"], row["sat_mean_censored"])


def _regions(summary: pd.DataFrame) -> list[str]:
    """The regions some row of `summary` has statistics for."""
    suffix = "_saturated_share"
    return sorted(
        c[len(REGION) : -len(suffix)]
        for c in summary.columns
        if c.startswith(REGION) and c.endswith(suffix) and summary[c].notna().any()
    )


def comparison_line(c: pd.Series) -> str:
    """One bullet of summary.md: a planner against the baseline on one metric, with its CIs."""

    def missed(n: int) -> str:
        if not n:
            return ""
        return f", {n} " + ("unsaturated" if c["metric"] == "saturation" else "never there")

    verb = "saturates first" if c["metric"] == "saturation" else f"reaches the {c['metric']} first"
    who = (
        f"- **{c['planner']}** ({md.plural(c['runs'], 'run')}{missed(c['not_reached'])}) vs "
        f"{c['baseline']} ({md.plural(c['baseline_runs'], 'run')}"
        f"{missed(c['baseline_not_reached'])}): "
    )
    prob = (
        f"P({c['planner']} {verb}) = {md.probability(c['prob_first'])} "
        f"[{md.probability(c['prob_ci_low'])}, {md.probability(c['prob_ci_high'])}]"
    )
    censored = c["median_censored"]
    if censored == "both":
        return who + "neither median is reached within the budget; " + prob
    # a median resting on runs that did not get there makes the difference a bound: the
    # opposite side of the reduction's
    diff_op = {"none": "", "baseline": "<=", "planner": ">="}[censored]
    note = "" if censored == "none" else f" ({c[censored]}'s median is not reached: a bound)"
    return who + (
        f"median difference {diff_op}{c['p50_diff']:+.0f} [{c['diff_ci_low']:+.0f}, "
        f"{c['diff_ci_high']:+.0f}]{note}, {md.reduction(c['reduction'], censored)} fewer "
        f"iterations [{md.percent(c['reduction_ci_low'])}, {md.percent(c['reduction_ci_high'])}]; "
        + prob
    )


def document(agg: Aggregate, command: str) -> str:
    """summary.md: per env the summary table, the milestone's table and the comparisons; then,
    where games without ground truth ran, per game its coverage table and comparisons."""
    skipped = f" ({len(agg.skipped)} incomplete run dirs skipped)" if agg.skipped else ""
    if not agg.has_minigrid:
        made = f"Made by `{command}` from {md.plural(len(agg.game_runs), 'run')}{skipped}."
        lines = ["# carrt aggregate", "", made, ""]
        lines += games.summary_part(agg.game_summary, agg.game_comparisons, len(agg.game_runs))
        return "\n".join(lines) + "\n"
    lines = ["# carrt aggregate", "", f"Made by `{command}` from {len(agg.runs)} runs{skipped}."]
    lines.append("")
    lines += _minigrid(agg)
    if agg.has_games:
        lines += [
            "",
            *games.summary_part(agg.game_summary, agg.game_comparisons, len(agg.game_runs)),
        ]
    return "\n".join(lines) + "\n"


def _minigrid(agg: Aggregate) -> list[str]:
    """summary.md's part on the runs with ground truth, its footer last."""
    s = agg.summary
    lines: list[str] = []
    vs = f"fewer iterations than {BASELINE} (medians)"
    for (env, env_id), g in s.groupby(["env", "env_id"], sort=False):
        comps = agg.comparisons
        if not comps.empty:
            comps = comps[(comps["env"] == env) & (comps["env_id"] == env_id)]
        budgets = sorted({*g["budget_min"], *g["budget"]})
        lines += [f"## {env} (`{env_id}`), budget {'/'.join(map(md.count, budgets))}", ""]
        header = ["planner", "runs (instances)", "saturated", "saturation iteration: median"]
        header += ["5th pct", "95th pct", "mean (censored)", vs]
        header += ["positions found at budget (median)", "reachable"]
        header += ["x oracle (median)"]
        header += ["seeded (median)", "env steps (median)", "wall s/run (median)"]
        rows = []
        for _, row in g.iterrows():
            reach = md.count(row["reachable_total"])
            if row["reachable_min"] != row["reachable_max"]:
                reach += f" ({row['reachable_min']}-{row['reachable_max']})"
            rows.append(
                [
                    row["planner"],
                    f"{row['runs']} ({row['instances']})",
                    md.share(row["saturated"], row["runs"], row["saturated_share"]),
                    md.iterations(row["sat_p50"], row["budget"]),
                    md.iterations(row["sat_p05"], row["budget"]),
                    md.iterations(row["sat_p95"], row["budget"]),
                    _mean(row),
                    _reduction_text(row, comps, "saturation"),
                    md.count(row["found_at_budget_p50"]),
                    reach,
                    md.ratio(row["sat_x_oracle"]),
                    md.count(row["seeded_p50"]),
                    md.count(row["env_steps_p50"]),
                    f"{row['wall_s_p50']:.2f}",
                ]
            )
        lines += md.table(header, rows)
        mark = milestone(env_id)
        if mark:
            lines += [f"Iterations to the {mark[1]} (the {md.ordinal(mark[0])} position):", ""]
            header = ["planner", "runs", "reached", "median", "5th pct", "95th pct", vs]
            rows = [
                [
                    row["planner"],
                    row["runs"],
                    md.share(row["reached"], row["runs"], row["reached_share"]),
                    md.iterations(row["milestone_p50"], row["budget"]),
                    md.iterations(row["milestone_p05"], row["budget"]),
                    md.iterations(row["milestone_p95"], row["budget"]),
                    _reduction_text(row, comps, mark[1]),
                ]
                for _, row in g.iterrows()
            ]
            lines += md.table(header, rows)
        for name in _regions(g):
            prefix = f"{REGION}{name}"
            lines += [f"Iterations to saturate the region `{name}`:", ""]
            header = ["planner", "runs", "saturated", "median", "5th pct", "95th pct", vs]
            rows = [
                [
                    row["planner"],
                    row["runs"],
                    md.share(
                        row[f"{prefix}_saturated"], row["runs"], row[f"{prefix}_saturated_share"]
                    ),
                    md.iterations(row[f"{prefix}_p50"], row["budget"]),
                    md.iterations(row[f"{prefix}_p05"], row["budget"]),
                    md.iterations(row[f"{prefix}_p95"], row["budget"]),
                    _reduction_text(row, comps, prefix),
                ]
                for _, row in g.iterrows()
                if not pd.isna(row[f"{prefix}_saturated"])
            ]
            lines += md.table(header, rows)
        for metric, c in comps.groupby("metric", sort=False):
            what = "saturation" if metric == "saturation" else f"the {metric}"
            lines += [f"Against {BASELINE}, iterations to {what} (95% bootstrap CIs):", ""]
            lines += [comparison_line(row) for _, row in c.iterrows()] + [""]
        ons = agg.explorers
        if not ons.empty:
            ons = ons[(ons["env"] == env) & (ons["env_id"] == env_id)]
        if not ons.empty:
            head = "CA-RRT's ideas on an explorer, against that explorer (95% bootstrap CIs):"
            lines += [head, ""]
            lines += [comparison_line(row) for _, row in ons.iterrows()] + [""]
    footer = md.template(
        "summary_footer", baseline=BASELINE, resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED
    )
    lines += ["---", "", *footer]
    return lines


def write(agg: Aggregate, out: Path, command: str = "python -m carrt.aggregate") -> list[Path]:
    """Write the aggregate's files into `out`, each atomically; returns their paths."""
    out = Path(out)
    kinds = {name: agg.has_minigrid for name in OUTPUTS} | {SUMMARY_MD: True}
    kinds |= {name: agg.has_games for name in GAME_OUTPUTS}
    targets = {name: out / name for name in kinds}
    inputs = {
        Path(r) / name
        for frame in (agg.runs, agg.game_runs)
        if "run_dir" in frame
        for r in frame["run_dir"]
        for name in INPUTS
    }
    clash = [p for p in targets.values() if p.resolve() in inputs]
    if clash:  # cannot happen by name (see OUTPUTS), kept as the guarantee it is
        raise AggregateError(f"refusing to overwrite run files: {clash}")
    text = document(agg, command)
    frames = {
        CURVES: agg.curves,
        SUMMARY_CSV: agg.summary,
        COMPARISONS_CSV: agg.comparisons,
        EXPLORERS_CSV: agg.explorers,
        GAME_CURVES: agg.game_curves,
        GAME_SUMMARY_CSV: agg.game_summary,
        GAME_COMPARISONS_CSV: agg.game_comparisons,
    }
    written = []
    for name, kept in kinds.items():
        target = targets[name]
        if not kept:  # no runs of this kind: an earlier aggregate's file would speak for them
            target.unlink(missing_ok=True)
        elif name == SUMMARY_MD:
            records.atomic_write(target, lambda t: t.write_text(text))
        elif name.endswith(".parquet"):
            records.atomic_write(target, lambda t, f=frames[name]: f.to_parquet(t, index=False))
        else:
            records.atomic_write(target, lambda t, f=frames[name]: f.to_csv(t, index=False))
        if kept:
            written.append(target)
    return written
