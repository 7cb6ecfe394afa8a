"""The coverage picture of one run: the map, every found cell tinted by when it was found, and
every reachable cell that was not found marked.

A single run draws it into its run dir; a sweep does not (`coverage: auto`), because a
matplotlib figure costs more than a short run. Draw it for any complete run dir afterwards:

    python -m carrt.coverage RUN_DIR [RUN_DIR ...]

The map is rebuilt from the record's config (its env and instance), so the picture is the
run's own. A game without ground truth (Atari, carrt.games) has no map to tint: its picture is
its coverage curve, the cells found against the frames played (`draw_curve`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from carrt import records
from carrt.planners.base import Problem
from carrt.records import atomic_write

TILE = 16


def save_coverage(
    path: Path,
    env,
    discoveries: list[tuple[int, int, int]],
    reachable: frozenset[tuple[int, int]],
    iterations: int,
    title: str,
) -> None:
    """Draw the env's current state (its start) with the run's discoveries onto `path`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    frame = env.get_full_render(highlight=False, tile_size=TILE)
    height, width = frame.shape[:2]
    cells_w, cells_h = width // TILE, height // TILE
    found = np.full((cells_h, cells_w), np.nan)
    for iteration, x, y in discoveries:
        found[y, x] = iteration
    missed = sorted(reachable - {(x, y) for _, x, y in discoveries})

    aspect = cells_h / cells_w
    fig_w = 4.5 if aspect > 1 else 9.0
    fig, ax = plt.subplots(figsize=(fig_w, min(max(fig_w * aspect, 3.0), 14.0)))
    ax.imshow(frame, extent=(0, cells_w, cells_h, 0), interpolation="nearest")
    norm = Normalize(vmin=0, vmax=max(iterations, 1))
    tint = ax.imshow(
        found,
        extent=(0, cells_w, cells_h, 0),
        cmap="viridis",
        norm=norm,
        alpha=0.6,
        interpolation="nearest",
    )
    if missed:
        xs, ys = zip(*missed, strict=True)
        ax.scatter(
            np.array(xs) + 0.5,
            np.array(ys) + 0.5,
            marker="x",
            s=40,
            c="red",
            linewidths=1.5,
            label=f"reachable, not found ({len(missed)})",
        )
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.02), fontsize=8, frameon=False)
    fig.colorbar(tint, ax=ax, fraction=0.04, pad=0.02, label="iteration of first visit")
    ax.set_title(title.replace(": ", ":\n", 1), fontsize=8)
    ax.set_xticks([])
    ax.set_yticks([])
    fig.tight_layout()
    atomic_write(Path(path), lambda tmp: fig.savefig(tmp, format="png", dpi=100))
    plt.close(fig)


def draw_run(run_dir: Path, problem, record: dict[str, Any], discoveries) -> Path:
    """`coverage.png` of a run, from its problem (at its start state) and its discoveries."""
    problem.sim.restore(problem.start)
    path = Path(run_dir) / records.COVERAGE
    save_coverage(
        path,
        problem.sim.env,
        [tuple(int(v) for v in row) for row in discoveries],
        problem.reachable,
        max(record["iterations"], 1),
        f"{record['planner']} on {problem.env_id} #{problem.instance}: "
        f"{record['positions_found']}/{len(problem.reachable)} in {record['iterations']} "
        "iterations",
    )
    return path


def draw_curve(run_dir: Path, record: dict[str, Any], discoveries) -> Path:
    """`coverage.png` of a game's run: the cells found against the frames played (an iteration
    is one action of `frameskip` frames; the seeding's finds count at 0)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    game = record["game"]
    frameskip = record["config"]["env"]["frameskip"]
    found = np.sort(np.array([int(row[0]) for row in discoveries], dtype=np.int64)) * frameskip
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    ax.step(
        np.append(found, max(game["frames"], 1)),
        np.append(np.arange(1, len(found) + 1), len(found)),
        where="post",
    )
    ax.set_xlabel("frames")
    ax.set_ylabel(f"cells found ({game['cell']})")
    rooms = f", {game['rooms_found']} rooms" if game["rooms_found"] is not None else ""
    ax.set_title(
        f"{record['planner']} on {record['env_id']} seed {record['seed']}: "
        f"{game['cells_found']} cells{rooms} in {game['frames']} frames",
        fontsize=8,
    )
    fig.tight_layout()
    path = Path(run_dir) / records.COVERAGE
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=100))
    plt.close(fig)
    return path


def draw_run_dir(run_dir: Path) -> Path:
    """`coverage.png` of a complete run dir, its map rebuilt from the record's config."""
    record = records.read_record(run_dir)
    if record.get("game"):
        found = records.read_discoveries(run_dir).itertuples(index=False)
        return draw_curve(run_dir, record, found)
    if "config" not in record:
        raise records.RecordError(f"{Path(run_dir) / records.RUN_JSON}: no config to rebuild from")
    config = record["config"]
    env = config["env"]
    problem = Problem.make(env["id"], config["instance"], **env["kwargs"])
    frame = records.read_discoveries(run_dir)
    return draw_run(run_dir, problem, record, frame.itertuples(index=False))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m carrt.coverage", description="Draw coverage.png of complete run dirs."
    )
    parser.add_argument("run_dirs", nargs="+", type=Path, metavar="RUN_DIR")
    args = parser.parse_args(argv)
    status = 0
    for run_dir in args.run_dirs:
        try:
            print(draw_run_dir(run_dir))
        except (records.RecordError, ValueError, OSError) as e:
            print(f"carrt.coverage: error: {e}", file=sys.stderr)
            status = 1
    return status


if __name__ == "__main__":
    sys.exit(main())
