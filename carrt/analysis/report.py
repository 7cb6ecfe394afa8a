"""REPORT.md, the reproduction report, made from an aggregate dir.

The top of `carrt.analysis`: imports `runs`, `tables`, `markdown`, `bugs` and `games` below
it. Reads `summary.csv`, `comparisons.csv` and `explorers.csv` of an aggregated experiment dir
(`make figures` writes them) and writes REPORT.md: our numbers beside the paper's, the figures,
and a discussion whose every number is computed here; the bug sweep's section (`bugs`) and the
Atari games' ("Real games", `games`) where they were swept. Nothing in it is typed in but the
paper's own numbers (`PAPER`, from its Sec. V; docs/ARCHITECTURE.md lists them too) and the
static prose of `templates/report_differences.md`. `python -m carrt.report` is its command line
(`carrt/report.py`).

Its header says what it was made from (`provenance`): the code, by the git trees of the
directories that make the runs (`git rev-parse HEAD:carrt`, ...), which, unlike the commit's
hash, do not move when REPORT.md itself is committed, so that a fresh clone regenerates the
same line; the cloned policies' checkpoints, as the CA-RRT run records name them; and, on lines
marked as this machine's, the packages installed, the CPU and the BLAS kernel, which are the
only lines expected to differ when another machine regenerates the report.
"""

from __future__ import annotations

import math
import platform
import shutil
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from carrt import records
from carrt.analysis import bugs as bug_report
from carrt.analysis import games, reproduction
from carrt.analysis import markdown as md
from carrt.analysis.runs import find_run_dirs
from carrt.analysis.tables import (
    BASELINE,
    COMPARISONS_CSV,
    EXPLORERS_CSV,
    GO_EXPLORE_REFERENCE,
    METHOD,
    SUMMARY_CSV,
    read_csv,
)
from carrt.provenance import code_trees, describe, same_code

MACHINE = "*(this machine)*"
REPORT = "REPORT.md"
SENSITIVITY_FIGURE = "sensitivity.png"
LABELS = reproduction.LABELS
PAPER, ORDER = reproduction.PAPER, reproduction.ORDER
_iters, _row = reproduction.iters, reproduction.row


def _comparison(comparisons: pd.DataFrame, env: str, metric: str) -> pd.Series | None:
    return reproduction.comparison(comparisons, env, metric, METHOD)


def code_identity() -> str:
    """The git tree of each of CODE as the work tree holds it, and what differs from HEAD."""
    return describe(code_trees())


def _run_dirs(runs_dir: Path | Sequence[Path]) -> list[Path]:
    dirs = [Path(runs_dir)] if isinstance(runs_dir, str | Path) else [Path(d) for d in runs_dir]
    dirs = [d for d in dirs if d.is_dir()]
    return find_run_dirs(dirs)[0] if dirs else []


def _where(runs_dir: Path | Sequence[Path]) -> str:
    dirs = [runs_dir] if isinstance(runs_dir, str | Path) else list(runs_dir)
    return ", ".join(f"`{d}`" for d in dirs)


def other_code(read: list[tuple[Path, dict]]) -> list[str]:
    """The records read (run dir, record) made by other code than this report's, one line per
    code (how many records, one of their dirs), so that a report over a resumed sweep says which
    of its numbers older code made."""
    here = code_trees()
    found: dict[str, list[Path]] = {}
    for run_dir, record in read:
        code = record.get("code")
        if not same_code(code, here):
            found.setdefault(describe(code), []).append(run_dir)
    if not found:
        return []
    lines = [f"- records made by other code than this report's ({sum(map(len, found.values()))}):"]
    for text, dirs in sorted(found.items()):
        lines.append(f"  - {len(dirs)} by {text}, e.g. `{dirs[0]}`")
    return lines


def checkpoints(read: list[tuple[Path, dict]], runs_dir: Path | Sequence[Path]) -> list[str]:
    """One line per cloned policy the CA-RRT runs read (under `runs_dir`) used, from their
    records."""
    used: dict[tuple, int] = {}
    if not read:
        return [f"  - not known: no run records under {_where(runs_dir)} (give them with --runs)"]
    for _, record in read:
        config, extras = record.get("config") or {}, record.get("extras") or {}
        if "bc_view_cache_misses" not in extras:  # a planner without a cloned policy
            continue
        key = (
            (config.get("demo") or {}).get("name"),
            (config.get("bc") or {}).get("name"),
            extras.get("bc_checkpoint"),
            extras.get("bc_checkpoint_weights"),
            extras.get("bc_checkpoint_source"),
        )
        used[key] = used.get(key, 0) + 1
    lines = []
    for (demo, bc, name, weights, source), runs in sorted(used.items(), key=str):
        if name is None:
            lines.append(f"  - {demo} x {bc}: not recorded ({runs} runs of an older record)")
            continue
        if source == "shipped":
            where = "shipped with the package"
        else:  # trained where the runs ran: its weights, and so these runs, are that machine's
            where = f"{MACHINE} trained by the runs' machine ({source}), not shipped"
        lines.append(
            f"  - {demo} x {bc}: checkpoint `{name}`, weights `{weights}`, {where} ({runs} runs)"
        )
    return lines or ["  - none: no run used a cloned policy"]


def machine() -> list[str]:
    """The facts of this machine that a run's arithmetic could see: CPU, BLAS, packages."""
    import numpy  # noqa: F401  (loads the BLAS that threadpoolctl reports)
    from threadpoolctl import threadpool_info

    # the package versions exactly as a run record names them
    from carrt.run import versions

    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    blas = [
        f"{lib.get('internal_api')} {lib.get('version')}, architecture "
        f"{lib.get('architecture', 'not reported')}"
        for lib in threadpool_info()
        if lib.get("user_api") == "blas"
    ]
    packages = ", ".join(f"{k} {v}" for k, v in versions().items())
    return [
        f"- {MACHINE} CPU: {cpu} ({platform.machine()}, {platform.system()})",
        f"- {MACHINE} BLAS (numpy's): {'; '.join(blas) or 'none found'}",
        f"- {MACHINE} packages: {packages}",
    ]


def provenance(runs_dir: Path | Sequence[Path]) -> list[str]:
    read = [(run_dir, records.read_record(run_dir)) for run_dir in _run_dirs(runs_dir)]
    return [
        "## What it was made from",
        "",
        f"Lines marked {MACHINE} differ from one machine to another; no other line of this "
        'report should (README, "What reproduces where").',
        "",
        f"- code: {code_identity()} (the work tree's git trees: `git rev-parse HEAD:<path>` "
        "once committed)",
        *other_code(read),
        "- cloned policies, as the CA-RRT run records name them:",
        *checkpoints(read, runs_dir),
        *machine(),
        "",
    ]


def _discussion(env: str, paper: dict, comp: pd.Series, method: pd.Series, base: pd.Series) -> str:
    ours = comp.reduction
    direction = "fewer" if ours >= 0 else "more"
    censored = comp.get("median_censored", "none")
    if censored == "both":
        goal = "saturate" if paper["metric"] == "saturation" else "reach the first locked door"
        return (
            f"- **{env}**: neither {LABELS[METHOD]}'s median nor {LABELS[BASELINE]}'s reaches the "
            f"goal ({goal}) within the budget; the paper's reduction: "
            f"{md.percent(paper['reduction'])}."
        )
    # a bound where a median rests on runs that did not get there, on the side of |ours|
    bound = md.BOUNDS[censored]
    if ours < 0 and bound:
        bound = "<=" if bound == ">=" else ">="
    if abs(ours - paper["reduction"]) <= 0.1:
        verdict = "about the paper's"
    elif ours > paper["reduction"]:
        verdict = "more than the paper's"
    else:
        verdict = "less than the paper's"
    goal = "saturate" if paper["metric"] == "saturation" else "reach the first locked door"
    m, b = LABELS[METHOD], LABELS[BASELINE]
    return (
        f"- **{env}**: {m} needs {bound}{md.percent(abs(ours))} {direction} iterations than {b} to "
        f"{goal} (median of {int(method.runs)} runs each), {verdict} "
        f"{md.percent(paper['reduction'])}. Saturated within the budget: {m} "
        f"{md.percent(method.saturated_share)}, {b} {md.percent(base.saturated_share)}. "
        f"{m}'s rollouts reach {md.count(method.seeded_p50)} of "
        f"{md.count(method.reachable_total)} positions (median)."
        + (f" The paper: {paper['note']}." if paper["note"] else "")
    )


# the explorers section: every planner and variant compared on the paper maps, in this order
EXPLORERS = (
    "rrt",
    "weighted_rrt",
    "go_explore [door_weight=0]",
    "go_explore",
    *GO_EXPLORE_REFERENCE,
    "frontier",
    "ca_rrt",
    "ca_go_explore",
    "ca_frontier",
    "oracle",
)


def explorers_table(every: pd.DataFrame) -> list[str]:
    """Per paper map and planner (carrt's Go-Explore variant beside the reference scripts'
    presets): the share saturated, the median saturation iteration and its ratio to the
    oracle's (issues #13, #29)."""
    shown = [p for p in EXPLORERS if (every.planner == p).any()]
    envs = [env for env in ORDER if (every.env == env).any()]
    if not shown or not envs:
        return []
    rows = []
    for planner in shown:
        row = [planner]
        for env in envs:
            r = every[(every.env == env) & (every.planner == planner)]
            if r.empty:
                row.append("-")
                continue
            r = r.iloc[0]
            row.append(
                f"{md.percent(r.saturated_share)}, {_iters(r.sat_p50)} "
                f"({md.ratio(r.get('sat_x_oracle'))})"
            )
        rows.append(row)
    return [
        "## Explorers",
        "",
        *md.template("report_explorers"),
        "",
        *md.table(["planner", *envs], rows),
    ]


def _censored_iters(value: float, comparison: pd.Series, side: str) -> str:
    """A median of a comparison, of the `side` ("planner" or "baseline"): beyond the budget
    where it is the censoring value, a bound where it averages one in (`tables._censored`)."""
    if comparison.median_censored not in (side, "both"):
        return _iters(value)
    return ">budget" if value >= comparison.censored_at else f">={_iters(value)}"


def explorer_gains_table(explorers: pd.DataFrame) -> list[str]:
    """Per env, each planner with CA-RRT's ideas against the explorer it puts them on
    (`tables.explorers_frame`): does behaviour cloning still help a strong explorer?"""
    if explorers.empty:
        return []
    rows = []
    for _, c in explorers.iterrows():
        where = c.env if c.env != "minigrid" else c.env_id.removeprefix("MiniGrid-")
        prob = (
            f"{md.probability(c.prob_first)} [{md.probability(c.prob_ci_low)}, "
            f"{md.probability(c.prob_ci_high)}]"
        )
        rows.append(
            [
                where,
                f"{c.planner} vs {c.baseline}",
                f"{_censored_iters(c.p50, c, 'planner')} vs "
                f"{_censored_iters(c.baseline_p50, c, 'baseline')}",
                reproduction.reduction_text(c),
                prob,
            ]
        )
    return [
        "",
        *md.template("report_explorer_gains"),
        "",
        *md.table(
            ["env", "planners", "medians", "fewer iterations [95% CI]", "P(first) [95% CI]"], rows
        ),
    ]


def build(
    agg_dir: Path,
    figures_dir: Path,
    out: Path,
    command: str,
    runs_dir: Path | Sequence[Path] | None = None,
) -> str:
    """REPORT.md's text; copies the figures it shows into `out`/figures. An aggregate of the
    games without ground truth alone (no summary.csv: `make atari`'s) has its header and the
    section "Real games" only."""
    if not (agg_dir / SUMMARY_CSV).is_file():
        return _games_only(agg_dir, figures_dir, out, command, runs_dir)
    every = read_csv(agg_dir / SUMMARY_CSV)
    comparisons = read_csv(agg_dir / COMPARISONS_CSV)
    runs = int(every[~every.variant.str.endswith("pooled")].runs.sum())
    summary = every[every.variant == ""]
    m, b = LABELS[METHOD], LABELS[BASELINE]
    lines = [
        "# Reproduction report",
        "",
        f"Generated by `{command}` from the aggregate of {runs} runs in `{agg_dir}` "
        "(`python -m carrt.aggregate`). Every number below is computed from those run records "
        "except the paper's, which come from its Sec. V. Percentiles are the paper's 5th/95th; "
        "a run that never saturated counts as beyond the budget.",
        "",
        *provenance(agg_dir if runs_dir is None else runs_dir),
        *reproduction.protocol_table(every, comparisons),
        *reproduction.claims_table(every, comparisons),
        f"## {m} against {b}, carrt's protocol",
        "",
    ]
    header = ["figure", "env", "metric", f"ours: {m}", f"ours: {b}"]
    header += ["ours: reduction [95% CI]", f"P({m} first)", "runs", f"paper: {m}", f"paper: {b}"]
    header += ["paper: reduction"]
    rows, discussion = [], []
    for env in ORDER:
        paper = PAPER[env]
        method, base = _row(summary, env, METHOD), _row(summary, env, BASELINE)
        if method is None or base is None:
            continue
        metric = paper["metric"]
        column = "sat_p50" if metric == "saturation" else "milestone_p50"
        comp = _comparison(comparisons, env, metric)
        if comp is not None:
            reduction = reproduction.reduction_text(comp)
            prob = md.probability(comp.prob_first)
        else:
            reduction, prob = "n/a", "n/a"
        rows.append(
            [
                paper["figure"],
                env,
                f"{metric} (median)",
                _iters(method[column]),
                _iters(base[column]),
                reduction,
                prob,
                f"{int(method.runs)} + {int(base.runs)}",
                _iters(paper.get(METHOD)),
                _iters(paper.get(BASELINE)),
                md.percent(paper["reduction"]),
            ]
        )
        ours = comp.reduction if comp is not None else float("nan")
        if not math.isnan(ours):
            discussion.append(_discussion(env, paper, comp, method, base))
    lines += md.table(header, rows)
    header = ["env", "planner", "runs", "saturated", "saturation: median", "5th", "95th"]
    header += ["positions at budget (median)", "seeded (median)", "env steps (median)"]
    header += ["x oracle (median)"]
    ids_per_env = summary.groupby("env")["env_id"].nunique() if len(summary) else {}
    rows = [
        [
            r.env if ids_per_env[r.env] == 1 else f"{r.env} ({r.env_id})",
            r.planner,
            int(r.runs),
            md.percent(r.saturated_share),
            _iters(r.sat_p50),
            _iters(r.sat_p05),
            _iters(r.sat_p95),
            f"{md.count(r.found_at_budget_p50)} / {md.count(r.reachable_total)}",
            md.count(r.seeded_p50),
            md.count(r.env_steps_p50),
            md.ratio(r.get("sat_x_oracle")),
        ]
        for _, r in summary.sort_values(["env", "env_id", "planner"]).iterrows()
    ]
    lines += reproduction.ablation_tables(every, comparisons)
    sensitivity = reproduction.sensitivity_frame(every, comparisons)
    shown = SENSITIVITY_FIGURE if (figures_dir / SENSITIVITY_FIGURE).exists() else None
    lines += reproduction.sensitivity_table(sensitivity, shown)
    lines += reproduction.policies_table(every, comparisons)
    lines += explorers_table(every)
    if (agg_dir / EXPLORERS_CSV).is_file():
        lines += explorer_gains_table(read_csv(agg_dir / EXPLORERS_CSV))
    lines += ["## Every planner", "", *md.table(header, rows), "## Figures", ""]
    fig_out = out / "figures"
    for env in ORDER:
        png = figures_dir / f"{env}.png"
        if png.exists():
            fig_out.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(png, fig_out / png.name)
            lines += [f"![{env}](figures/{png.name})", ""]
    if shown:
        fig_out.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(figures_dir / shown, fig_out / shown)
    lines += bug_report.section(agg_dir, figures_dir, out)  # finding bugs, when swept
    # the stock minigrid envs (experiments/figure/stock.yaml): one panel each
    for png in sorted(figures_dir.glob("minigrid_*.png")):
        fig_out.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(png, fig_out / png.name)
        lines += [f"![{png.stem}](figures/{png.name})", ""]
    lines += games.section(agg_dir, figures_dir, out)  # Atari, when swept
    lines += ["## Where and why we differ", "", *discussion, ""]
    lines += [*md.template("report_differences"), ""]
    return "\n".join(lines)


def _games_only(
    agg_dir: Path,
    figures_dir: Path,
    out: Path,
    command: str,
    runs_dir: Path | Sequence[Path] | None,
) -> str:
    """REPORT.md of an aggregate of games without ground truth alone: what it was made from,
    then the section "Real games"."""
    lines = [
        "# Real games report",
        "",
        f"Generated by `{command}` from the aggregate in `{agg_dir}` (`python -m "
        "carrt.aggregate`). Every number below is computed from those run records.",
        "",
        *provenance(agg_dir if runs_dir is None else runs_dir),
        *games.section(agg_dir, figures_dir, out),
    ]
    return "\n".join(lines)


def write(
    agg_dir: Path,
    figures_dir: Path,
    out: Path,
    command: str,
    runs_dir: Path | Sequence[Path] | None = None,
) -> Path:
    """Write `out`/REPORT.md (atomically) and copy its figures; returns its path."""
    text = build(agg_dir, figures_dir, out, command, runs_dir)
    out.mkdir(parents=True, exist_ok=True)
    records.atomic_write(out / REPORT, lambda tmp: tmp.write_text(text))
    return out / REPORT
