"""`python -m carrt.report DIR --out experiments`: the reproduction report, made from the aggregate.

Reads `summary.csv` and `comparisons.csv` of an aggregated experiment dir (`make figures` writes
them) and writes REPORT.md: our numbers beside the paper's, the figures, and a discussion whose
every number is computed here. Nothing in it is typed in but the paper's own numbers
(ARCHITECTURE.md lists them, with the section they come from).

Its header says what it was made from (`provenance`): the code, by the git trees of the
directories that make the runs (`git rev-parse HEAD:carrt`, ...), which, unlike the commit's
hash, do not move when REPORT.md itself is committed, so that a fresh clone regenerates the
same line; the cloned policies' checkpoints, as the CA-RRT run records name them; and, on lines
marked as this machine's, the packages installed, the CPU and the BLAS kernel, which are the
only lines expected to differ when another machine regenerates the report.
"""

from __future__ import annotations

import argparse
import math
import platform
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd

from carrt import records
from carrt.records import atomic_write

ROOT = Path(__file__).resolve().parents[1]
# what makes the runs: the package, its configs, the experiments and the command that sweeps
# them, the pinned dependencies (not experiments/REPORT.md or its figures: they are the output)
CODE = ("carrt", "conf", "experiments/figure", "Makefile", "pyproject.toml")
MACHINE = "*(this machine)*"

# The paper's numbers (Sec. V), per env: median iterations to saturate (or to the second room on
# CascadingLockDoor), and the reduction of CA-RRT against weighted RRT.
PAPER = {
    "dual_hallway": {
        "figure": "3a",
        "metric": "saturation",
        "ca_rrt": 6836,
        "weighted_rrt": 12667,
        "reduction": 0.46,
        "note": "HS-RRT seeded with 134 of 213 positions; CA-RRT's rollouts reach 101 on average",
    },
    "sideways": {
        "figure": "3b",
        "metric": "saturation",
        "reduction": 0.18,
        "note": "CA-RRT 100% saturated within 20,000, weighted RRT 94%; rollouts reach 83",
    },
    "distractors": {"figure": "4a", "metric": "saturation", "reduction": 0.54, "note": ""},
    "distractors_obstacles": {
        "figure": "4b",
        "metric": "saturation",
        "reduction": 0.33,
        "note": "",
    },
    "cascading_lock_door": {
        "figure": "5",
        "metric": "first locked door",
        "ca_rrt": 6659,
        "weighted_rrt": 12592,
        "reduction": 0.47,
        "note": "to the second room; HS-RRT saturates in 1,269; RRT never reaches the second "
        "room; the last door: CA-RRT 2% of runs, weighted RRT 0%",
    },
}
ORDER = list(PAPER)


def _fmt_iter(value: float) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return ">budget" if math.isinf(value) else f"{value:,.0f}"


def _fmt_pct(value: float) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    return f"{value:.0%}"


def _row(summary: pd.DataFrame, env: str, planner: str) -> pd.Series | None:
    rows = summary[(summary.env == env) & (summary.planner == planner)]
    return None if rows.empty else rows.iloc[0]


def _comparison(comparisons: pd.DataFrame, env: str, metric: str) -> pd.Series | None:
    rows = comparisons[
        (comparisons.env == env)
        & (comparisons.metric == metric)
        & (comparisons.planner == "ca_rrt")
        & (comparisons.baseline == "weighted_rrt")
    ]
    return None if rows.empty else rows.iloc[0]


def _git(*args: str) -> str | None:
    try:
        done = subprocess.run(
            ["git", *args], cwd=ROOT, capture_output=True, text=True, timeout=30, check=True
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip()


def code_identity() -> str:
    """The git object of each of CODE at HEAD, and whether the work tree differs from it."""
    trees = [(path, _git("rev-parse", f"HEAD:{path}")) for path in CODE]
    if any(tree is None for _, tree in trees):
        return "not a git checkout: the code is not identified"
    dirty = _git("status", "--porcelain", "--", *CODE)
    text = ", ".join(f"`{path}` {tree[:12]}" for path, tree in trees)
    if dirty:
        text += " **with uncommitted changes** to " + ", ".join(
            sorted({line[2:].strip() for line in dirty.splitlines()})
        )
    return text


def checkpoints(runs_dir: Path) -> list[str]:
    """One line per cloned policy the CA-RRT runs under `runs_dir` used, from their records."""
    from carrt.aggregate import find_run_dirs

    used: dict[tuple, int] = {}
    run_dirs = find_run_dirs([runs_dir])[0] if Path(runs_dir).is_dir() else []
    if not run_dirs:
        return [f"  - not known: no run records under `{runs_dir}` (give them with --runs)"]
    for run_dir in run_dirs:
        record = records.read_record(run_dir)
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


def provenance(runs_dir: Path) -> list[str]:
    return [
        "## What it was made from",
        "",
        f"Lines marked {MACHINE} differ from one machine to another; no other line of this "
        'report should (README, "What reproduces where").',
        "",
        f"- code: {code_identity()} (`git rev-parse HEAD:<path>`)",
        "- cloned policies, as the CA-RRT run records name them:",
        *checkpoints(runs_dir),
        *machine(),
        "",
    ]


def build(
    agg_dir: Path, figures_dir: Path, out: Path, command: str, runs_dir: Path | None = None
) -> str:
    summary = pd.read_csv(agg_dir / "summary.csv")
    comparisons = pd.read_csv(agg_dir / "comparisons.csv")
    runs = int(summary.runs.sum())
    lines = [
        "# Reproduction report",
        "",
        f"Generated by `{command}` from the aggregate of {runs} runs in `{agg_dir}` "
        "(`python -m carrt.aggregate`). Every number below is computed from those run records "
        "except the paper's, which come from its Sec. V. Percentiles are the paper's 5th/95th; "
        "a run that never saturated counts as beyond the budget.",
        "",
        *provenance(agg_dir if runs_dir is None else runs_dir),
        "## CA-RRT against weighted RRT",
        "",
        "| figure | env | metric | ours: CA-RRT | ours: weighted RRT | ours: reduction [95% CI] "
        "| P(CA-RRT first) | runs | paper: CA-RRT | paper: weighted RRT | paper: reduction |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    discussion = []
    for env in ORDER:
        paper = PAPER[env]
        ca, wr = _row(summary, env, "ca_rrt"), _row(summary, env, "weighted_rrt")
        if ca is None or wr is None:
            continue
        metric = paper["metric"]
        column = "sat_p50" if metric == "saturation" else "milestone_p50"
        comp = _comparison(comparisons, env, metric)
        if comp is not None:
            reduction = (
                f"{_fmt_pct(comp.reduction)} [{_fmt_pct(comp.reduction_ci_low)}, "
                f"{_fmt_pct(comp.reduction_ci_high)}]"
            )
            prob = f"{comp.prob_first:.2f}"
        else:
            reduction, prob = "n/a", "n/a"
        lines.append(
            f"| {paper['figure']} | {env} | {metric} (median) | {_fmt_iter(ca[column])} | "
            f"{_fmt_iter(wr[column])} | {reduction} | {prob} | {int(ca.runs)} + {int(wr.runs)} | "
            f"{_fmt_iter(paper.get('ca_rrt'))} | {_fmt_iter(paper.get('weighted_rrt'))} | "
            f"{_fmt_pct(paper['reduction'])} |"
        )
        ours = comp.reduction if comp is not None else float("nan")
        if not math.isnan(ours):
            direction = "fewer" if ours >= 0 else "more"
            verdict = (
                "about the paper's"
                if abs(ours - paper["reduction"]) <= 0.1
                else (
                    "more than the paper's"
                    if ours > paper["reduction"]
                    else "less than the paper's"
                )
            )
            discussion.append(
                f"- **{env}**: CA-RRT needs {abs(ours):.0%} {direction} iterations than weighted "
                f"RRT to {'saturate' if metric == 'saturation' else 'reach the first locked door'} "
                f"(median of {int(ca.runs)} runs each), {verdict} {paper['reduction']:.0%}. "
                f"Saturated within the budget: CA-RRT {ca.saturated_share:.0%}, weighted RRT "
                f"{wr.saturated_share:.0%}. CA-RRT's rollouts reach {ca.seeded_p50:.0f} of "
                f"{ca.reachable_total:.0f} positions (median)."
                + (f" The paper: {paper['note']}." if paper["note"] else "")
            )
    lines += [
        "",
        "## Every planner",
        "",
        "| env | planner | runs | saturated | saturation: median | 5th | 95th "
        "| positions at budget (median) | seeded (median) | env steps (median) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for _, r in summary.sort_values(["env", "planner"]).iterrows():
        lines.append(
            f"| {r.env} | {r.planner} | {int(r.runs)} | {r.saturated_share:.0%} | "
            f"{_fmt_iter(r.sat_p50)} | {_fmt_iter(r.sat_p05)} | {_fmt_iter(r.sat_p95)} | "
            f"{r.found_at_budget_p50:.0f} / {r.reachable_total:.0f} | {r.seeded_p50:.0f} | "
            f"{r.env_steps_p50:,.0f} |"
        )
    lines += ["", "## Figures", ""]
    fig_out = out / "figures"
    for env in ORDER:
        png = figures_dir / f"{env}.png"
        if png.exists():
            fig_out.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(png, fig_out / png.name)
            lines += [f"![{env}](figures/{png.name})", ""]
    lines += [
        "## Where and why we differ",
        "",
        *discussion,
        "",
        "What differs by construction, whatever the numbers:",
        "",
        "- **The demonstration** is the scripted tester's (`carrt/demos/scripted.py`), not a "
        "person's: it covers fewer positions than the paper's 134 and plays more regularly.",
        "- **The hand weights** are ours (`hand_weights` in `conf/config.yaml`): the paper does "
        "not publish its own, so weighted RRT, and CA-RRT once its smoothing hits the cutoff, "
        "draw from a different distribution.",
        "- **The network's shapes** are ours (the paper gives the layers, not their shapes): "
        "its first convolution reads one map cell, an 8x8 tile, per output, the second is 3x3, "
        "with 8 and 16 channels (`carrt/bc/model.py`).",
        "- **A tree node is a full game state** (doors and carried objects included) and a "
        "child joins only if its state is new; the paper does not say how it tells states apart.",
        "- **Ground truth** is exact (`carrt.reach`), computed per instance.",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("agg_dir", type=Path, help="an aggregated experiment dir")
    parser.add_argument("--figures", type=Path, default=None, help="where the PNGs are")
    parser.add_argument("--out", type=Path, default=Path("experiments"))
    parser.add_argument(
        "--runs", type=Path, default=None, help="the run dirs aggregated (default: agg_dir)"
    )
    args = parser.parse_args(argv)
    if not (args.agg_dir / "summary.csv").exists():
        print(
            f"carrt.report: error: {args.agg_dir / 'summary.csv'} does not exist: run "
            f"`python -m carrt.aggregate {args.agg_dir}` first (or `make figures`)",
            file=sys.stderr,
        )
        return 2
    figures = args.figures or (
        Path("outputs/figures") if args.out == Path("experiments") else args.agg_dir / "figures"
    )
    command = "python -m carrt.report " + " ".join(argv if argv is not None else sys.argv[1:])
    text = build(args.agg_dir, figures, args.out, command, args.runs)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write(args.out / "REPORT.md", lambda tmp: tmp.write_text(text))
    print(f"wrote {args.out / 'REPORT.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
