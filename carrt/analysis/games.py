"""The documents of the games without ground truth (Atari, carrt.games): their part of
summary.md and REPORT.md's section "Real games", from the game frames of `tables`
(games_summary.csv, games_comparisons.csv).

Imports `tables`, `markdown` and `reproduction` (its planners' labels) below it. A game has no
saturation: each planner is measured by the rooms and cells it found within the same frames,
as the median over its runs with the 5th and 95th percentiles, and compared with the baseline
(weighted RRT) on them, paired by instance (`tables.game_comparisons_frame`). The figure of a
game (`carrt.analysis.figures.game_figure`) is named by `figure_stem`.
"""

from __future__ import annotations

import re
import shutil
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from carrt.analysis import markdown as md
from carrt.analysis.reproduction import LABELS
from carrt.analysis.stats import BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED
from carrt.analysis.tables import (
    BASELINE,
    GAME_COMPARISONS_CSV,
    GAME_MEASURES,
    GAME_SUMMARY_CSV,
    METHOD,
    read_csv,
)

SECTION = "## Real games"


def game_title(env_id: str) -> str:
    """`ALE/MontezumaRevenge-v5` -> `MontezumaRevenge`; other ids as they are."""
    match = re.fullmatch(r"ALE/(.+)-v\d+", env_id)
    return match.group(1) if match else env_id


def games_of(frame: pd.DataFrame) -> list[tuple[str, str, str]]:
    """The games (env, env_id, cell kind) of a game frame, in its order."""
    if frame.empty:
        return []
    keys = frame[["env", "env_id", "cell"]].astype(str).drop_duplicates()
    return [tuple(k) for k in keys.itertuples(index=False)]


def figure_stem(env: str, env_id: str, cell: str, games: Sequence[tuple[str, str, str]]) -> str:
    """A game's figure's file stem, `atari_MontezumaRevenge`; with its cell kind appended where
    the game ran with several (`atari_Pitfall_downscaled`)."""
    cells = {c for e, i, c in games if (e, i) == (env, env_id)}
    stem = f"{env}_{re.sub(r'[^A-Za-z0-9]+', '_', game_title(env_id))}"
    return f"{stem}_{cell}" if len(cells) > 1 else stem


def _part(frame: pd.DataFrame, env: str, env_id: str, cell: str) -> pd.DataFrame:
    if frame.empty:
        return frame
    mask = (frame["env"] == env) & (frame["env_id"] == env_id) & (frame["cell"].astype(str) == cell)
    return frame[mask]


def spread(p50: float, p05: float, p95: float) -> str:
    """`12 [9, 15]`: the median, then the 5th and 95th percentiles; `n/a` where none."""
    if any(np.isnan(v) for v in (p50, p05, p95)):
        return "n/a"
    return f"{md.count(p50)} [{md.count(p05)}, {md.count(p95)}]"


def _has_rooms(summary: pd.DataFrame) -> bool:
    return bool(summary["rooms_p50"].notna().any())


def _checkpoint_names(summary: pd.DataFrame) -> list[str]:
    """A column name per checkpoint: its frames where every planner's are the same, else its
    share of each planner's frame budget."""
    names = []
    for share, rows in summary.groupby("share", sort=True):
        frames = rows["frames"].unique()
        if len(frames) == 1:
            names.append(f"{md.count(frames[0])} frames")
        else:
            names.append("the budget" if share == 1 else f"{share:g} of the budget")
    return names


def coverage_table(summary: pd.DataFrame) -> list[str]:
    """One game's table: per planner, the rooms (where the game has rooms) and the cells found
    within each checkpoint's frames, then the whole run's best score and lives lost."""
    names = _checkpoint_names(summary)
    measures = [m for m in GAME_MEASURES if m == "cells" or _has_rooms(summary)]
    header = ["planner", "runs"]
    header += [f"{m} in {name}" for m in measures for name in names]
    header += ["best score (median)", "lives lost (median)", "frames played (median)"]
    rows = []
    for planner, part in summary.groupby("planner", sort=False):
        part = part.sort_values("share")
        last = part.iloc[-1]
        cells = [planner, int(last["runs"])]
        for m in measures:
            cells += [
                spread(r[f"{m}_p50"], r[f"{m}_p05"], r[f"{m}_p95"]) for _, r in part.iterrows()
            ]
        cells += [
            md.count(last["best_score_p50"]),
            md.count(last["lives_lost_p50"]),
            md.count(last["run_frames_p50"]),
        ]
        rows.append(cells)
    return md.table(header, rows)


def signed(value: float) -> str:
    """A difference of counts, its sign always written: `+2`, `-1,250.5`, `+0`."""
    return ("-" if value < 0 else "+") + md.count(abs(value))


def comparison_line(c: pd.Series) -> str:
    """One planner against the baseline on one measure within the same frames, with its CIs."""
    pairing = "paired by instance" if c["paired"] else "unpaired"
    what = c["measure"]
    return (
        f"- **{c['planner']}** vs {c['baseline']}, {what} in {md.count(c['frames'])} frames "
        f"({md.plural(int(c['runs']), 'run')} and {int(c['baseline_runs'])}, {pairing}): "
        f"medians {md.count(c['p50'])} and {md.count(c['baseline_p50'])}, difference "
        f"{signed(c['p50_diff'])} [{signed(c['diff_ci_low'])}, {signed(c['diff_ci_high'])}], "
        f"{_gain(c)}; P({c['planner']} finds more) = {md.probability(c['prob_more'])} "
        f"[{md.probability(c['prob_ci_low'])}, {md.probability(c['prob_ci_high'])}]"
    )


def _gain(c: pd.Series) -> str:
    if np.isnan(c["gain"]):
        return "gain n/a"
    return (
        f"{md.percent(c['gain'])} more [{md.percent(c['gain_ci_low'])}, "
        f"{md.percent(c['gain_ci_high'])}]"
    )


def _heading(env_id: str, cell: str, summary: pd.DataFrame, level: str) -> str:
    budget = summary[summary["share"] == 1]
    frames = sorted(set(budget["frame_budget"]))
    iterations = sorted(set(budget["budget"]))
    return (
        f"{level} {game_title(env_id)} (`{env_id}`), cell {cell}: frame budget "
        f"{'/'.join(map(md.count, frames))} ({'/'.join(map(md.count, iterations))} iterations)"
    )


def summary_part(summary: pd.DataFrame, comparisons: pd.DataFrame, runs: int) -> list[str]:
    """summary.md's part on the games without ground truth: per game its table and its
    comparisons with the baseline."""
    if summary.empty:
        return []
    lines = [
        f"# Games without ground truth ({md.plural(runs, 'run')})",
        "",
        *md.template("summary_games_footer", resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED),
        "",
    ]
    for env, env_id, cell in games_of(summary):
        part = _part(summary, env, env_id, cell)
        lines += [_heading(env_id, cell, part, "##"), "", *coverage_table(part)]
        comps = _part(comparisons, env, env_id, cell)
        if not comps.empty:
            lines += [f"Against {BASELINE}, within the same frames (95% bootstrap CIs):", ""]
            lines += [comparison_line(c) for _, c in comps.iterrows()] + [""]
    return lines


def _method_lines(comps: pd.DataFrame, planners: Sequence[str], game: str) -> list[str]:
    """CA-RRT against weighted RRT on one game, or why there is no such comparison."""
    m, b = LABELS[METHOD], LABELS[BASELINE]
    missing = [LABELS[p] for p in (METHOD, BASELINE) if p not in planners]
    if missing:
        ran = ", ".join(planners)
        return [
            f"{m} against {b}: no comparison on {game} yet, {' and '.join(missing)} "
            f"{'has' if len(missing) == 1 else 'have'} no runs on it (planners run: {ran}).",
            "",
        ]
    mine = comps[(comps["planner"] == METHOD) & (comps["baseline"] == BASELINE)]
    if mine.empty:
        return [f"{m} against {b}: no comparison on {game} (a run did not play that far).", ""]
    return [
        f"{m} against {b} (95% bootstrap CIs):",
        "",
        *[comparison_line(c) for _, c in mine.iterrows()],
        "",
    ]


def section(agg_dir: Path, figures_dir: Path, out: Path) -> list[str]:
    """REPORT.md's section "Real games", from `agg_dir`'s games_summary.csv and
    games_comparisons.csv (none where there is no games_summary.csv: no game was run); copies
    each game's figure found in `figures_dir` into `out`/figures."""
    path = Path(agg_dir) / GAME_SUMMARY_CSV
    if not path.is_file():
        return []
    summary = read_csv(path)
    comparisons_path = Path(agg_dir) / GAME_COMPARISONS_CSV
    comparisons = read_csv(comparisons_path) if comparisons_path.is_file() else pd.DataFrame()
    games = games_of(summary)
    runs = int(summary[summary["share"] == 1]["runs"].sum())
    lines = [
        SECTION,
        "",
        *md.template(
            "report_real_games",
            runs=md.count(runs),
            games=len(games),
            resamples=BOOTSTRAP_RESAMPLES,
        ),
        "",
    ]
    for env, env_id, cell in games:
        part = _part(summary, env, env_id, cell)
        comps = _part(comparisons, env, env_id, cell)
        planners = list(part["planner"].unique())
        lines += [_heading(env_id, cell, part, "###"), "", *coverage_table(part)]
        lines += _method_lines(comps, planners, game_title(env_id))
        others = comps if comps.empty else comps[comps["planner"] != METHOD]
        if not others.empty:
            lines += [f"Every other planner against {LABELS[BASELINE]}:", ""]
            lines += [comparison_line(c) for _, c in others.iterrows()] + [""]
        png = Path(figures_dir) / f"{figure_stem(env, env_id, cell, games)}.png"
        if png.exists():
            (Path(out) / "figures").mkdir(parents=True, exist_ok=True)
            shutil.copyfile(png, Path(out) / "figures" / png.name)
            lines += [f"![{game_title(env_id)}](figures/{png.name})", ""]
    return lines
