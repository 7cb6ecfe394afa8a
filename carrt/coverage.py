"""The coverage picture of one run: the map, every found cell tinted by when it was found, and
every reachable cell that was not found marked."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402

from carrt.records import atomic_write  # noqa: E402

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
