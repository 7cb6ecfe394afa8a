"""CA-RRT against weighted RRT on an Atari game, paired by seed: cells and rooms at the same frames.

    python -m carrt.run -m env=atari demo=montezuma bc=cnn_atari weights=atari \\
        planner=ca_rrt,weighted_rrt 'seed=range(6)' budget=50000 hydra.sweep.dir=DIR
    python experiments/atari_ca_rrt.py DIR/atari [--frames 200000]

Both planners are read at the same frame count: every frame either planner spent counts,
CA-RRT's rollouts included (its seeding steps, at the start of its run), so CA-RRT's count is
read where its frames reach that of weighted RRT's budget. A cell counts when the step that
found it lies within the frames (discoveries.parquet: a seeded cell at the end of seeding, a
cell found at iteration i at (seeding steps + i) steps); a room counts when the step that first
reached it does (run.json's `game.rooms`). The frames CA-RRT spends drawing restored states'
screens for its policy's views (`extras.bc_view_frames`) are printed beside, not counted.
Prints, per seed and in all, each planner's counts, their paired difference (CA-RRT minus
weighted RRT), its mean with a 95% paired bootstrap interval (scipy, 10,000 resamples, seed 0)
and the seeds where CA-RRT finds more, as many and fewer.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

PLANNERS = ("ca_rrt", "weighted_rrt")


def read(run_dir: Path) -> dict:
    record = json.loads((run_dir / "run.json").read_text())
    found = pd.read_parquet(run_dir / "discoveries.parquet", columns=["iteration"])
    frameskip = record["config"]["env"]["frameskip"]
    seeding = record["env_steps"] - record["iterations"]
    return {
        "seed": record["seed"],
        "frames": record["game"]["frames"],
        # the env step at which each cell was found: seeded ones at the end of seeding at most
        "cell_frames": (seeding + found["iteration"].to_numpy()) * frameskip,
        "room_frames": np.array([step for _, step in record["game"]["rooms"]]) * frameskip,
        "view_frames": record["extras"].get("bc_view_frames", 0),
    }


def interval(diffs: np.ndarray) -> tuple[float, float]:
    from scipy.stats import bootstrap

    if len(diffs) < 2 or np.all(diffs == diffs[0]):
        return float(diffs.mean()), float(diffs.mean())
    res = bootstrap((diffs,), np.mean, n_resamples=10_000, random_state=np.random.default_rng(0))
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", type=Path, help="the sweep's env dir: <planner>/seed=*/run.json")
    parser.add_argument("--frames", type=int, default=None, help="default: weighted RRT's budget")
    args = parser.parse_args(argv)
    runs = {p: {} for p in PLANNERS}
    for planner in PLANNERS:
        for run_dir in sorted((args.dir / planner).glob("seed=*")):
            if (run_dir / "run.json").exists():
                r = read(run_dir)
                runs[planner][r["seed"]] = r
    seeds = sorted(set(runs["ca_rrt"]) & set(runs["weighted_rrt"]))
    if not seeds:
        print(f"no seed with both planners' complete runs under {args.dir}", file=sys.stderr)
        return 2
    frames = args.frames or min(runs["weighted_rrt"][s]["frames"] for s in seeds)
    rows = []
    for s in seeds:
        row = {"seed": s}
        for p in PLANNERS:
            r = runs[p][s]
            row[f"{p} cells"] = int((r["cell_frames"] <= frames).sum())
            row[f"{p} rooms"] = int((r["room_frames"] <= frames).sum())
        row["ca_rrt view frames"] = runs["ca_rrt"][s]["view_frames"]
        rows.append(row)
    table = pd.DataFrame(rows)
    print(f"at {frames:,} frames, {len(seeds)} seeds paired ({', '.join(map(str, seeds))})\n")
    print("| " + " | ".join(table.columns) + " |")
    print("|" + " --- |" * len(table.columns))
    for values in table.itertuples(index=False):
        print("| " + " | ".join(f"{v:,}" for v in values) + " |")
    print()
    for what in ("cells", "rooms"):
        ca, w = table[f"ca_rrt {what}"].to_numpy(), table[f"weighted_rrt {what}"].to_numpy()
        d = (ca - w).astype(float)
        low, high = interval(d)
        print(
            f"{what}: ca_rrt median {np.median(ca):g}, weighted_rrt median {np.median(w):g}; "
            f"paired difference mean {d.mean():+.1f} (95% bootstrap CI {low:+.1f} to "
            f"{high:+.1f}); ca_rrt more on {(d > 0).sum()}, as many on {(d == 0).sum()}, "
            f"fewer on {(d < 0).sum()} of {len(d)} seeds"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
