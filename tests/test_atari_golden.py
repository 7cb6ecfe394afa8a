"""Golden records of small Atari runs (tests/golden/atari.json): recomputed here, they must match
exactly, as the minigrid ones (tests/test_golden.py) do. A change that moves one is a change of
results: rewrite them on purpose with `python tests/test_atari_golden.py`, and say why in the
commit.

Each run is short (the emulator costs about a hundred times a minigrid step): every planner that
runs on Atari, on each game carrt knows the RAM of, with each cell kind, and Go-Explore (carrt's
variant and the presets) on the cells of their kinds; CA-RRT, CA-Go-Explore and HS-RRT with the
shipped Montezuma demonstration (and the CA planners with its shipped policy).
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
RECORDS = ROOT / "tests" / "golden" / "atari.json"
BUDGET = 300
# Go-Explore's explorations are 100 steps each, drawn 100 cells a batch: a longer run, so that
# its archive grows past the first few explorations
BUDGETS = {
    "go_explore": 2000,
    "go_explore_ref_montezuma": 2000,
    "go_explore_ref_downscaled": 2000,
    "ca_go_explore": 2000,
    # Frontier holds each pair's action up to 16 steps: a longer run, past its first nodes
    "frontier": 1000,
    "ca_frontier": 1000,
}
# (planner, game, cell, seed)
SAMPLE = (
    ("rrt", "MontezumaRevenge", "montezuma", 0),
    ("rrt", "MontezumaRevenge", "montezuma", 1),
    ("weighted_rrt", "MontezumaRevenge", "montezuma", 0),
    ("weighted_rrt", "MontezumaRevenge", "montezuma", 1),
    ("rrt", "MontezumaRevenge", "downscaled", 0),
    ("rrt", "Venture", "room", 0),
    ("weighted_rrt", "PrivateEye", "room", 0),
    ("rrt", "Pitfall", "downscaled", 0),
    ("rrt", "Freeway", "downscaled", 0),
    ("go_explore", "MontezumaRevenge", "montezuma", 0),
    ("go_explore_ref_montezuma", "MontezumaRevenge", "montezuma", 0),
    ("go_explore_ref_montezuma", "MontezumaRevenge", "montezuma", 1),
    ("go_explore_ref_downscaled", "Pitfall", "downscaled", 0),
    # the demonstration's planners, with the shipped Montezuma demonstration and its policy
    ("ca_rrt", "MontezumaRevenge", "montezuma", 0),
    ("hs_rrt", "MontezumaRevenge", "montezuma", 0),
    ("ca_go_explore", "MontezumaRevenge", "montezuma", 0),
    ("frontier", "MontezumaRevenge", "montezuma", 0),
    ("frontier", "Venture", "room", 0),
    ("frontier", "Pitfall", "downscaled", 0),
    ("ca_frontier", "MontezumaRevenge", "montezuma", 0),
)
# what each planner needs beside the game: hand weights over the ALE's 18 actions
# (conf/weights/atari.yaml), and the
# demonstration and its cloned policy
NEEDS = {
    "weighted_rrt": ["weights=atari"],
    "go_explore": ["weights=atari"],
    "ca_rrt": ["weights=atari", "demo=montezuma", "bc=cnn_atari"],
    "hs_rrt": ["weights=atari", "demo=montezuma"],
    "ca_go_explore": ["weights=atari", "demo=montezuma", "bc=cnn_atari"],
    "ca_frontier": ["weights=atari", "demo=montezuma", "bc=cnn_atari"],
}


def outcome(planner: str, game: str, cell: str, seed: int) -> dict[str, Any]:
    from hydra import compose, initialize_config_dir

    from carrt import records
    from carrt.run import explore, game_outcomes

    overrides = [
        "env=atari",
        f"env.game={game}",
        f"cell={cell}",
        f"planner={planner}",
        f"seed={seed}",
        f"budget={BUDGETS.get(planner, BUDGET)}",
        "progress=false",
    ] + NEEDS.get(planner, [])
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides)
    problem, result, _ = explore(cfg)
    rows = [[int(i), records.cell_text(c)] for i, c in result.discoveries]
    return {
        "planner": planner,
        "game": game,
        "cell": cell,
        "seed": seed,
        **{k: getattr(result, k) for k in records.OUTCOME_KEYS},
        "discoveries": hashlib.sha256(json.dumps(rows).encode()).hexdigest()[:16],
        **{k: v for k, v in game_outcomes(problem, result).items() if k not in ("game", "cell")},
    }


def compute() -> list[dict[str, Any]]:
    return [outcome(*run) for run in SAMPLE]


def test_the_atari_golden_records_are_recomputed_exactly():
    want = json.loads(RECORDS.read_text())
    got = compute()
    assert [(r["planner"], r["game"], r["cell"], r["seed"]) for r in want] == list(SAMPLE)
    moved = [
        f"{w['planner']} {w['game']} {w['cell']} seed {w['seed']}: "
        + ", ".join(
            f"{k} {w.get(k)!r} -> {g.get(k)!r}" for k in w.keys() | g.keys() if w.get(k) != g.get(k)
        )
        for w, g in zip(want, got, strict=True)
        if w != g
    ]
    assert not moved, "\n".join(moved)


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    from carrt import records

    text = json.dumps(compute(), indent=1) + "\n"
    records.atomic_write(RECORDS, lambda tmp: tmp.write_text(text))
    print(f"{len(SAMPLE)} runs -> {RECORDS}")
