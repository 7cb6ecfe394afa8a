"""Finding bugs: time to detect and detection curves, from the run records' `bugs` (issue #14).

    python -m carrt.analysis.bugs outputs/bugs/full --out outputs/experiments/full \
        --figures outputs/figures

Reads every complete run under the dirs given (`carrt.analysis.runs.find_run_dirs`) that
planted bugs; one row per (run, bug). Time to detect is a bug's `found_at` (iterations; a bug
found while seeding counts 0); a bug not found within the budget counts as beyond it (+inf),
as a run that never saturated does in the paper's statistics (`carrt.analysis.stats`). Writes

- `bugs_summary.csv`: per planner and bug kind, over every map: runs, the share that detected
  the bug within the budget, the 5th/50th/95th percentiles of the time to detect;
- `bugs_by_env.csv`: the same per map;
- `bugs.png`/`.pdf` (in --figures): the detection curves, the share of runs that have found
  the bug by iteration t, one panel per map and bug kind, one line per planner (seaborn);

and `section` gives REPORT.md its section from them (`carrt.analysis.report` calls it).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from carrt import records
from carrt.analysis import markdown as md
from carrt.analysis.runs import AggregateError, find_run_dirs
from carrt.analysis.stats import PERCENTILES, percentiles

SUMMARY = "bugs_summary.csv"
BY_ENV = "bugs_by_env.csv"
FIGURE = "bugs"
KIND_ORDER = ("wall_gap", "softlock", "key_skip", "crash")
CURVE_POINTS = 201
COLUMNS = ("env", "env_id", "planner", "seed", "kind", "name", "found_at", "budget", "steps")


def bugs_frame(dirs: Sequence[Path]) -> pd.DataFrame:
    """One row per planted bug of every complete run under `dirs`; found_at +inf if not found.

    `steps` is the length of the recorded repro (its actions), NaN when not found."""
    complete, _ = find_run_dirs(dirs)
    rows = []
    for run_dir in complete:
        record = records.read_record(run_dir)
        for bug in record.get("bugs") or []:
            found = bug.get("found_at")
            rows.append(
                {
                    "env": str(record.get("env") or record["env_id"]),
                    "env_id": record["env_id"],
                    "planner": record["planner"],
                    "seed": int(record["seed"]),
                    "kind": bug["kind"],
                    "name": bug["name"],
                    "found_at": float("inf") if found is None else float(found),
                    "budget": int(record["budget"]),
                    "steps": float("nan") if found is None else float(len(bug["actions"])),
                }
            )
    if not rows:
        raise AggregateError(
            f"no run with planted bugs under {', '.join(map(str, dirs))} (run.json's `bugs` "
            "empty everywhere: sweep with bug=... first, e.g. make figures)"
        )
    return pd.DataFrame(rows, columns=list(COLUMNS))


def _order(frame: pd.DataFrame, keys: Sequence[str]) -> pd.DataFrame:
    rank = {k: i for i, k in enumerate(KIND_ORDER)}
    out = frame.assign(_kind=frame.kind.map(lambda k: rank.get(k, len(rank))))
    return out.sort_values([*keys[:-1], "_kind"] if keys[-1] == "kind" else keys).drop(
        columns="_kind"
    )


def summarize(frame: pd.DataFrame, keys: Sequence[str]) -> pd.DataFrame:
    """Per group of `keys`: runs, detected share within the budget, time-to-detect percentiles
    (+inf beyond the budget), and the median repro length of the detected."""
    rows = []
    for group, part in frame.groupby(list(keys), sort=False):
        values = part.found_at.to_numpy()
        detected = np.isfinite(values) & (values <= part.budget.to_numpy())
        p = percentiles(values)
        row = dict(zip(keys, group if isinstance(group, tuple) else (group,), strict=True))
        row.update(
            runs=len(part),
            detected=int(detected.sum()),
            detected_share=float(detected.mean()),
            budget=int(part.budget.max()),
            repro_steps_p50=float(np.nanmedian(part.steps)) if detected.any() else float("nan"),
        )
        row.update({f"detect_p{q:02d}": float(v) for q, v in zip(PERCENTILES, p, strict=True)})
        rows.append(row)
    return _order(pd.DataFrame(rows), list(keys)).reset_index(drop=True)


def curves(frame: pd.DataFrame, points: int = CURVE_POINTS) -> pd.DataFrame:
    """Share of runs that have found the bug by iteration t, per map, kind and planner."""
    grid = np.unique(np.linspace(0, int(frame.budget.max()), points).astype(np.int64))
    parts = []
    for (env, kind, planner), part in frame.groupby(["env", "kind", "planner"], sort=False):
        found = np.sort(part.found_at.to_numpy())
        share = np.searchsorted(found, grid, side="right") / len(found)
        parts.append(
            pd.DataFrame(
                {"env": env, "kind": kind, "planner": planner, "iteration": grid, "share": share}
            )
        )
    return pd.concat(parts, ignore_index=True)


def figure(frame: pd.DataFrame, out_dir: Path) -> list[Path]:
    """The detection curves: one panel per map (rows) and bug kind (columns)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import seaborn as sns

    from carrt.analysis.figures import FORMATS, planner_colors, save

    data = curves(frame)
    envs = list(dict.fromkeys(frame.sort_values("env_id").env))
    kinds = [k for k in KIND_ORDER if k in set(frame.kind)] + sorted(
        set(frame.kind) - set(KIND_ORDER)
    )
    colors = planner_colors(sorted(set(frame.planner)))
    sns.set_theme(style="whitegrid", context="paper")
    fig, axes = plt.subplots(
        len(envs),
        len(kinds),
        figsize=(2.6 * len(kinds), 1.9 * len(envs) + 0.6),
        sharex=True,
        sharey=True,
        squeeze=False,
        layout="constrained",
    )
    for i, env in enumerate(envs):
        for j, kind in enumerate(kinds):
            ax = axes[i][j]
            here = data[(data.env == env) & (data.kind == kind)]
            if len(here):
                sns.lineplot(
                    data=here,
                    x="iteration",
                    y="share",
                    hue="planner",
                    palette=colors,
                    ax=ax,
                    legend=False,
                    drawstyle="steps-post",
                    linewidth=1.2,
                )
            ax.set_ylim(0, 1.02)
            ax.set_title(f"{env}: {kind}", fontsize=8)
            ax.set_xlabel("iterations" if i == len(envs) - 1 else "")
            ax.set_ylabel("share found" if j == 0 else "")
            ax.tick_params(labelsize=7)
    handles = [plt.Line2D([], [], color=c, label=p) for p, c in colors.items()]
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=8)
    fig.suptitle(
        "Detection curves: share of runs that have found the planted bug by iteration t",
        fontsize=9,
    )
    paths = save(fig, Path(out_dir) / FIGURE)
    plt.close(fig)
    assert all(p.suffix[1:] in FORMATS for p in paths)
    return paths


def write(dirs: Sequence[Path], out: Path, figures_dir: Path | None = None) -> list[Path]:
    frame = bugs_frame(dirs)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, keys in ((SUMMARY, ["planner", "kind"]), (BY_ENV, ["env", "planner", "kind"])):
        table = summarize(frame, keys)
        text = table.to_csv(index=False)
        records.atomic_write(out / name, lambda tmp, text=text: tmp.write_text(text))
        written.append(out / name)
    if figures_dir is not None:
        written += figure(frame, figures_dir)
    return written


def _iters(value: float, budget: int) -> str:
    return md.iterations(value, budget, md.count)


def section(agg_dir: Path, figures_dir: Path, out: Path) -> list[str]:
    """REPORT.md's section on finding bugs, from `agg_dir`'s bugs_summary.csv (none if it is
    absent: a report of the paper's figures alone); copies the figure into `out`/figures."""
    import shutil

    path = Path(agg_dir) / SUMMARY
    if not path.exists():
        return []
    summary = pd.read_csv(path)
    by_env = pd.read_csv(Path(agg_dir) / BY_ENV) if (Path(agg_dir) / BY_ENV).exists() else None
    maps = sorted(set(by_env.env)) if by_env is not None else []
    lines = [
        "## Finding bugs",
        "",
        f"Planted bugs (`carrt.bugs`; conf/bug/): one of each kind per run, placed per instance "
        f"from the seed, on {md.plural(len(maps), 'map')} ({', '.join(maps)}); "
        f"{md.count(int(summary.runs.sum()))} bugs in all. Time to detect: the iteration "
        "that first found the bug (seeding counts 0); a bug not found within the budget counts "
        "as beyond it. Every found bug's repro replays with minigrid's own step "
        "(`python -m carrt.replay RUN_DIR`).",
        "",
    ]
    header = ["planner", "bug", "runs", "detected", "time to detect: median", "5th", "95th"]
    header += ["repro length (median)"]
    rows = [
        [
            r.planner,
            r.kind,
            int(r.runs),
            md.percent(r.detected_share),
            _iters(r.detect_p50, r.budget),
            _iters(r.detect_p05, r.budget),
            _iters(r.detect_p95, r.budget),
            "n/a" if np.isnan(r.repro_steps_p50) else md.count(r.repro_steps_p50),
        ]
        for r in summary.itertuples()
    ]
    lines += md.table(header, rows)
    if by_env is not None:
        kinds = [k for k in KIND_ORDER if k in set(by_env.kind)]
        header = ["map", "planner", *[f"{k}: detected, median" for k in kinds]]
        rows = []
        for (env, planner), part in by_env.groupby(["env", "planner"], sort=True):
            cells = []
            for kind in kinds:
                row = part[part.kind == kind]
                if row.empty:
                    cells.append("n/a")
                    continue
                r = row.iloc[0]
                cells.append(f"{md.percent(r.detected_share)}, {_iters(r.detect_p50, r.budget)}")
            rows.append([env, planner, *cells])
        lines += ["Per map:", "", *md.table(header, rows)]
    png = Path(figures_dir) / f"{FIGURE}.png"
    if png.exists():
        (Path(out) / "figures").mkdir(parents=True, exist_ok=True)
        shutil.copyfile(png, Path(out) / "figures" / png.name)
        lines += [f"![detection curves](figures/{png.name})", ""]
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m carrt.analysis.bugs",
        description="Time to detect the planted bugs and their detection curves.",
    )
    parser.add_argument("dirs", type=Path, nargs="+", help="sweep or run dirs")
    parser.add_argument("--out", type=Path, required=True, help="where the CSVs go")
    parser.add_argument("--figures", type=Path, default=None, help="where bugs.png/.pdf go")
    args = parser.parse_args(argv)
    try:
        paths = write(args.dirs, args.out, args.figures)
    except AggregateError as e:
        print(f"carrt.analysis.bugs: error: {e}", file=sys.stderr)
        return 2
    for p in paths:
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
