"""Golden records: the key outcomes of a sample of runs, which must come out the same on every
machine (README, "What reproduces where").

    python tests/golden/golden.py            # rewrite tests/golden/records.json (`make golden`)
    python tests/golden/golden.py --check    # recompute and compare, as tests/test_golden.py does

The sample: every planner of conf/planner/ on every paper map of conf/env/ (HS-RRT on the maps
of its demonstrations only: it refuses any other), three seeds each, with budgets small enough
that the whole sample runs in well under a minute. CA-RRT runs on the shipped checkpoints
(carrt/bc/data/); a run that had to train its policy fails the check, since training is where
the machine shows through. A change that moves any outcome regenerates this file on purpose,
and its commit says why.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

from carrt import records

ROOT = Path(__file__).resolve().parents[2]
CONF = ROOT / "conf"
RECORDS = Path(__file__).resolve().parent / "records.json"

PLANNERS = (
    "rrt",
    "weighted_rrt",
    "ca_rrt",
    "ca_rrt_seed_only",
    "ca_rrt_prior_only",
    "hs_rrt",
    "go_explore",
    "go_explore_ref_montezuma",
    "go_explore_ref_pitfall",
    "go_explore_ref_downscaled",
    "ca_go_explore",
    "frontier",
    "ca_frontier",
    "oracle",
)
ENVS = ("dual_hallway", "sideways", "distractors", "distractors_obstacles", "cascading_lock_door")
# HS-RRT replays its demonstration on the map it was recorded on: the envs whose demo is its own
HS_RRT_ENVS = ("dual_hallway", "cascading_lock_door")
SEEDS = (0, 1, 2)
# Iterations. CascadingLockDoor is small (74 positions), so that some runs saturate within it.
BUDGETS = {"cascading_lock_door": 4000}
BUDGET = 3000
# The outcomes compared; the discoveries by their hash.
KEYS = records.OUTCOME_KEYS


def sample() -> list[tuple[str, str, int]]:
    return [
        (planner, env, seed)
        for env in ENVS
        for planner in PLANNERS
        if planner != "hs_rrt" or env in HS_RRT_ENVS
        for seed in SEEDS
    ]


def discoveries_hash(discoveries: list[tuple[int, int, int]]) -> str:
    rows = [[int(i), int(x), int(y)] for i, x, y in discoveries]
    return hashlib.sha256(json.dumps(rows).encode()).hexdigest()[:16]


def compose(planner: str, env: str, seed: int, models_dir: str):
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    overrides = [
        f"planner={planner}",
        f"env={env}",
        f"seed={seed}",
        f"budget={BUDGETS.get(env, BUDGET)}",
        "progress=false",
        f"models_dir={models_dir}",
    ]
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return hydra_compose(config_name="config", overrides=overrides)


def outcome(planner: str, env: str, seed: int, models_dir: str) -> dict[str, Any]:
    from carrt.run import explore

    _, result, _ = explore(compose(planner, env, seed, models_dir))
    row: dict[str, Any] = {"planner": planner, "env": env, "seed": seed}
    row.update({k: getattr(result, k) for k in KEYS})
    row["discoveries"] = discoveries_hash(result.discoveries)
    if "bc_checkpoint" in result.extras:
        row["bc_checkpoint"] = result.extras["bc_checkpoint"]
        row["bc_checkpoint_source"] = result.extras["bc_checkpoint_source"]
    return row


def compute(models_dir: str | None = None) -> list[dict[str, Any]]:
    models_dir = models_dir or tempfile.mkdtemp(prefix="carrt-golden-models-")
    return [outcome(p, e, s, models_dir) for p, e, s in sample()]


def differences(expected: list[dict], got: list[dict]) -> list[str]:
    """One line per run whose outcomes differ, naming what moved."""
    key = lambda r: (r["planner"], r["env"], r["seed"])  # noqa: E731
    want, have = {key(r): r for r in expected}, {key(r): r for r in got}
    lines = []
    for k in sorted(want.keys() | have.keys()):
        a, b = want.get(k), have.get(k)
        if a is None or b is None:
            lines.append(f"{k}: {'not in the golden records' if a is None else 'not recomputed'}")
            continue
        moved = {f: (a.get(f), b.get(f)) for f in a.keys() | b.keys() if a.get(f) != b.get(f)}
        if moved:
            lines.append(f"{k}: " + ", ".join(f"{f} {x!r} -> {y!r}" for f, (x, y) in moved.items()))
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare, do not write")
    parser.add_argument("--out", type=Path, default=RECORDS)
    parser.add_argument("--models-dir", default=None, help="default: a fresh temporary dir")
    args = parser.parse_args(argv)
    sys.path.insert(0, str(ROOT))

    rows = compute(args.models_dir)
    if args.check:
        diff = differences(json.loads(args.out.read_text()), rows)
        print("\n".join(diff) or f"{len(rows)} runs: all as in {args.out}")
        return 1 if diff else 0
    text = json.dumps(rows, indent=1) + "\n"
    records.atomic_write(args.out, lambda tmp: tmp.write_text(text))
    print(f"wrote {len(rows)} runs to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
