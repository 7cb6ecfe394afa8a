"""The policies shipped with the package: `python -m carrt.bc.ship`.

    python -m carrt.bc.ship            # train what is missing, drop what no recipe names
    python -m carrt.bc.ship --force    # train every one again (the weights move: say why)
    python -m carrt.bc.ship --check    # list them; exit 1 if one is missing, stale or damaged

The experiments' CA-RRT policies are every shipped demonstration (conf/demo/) cloned with the
bc config the experiments use (conf/bc/cnn.yaml), for each training seed `bc.seed` in
`SHIPPED_SEEDS` (CA-RRT's results are reported over them, so a sweep over `bc.seed=0,1,2,3,4`
never trains at run time). Each is trained here and written to
`carrt/bc/data/<hash of demo + bc recipe>.pt`, with its weights' hash in
`carrt/bc/data/manifest.json`; `carrt.bc.checkpoint` explains how runs use them. After a change
to a shipped demonstration or to that bc config, the old names are no longer asked for: run this,
then `make golden`, and commit both with the reason.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from carrt.bc.checkpoint import (
    MANIFEST,
    SHIPPED_DIR,
    CheckpointError,
    checkpoint_name,
    save_checkpoint,
    shipped_manifest,
    weights_digest,
)
from carrt.bc.train import as_demo, as_dict, load_model, train
from carrt.records import atomic_write

# (conf/demo/<name>, conf/bc/<name>): the shipped demonstrations with the experiments' bc config
SHIPPED_POLICIES = (
    ("dual_hallway", "cnn"),
    ("cascading_lock_door", "cnn"),
    ("dual_hallway_noisy", "cnn"),
)
# the training seeds (bc.seed) each of them ships for
SHIPPED_SEEDS = (0, 1, 2, 3, 4)
# (conf/demo/<name>, conf/bc/<name>, its seeds): the games' policies, each for the seeds its
# results are reported over (Montezuma's Revenge, env=atari: the paper's network over frames)
SHIPPED_GAME_POLICIES = (("montezuma", "cnn_atari", (0,)),)
CONF = Path(__file__).resolve().parents[2] / "conf"


def recipe(demo: str, bc: str, seed: int | None = None) -> tuple[Any, dict[str, Any]]:
    """The demonstration and resolved bc config that conf/ composes for these names (and the
    training seed `bc.seed`, when given)."""
    from hydra import compose, initialize_config_dir

    if not CONF.is_dir():
        raise FileNotFoundError(
            f"{CONF}: no such directory: the shipped policies are made from a checkout of the "
            "carrt repository (its conf/), not from an installed package"
        )
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        overrides = [f"demo={demo}", f"bc={bc}"] + ([] if seed is None else [f"bc.seed={seed}"])
        cfg = compose(config_name="config", overrides=overrides)
    return as_demo(cfg.demo), as_dict(cfg.bc)


def wanted() -> dict[str, tuple[str, str, Any, dict[str, Any]]]:
    """checkpoint name -> (demo name, bc name, demo, bc) for every shipped policy and seed."""
    out = {}
    every = [(d, b, SHIPPED_SEEDS) for d, b in SHIPPED_POLICIES] + list(SHIPPED_GAME_POLICIES)
    for demo_name, bc_name, seeds in every:
        for seed in seeds:
            demo, bc = recipe(demo_name, bc_name, seed)
            out[checkpoint_name(demo, bc)] = (demo_name, bc_name, demo, bc)
    return out


def problems() -> list[str]:
    """What is wrong with the shipped policies, one line each (none: all as they should be)."""
    manifest, found = shipped_manifest(), []
    names = wanted()
    for name, (demo_name, bc_name, _, _) in names.items():
        if not (SHIPPED_DIR / name).is_file():
            found.append(f"{demo_name} x {bc_name}: {SHIPPED_DIR / name} is missing")
            continue
        try:
            load_model(SHIPPED_DIR / name)
        except CheckpointError as e:
            found.append(f"{demo_name} x {bc_name}: {e}")
    for name in sorted({*manifest, *(p.name for p in SHIPPED_DIR.glob("*.pt"))} - set(names)):
        found.append(f"{name}: shipped, but no shipped recipe asks for it (stale)")
    return found


def ship(force: bool = False) -> list[str]:
    """Train the missing (every one, with `force`) shipped policies, drop the stale ones and
    rewrite the manifest; returns what was done, one line each."""
    names, manifest, done = wanted(), shipped_manifest(), []
    SHIPPED_DIR.mkdir(parents=True, exist_ok=True)
    for name, (demo_name, bc_name, demo, bc) in names.items():
        path = SHIPPED_DIR / name
        if path.is_file() and name in manifest and not force:
            continue
        payload = train(demo, bc)
        save_checkpoint(path, payload)
        manifest[name] = {
            "demo": demo_name,
            "bc": bc_name,
            "seed": bc["seed"],
            "weights": weights_digest(payload["state_dict"]),
            "torch": payload["torch"],
            "train_accuracy": round(payload["train_accuracy"], 4),
        }
        done.append(
            f"trained {demo_name} x {bc_name} seed {bc['seed']} -> {path} "
            f"({manifest[name]['weights']}, training accuracy {manifest[name]['train_accuracy']})"
        )
    for name in sorted(set(manifest) - set(names)):
        del manifest[name]
        done.append(f"dropped {name} from {MANIFEST}")
    text = json.dumps(manifest, indent=1, sort_keys=True) + "\n"
    atomic_write(MANIFEST, lambda tmp: tmp.write_text(text))
    for stale in sorted(p for p in SHIPPED_DIR.glob("*.pt") if p.name not in names):
        stale.unlink()
        done.append(f"removed {stale} (no shipped recipe asks for it)")
    return done


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--force", action="store_true", help="train every one again")
    parser.add_argument("--check", action="store_true", help="check them, change nothing")
    args = parser.parse_args(argv)
    if args.check:
        found = problems()
        for name, entry in sorted(shipped_manifest().items()):
            print(
                f"{entry['demo']} x {entry['bc']} seed {entry.get('seed')}: {name} (weights "
                f"{entry['weights']}, training accuracy {entry['train_accuracy']})"
            )
        for line in found:
            print(f"carrt.bc.ship: {line}", file=sys.stderr)
        return 1 if found else 0
    for line in ship(force=args.force) or ["every shipped policy is there already"]:
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
