"""The paper's Figures 3-5 from the aggregate: positions found against iterations, per env;
and a figure per game without ground truth (Atari): rooms and cells found against frames.

Imports `tables`, `games` and `runs` below it (and matplotlib/seaborn). One panel per env: per
planner the median line and the 5th-95th percentile band (the paper's convention), the reachable
total as a dashed line, the oracle as a thin reference line with its median saturation marked,
and on CascadingLockDoor the first locked door (the 37th position) as a dotted line. Colours are
fixed per planner, so a planner looks the same in every panel; a planner without runs in an env
is simply absent from that panel. Written atomically: `<env>.png`/`.pdf` per env and
`all_envs.png`/`.pdf`. A game's figure (`<env>_<Game>.png`/`.pdf`, `games.figure_stem`) has a
panel for the rooms (where the game has a room byte) and one for the cells, each planner's
median line and 5th-95th percentile band against frames, in the same colours.
`python -m carrt.figures` is its command line (`carrt/figures.py`).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Sequence
from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")  # files only, never a window

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from carrt import records  # noqa: E402
from carrt.analysis.games import figure_stem, game_title, games_of  # noqa: E402
from carrt.analysis.runs import AggregateError, milestone  # noqa: E402
from carrt.analysis.tables import GAME_MEASURES, PLANNER_ORDER, Aggregate, order_key  # noqa: E402

ORACLE = "oracle"
# Fixed colours (seaborn's colorblind palette): the paper's method blue, its baseline orange.
PALETTE = {
    "rrt": "#029e73",
    "weighted_rrt": "#de8f05",
    "ca_rrt": "#0173b2",
    "hs_rrt": "#cc78bc",
    "go_explore": "#ca9161",
    # a darker brown beside Go-Explore's; in PALETTE, so that the others keep their colours
    "ca_go_explore": "#8c564b",
    ORACLE: "#222222",
}
# for planners not in PALETTE, in alphabetical order of their names
EXTRA_COLORS = ("#d55e00", "#56b4e9", "#fbafe4", "#949494", "#ece133")
XLABEL = "iterations (RRT expansions)"
YLABEL = "positions found"
BAND = "median line, 5th-95th percentile band"
FORMATS = ("png", "pdf")
DPI = 150


def planner_colors(planners: Sequence[str]) -> dict[str, str]:
    """A colour per planner: PALETTE's, then the next colours for the others, by name."""
    colors = {p: PALETTE[p] for p in planners if p in PALETTE}
    others = sorted(set(planners) - set(PALETTE))
    extra = list(EXTRA_COLORS) + sns.color_palette("husl", max(len(others), 1)).as_hex()
    colors.update({p: extra[i] for i, p in enumerate(others)})
    return colors


def env_title(env_id: str) -> str:
    """`CARRT/DualHallway-v0` -> `DualHallway`; other ids as they are."""
    match = re.fullmatch(r"CARRT/(.+)-v\d+", env_id)
    return match.group(1) if match else env_id


def panels(agg: Aggregate) -> list[tuple[str, str, str]]:
    """(file stem, env, env_id) per panel, in the paper's order. The stem is the env's name,
    with the env id appended where one env name covers several ids (env=minigrid env.id=...)."""
    keys = agg.curves[["env", "env_id"]].drop_duplicates()
    ids_per_env = keys.groupby("env")["env_id"].nunique()
    out = []
    for env, env_id in keys.itertuples(index=False):
        stem = env if ids_per_env[env] == 1 else f"{env}_{re.sub(r'[^A-Za-z0-9]+', '_', env_id)}"
        out.append((stem.strip("_"), env, env_id))
    return out


def _oracle_saturation(curve: pd.DataFrame, summary: pd.DataFrame, env: str, env_id: str):
    """The oracle's median saturation iteration: from the summary, else read off its curve."""
    if len(summary) and "sat_p50" in summary:
        row = summary[
            (summary["env"] == env) & (summary["env_id"] == env_id) & (summary["planner"] == ORACLE)
        ]
        if len(row):
            return float(row["sat_p50"].iloc[0])
    full = curve[curve["p50"] >= curve["reachable_total"]]
    return float(full["iteration"].iloc[0]) if len(full) else math.inf


def _reachable_label(agg: Aggregate, env: str, env_id: str) -> str:
    """ "reachable (213)"; where the total varies by instance, its median and range."""
    curves = agg.curves[(agg.curves["env"] == env) & (agg.curves["env_id"] == env_id)]
    reachable = float(curves["reachable_total"].median())
    low = high = reachable
    if len(agg.summary) and "reachable_min" in agg.summary:
        s = agg.summary[(agg.summary["env"] == env) & (agg.summary["env_id"] == env_id)]
        low, high = s["reachable_min"].min(), s["reachable_max"].max()
    elif curves["reachable_total"].nunique() > 1:
        low, high = curves["reachable_total"].min(), curves["reachable_total"].max()
    if low == high:
        return f"reachable ({reachable:g})"
    return f"reachable (median {reachable:g}; {low:g}-{high:g} by instance)"


def draw_panel(
    ax: Axes, agg: Aggregate, env: str, env_id: str, colors: dict[str, str], legend: bool = True
) -> list[str]:
    """One env's panel on `ax`; returns the planners drawn, in drawing order. Every line is
    labelled with its run count; `legend` shows those labels beside the axes."""
    curves = agg.curves[(agg.curves["env"] == env) & (agg.curves["env_id"] == env_id)]
    planners = sorted(curves["planner"].unique(), key=order_key(PLANNER_ORDER))
    top_x = int(curves["iteration"].max())
    reachable = float(curves["reachable_total"].median())
    for planner in planners:
        c = curves[curves["planner"] == planner]
        color, runs = colors[planner], int(c["runs"].max())
        label = f"{planner} (n={runs})"
        if planner == ORACLE:
            # a reference, not a contender: a thin median line up to where it levels off (past
            # that it would hide the reachable line), and its saturation as a vertical marker
            sat = _oracle_saturation(c, agg.summary, env, env_id)
            if math.isfinite(sat):
                label = f"{planner} (n={runs}; saturates at {sat:.0f}, median)"
                ax.axvline(sat, color=color, lw=0.8, ls=(0, (1, 2)), zorder=1)
            c = c.iloc[: int(np.argmax(c["p50"].to_numpy() >= c["p50"].max())) + 1]
            ax.plot(c["iteration"], c["p50"], color=color, lw=0.9, label=label, zorder=3)
            continue
        ax.fill_between(c["iteration"], c["p05"], c["p95"], color=color, alpha=0.2, lw=0)
        ax.plot(c["iteration"], c["p50"], color=color, lw=2, label=label, zorder=4)
    label = _reachable_label(agg, env, env_id)
    ax.axhline(reachable, color="0.35", lw=1, ls="--", label=label, zorder=2)
    mark = milestone(env_id)
    if mark:
        ax.axhline(mark[0], color="0.35", lw=1, ls=":", zorder=2)
        ax.annotate(
            mark[1],
            (0.99, mark[0]),
            xycoords=("axes fraction", "data"),
            ha="right",
            va="bottom",
            fontsize=8,
            color="0.25",
        )
    ax.set_xlim(0, top_x)
    ax.set_ylim(0, reachable * 1.06)
    ax.set_xlabel(XLABEL)
    ax.set_ylabel(YLABEL)
    ax.set_title(env_title(env_id))
    if legend:  # beside the axes, where it hides no curve
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    return planners


def _runs_text(agg: Aggregate, env: str, env_id: str, planners: list[str]) -> str:
    curves = agg.curves[(agg.curves["env"] == env) & (agg.curves["env_id"] == env_id)]
    runs = curves.groupby("planner")["runs"].max()
    if runs.nunique() == 1:
        return f"{runs.iloc[0]} runs per planner"
    return "runs: " + ", ".join(f"{p} {runs[p]}" for p in planners)


def _figure(ncols: int, nrows: int, size: tuple[float, float]) -> Figure:
    return Figure(figsize=(size[0] * ncols, size[1] * nrows), layout="constrained")


def env_figure(agg: Aggregate, env: str, env_id: str, colors: dict[str, str]) -> Figure:
    with sns.axes_style("whitegrid"), sns.plotting_context("notebook", font_scale=0.9):
        fig = _figure(1, 1, (9.0, 4.5))
        draw_panel(fig.add_subplot(), agg, env, env_id, colors)
        fig.suptitle(BAND, fontsize=8, color="0.3", x=0.99, ha="right")
    return fig


def all_envs_figure(agg: Aggregate, colors: dict[str, str]) -> Figure:
    keys = panels(agg)
    ncols = 1 if len(keys) == 1 else 2  # two a row, as the paper's figures
    nrows = math.ceil(len(keys) / ncols)
    with sns.axes_style("whitegrid"), sns.plotting_context("notebook", font_scale=0.9):
        fig = _figure(ncols, nrows, (6.0, 4.0))
        axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
        shown: list[str] = []
        for ax, (_, env, env_id) in zip(axes, keys, strict=False):
            drawn = draw_panel(ax, agg, env, env_id, colors, legend=False)
            ax.set_title(f"{env_title(env_id)}\n{_runs_text(agg, env, env_id, drawn)}", fontsize=10)
            shown += [p for p in drawn if p not in shown]
        for ax in axes[len(keys) :]:
            ax.set_visible(False)
        # one legend for every panel: a planner has one colour throughout
        shown.sort(key=order_key(PLANNER_ORDER))
        handles = [
            Line2D([], [], color=colors[p], lw=0.9 if p == ORACLE else 2, label=p) for p in shown
        ]
        handles.append(Line2D([], [], color="0.35", lw=1, ls="--", label="reachable positions"))
        if ORACLE in shown:
            handles.append(
                Line2D(
                    [],
                    [],
                    color=colors[ORACLE],
                    lw=0.8,
                    ls=(0, (1, 2)),
                    label="oracle saturates (median)",
                )
            )
        fig.legend(
            handles=handles, loc="outside lower center", ncols=min(len(handles), 4), frameon=False
        )
        fig.suptitle(f"Positions found against iterations ({BAND})", fontsize=11)
    return fig


def save(fig: Figure, stem: Path) -> list[Path]:
    """`stem`.png and `stem`.pdf, each written atomically."""
    paths = []
    for fmt in FORMATS:
        path = stem.with_name(f"{stem.name}.{fmt}")
        # no creation date in the PDF: the same aggregate gives the same file
        meta = {"CreationDate": None} if fmt == "pdf" else None
        records.atomic_write(
            path,
            lambda tmp, fmt=fmt, meta=meta: fig.savefig(tmp, format=fmt, dpi=DPI, metadata=meta),
        )
        paths.append(path)
    return paths


def paper_runs(agg: Aggregate) -> Aggregate:
    """The aggregate of the runs without a variant: those the paper's figures show (ablations,
    weight sets and training seeds have figures and tables of their own)."""
    keep = {}
    for name in ("curves", "summary"):
        frame = getattr(agg, name)
        if "variant" in frame:
            frame = frame[frame["variant"].fillna("") == ""]
        keep[name] = frame
    return dataclasses.replace(agg, **keep)


def sensitivity_figure(frame: pd.DataFrame) -> Figure:
    """CA-RRT's reduction against weighted RRT's median, one point per weight set (its 95% CI
    as an error bar), one line per env: how much of the reduction the baseline decides."""
    with sns.axes_style("whitegrid"), sns.plotting_context("notebook", font_scale=0.9):
        fig = _figure(1, 1, (7.0, 4.5))
        ax = fig.add_subplot()
        for env, g in frame.groupby("env", sort=False):
            g = g.sort_values("baseline_p50")
            finite = g[np.isfinite(g["baseline_p50"])]
            err = [
                finite["reduction"] - finite["reduction_ci_low"],
                finite["reduction_ci_high"] - finite["reduction"],
            ]
            ax.errorbar(
                finite["baseline_p50"],
                finite["reduction"],
                yerr=err,
                marker="o",
                capsize=3,
                label=f"{env} ({g['metric'].iloc[0]})",
            )
            for r in finite.itertuples():
                ax.annotate(
                    r.weights,
                    (r.baseline_p50, r.reduction),
                    fontsize=7,
                    xytext=(4, 4),
                    textcoords="offset points",
                )
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set_xlabel("weighted RRT: median iterations (the baseline's strength)")
        ax.set_ylabel("CA-RRT: reduction against weighted RRT")
        ax.yaxis.set_major_formatter(matplotlib.ticker.PercentFormatter(1.0))
        ax.legend(frameon=False, fontsize=8)
        ax.set_title("CA-RRT's reduction under each weight set (95% bootstrap CIs)")
    return fig


GAME_XLABEL = "frames (an action lasts env.frameskip frames)"
GAME_YLABELS = {"rooms": "rooms found", "cells": "cells found"}


def game_figure(curves: pd.DataFrame, colors: dict[str, str]) -> Figure:
    """One game's figure from its rows of games_curves: a panel per measure it has (rooms,
    then cells), per planner its median line and 5th-95th percentile band against frames."""
    measures = [m for m in GAME_MEASURES if (curves["measure"] == m).any()]
    planners = sorted(curves["planner"].unique(), key=order_key(PLANNER_ORDER))
    env_id, cell = curves["env_id"].iloc[0], curves["cell"].iloc[0]
    with sns.axes_style("whitegrid"), sns.plotting_context("notebook", font_scale=0.9):
        fig = _figure(len(measures), 1, (5.5, 4.0))
        axes = fig.subplots(1, len(measures), squeeze=False).ravel()
        for ax, measure in zip(axes, measures, strict=True):
            here = curves[curves["measure"] == measure]
            for planner in planners:
                c = here[here["planner"] == planner]
                if c.empty:
                    continue
                color, runs = colors[planner], int(c["runs"].max())
                ax.fill_between(c["frames"], c["p05"], c["p95"], color=color, alpha=0.2, lw=0)
                ax.plot(c["frames"], c["p50"], color=color, lw=2, label=f"{planner} (n={runs})")
            ax.set_xlim(0, int(here["frames"].max()))
            ax.set_ylim(0, max(1.0, float(here["p95"].max())) * 1.06)
            ax.set_xlabel(GAME_XLABEL)
            ax.set_ylabel(GAME_YLABELS[measure])
            ax.xaxis.set_major_formatter(matplotlib.ticker.EngFormatter(sep=""))
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 4))
        fig.suptitle(f"{game_title(env_id)} (cell {cell}): {BAND}", fontsize=11)
    return fig


def write_figures(agg: Aggregate, out: Path) -> list[Path]:
    """Every env's figure and the all-panels figure into `out`, and the weights' sensitivity
    figure where the aggregate has weight-set variants, and a figure per game without ground
    truth (`game_figure`); returns the paths written."""
    from carrt.analysis.reproduction import sensitivity_frame

    sensitivity = (
        sensitivity_frame(agg.summary, agg.comparisons)
        if not agg.summary.empty and not agg.comparisons.empty and "variant" in agg.summary
        else pd.DataFrame()
    )
    game_curves = agg.game_curves
    agg = paper_runs(agg)
    if agg.curves.empty and game_curves.empty:
        raise AggregateError("the aggregate has no curves to draw")
    out = Path(out)
    minigrid = set(agg.curves.get("planner", []))
    colors = planner_colors(sorted(minigrid))
    # a game's planner in the colour it has on minigrid; one that ran on games only, in the
    # colour it has among all
    every = planner_colors(sorted(minigrid | set(game_curves.get("planner", []))))
    game_colors = {p: colors.get(p, c) for p, c in every.items()}
    paths = []
    if not agg.curves.empty:
        for stem, env, env_id in panels(agg):
            paths += save(env_figure(agg, env, env_id, colors), out / stem)
        paths += save(all_envs_figure(agg, colors), out / "all_envs")
    if not sensitivity.empty:
        paths += save(sensitivity_figure(sensitivity), out / "sensitivity")
    games = games_of(game_curves)
    for env, env_id, cell in games:
        part = game_curves[
            (game_curves["env"] == env)
            & (game_curves["env_id"] == env_id)
            & (game_curves["cell"].astype(str) == cell)
        ]
        paths += save(game_figure(part, game_colors), out / figure_stem(env, env_id, cell, games))
    return paths
