"""Generate the shipped demonstrations (carrt/demos/data/<name>) with the scripted tester.

    python -m carrt.demos.make                  # every shipped demonstration; refuses to overwrite
    python -m carrt.demos.make --force          # regenerate them
    python -m carrt.demos.make dual_hallway --out /tmp/demos

They are recorded on instance 1_000_000 (`DEMO_INSTANCE`), outside every sweep's seed range,
so that no evaluation run ever sees the map a demonstration was played on (docs/ARCHITECTURE.md).
Their metadata says they come from the scripted tester (source "scripted"), not a person;
Montezuma's (`montezuma`) is scripted key presses (carrt.demos.atari.SCRIPT).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from carrt.demos.shipped import NOISE, SHIPPED


def dir_size(path: Path) -> int:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file())


def main(argv: list[str] | None = None) -> int:
    from carrt.demos.scripted import demo_positions, scripted_demo
    from carrt.demos.storage import SHIPPED_DIR, load_demo, save_demo

    parser = argparse.ArgumentParser(
        prog="python -m carrt.demos.make",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("names", nargs="*", help=f"which to make (default: all of {list(SHIPPED)})")
    parser.add_argument(
        "--out", type=Path, default=SHIPPED_DIR, help="the dir (default: %(default)s)"
    )
    parser.add_argument("--force", action="store_true", help="overwrite existing datasets")
    args = parser.parse_args(argv)
    unknown = [n for n in args.names if n not in SHIPPED]
    if unknown:
        parser.error(f"unknown demonstrations {unknown}: valid names are {list(SHIPPED)}")
    names = args.names or list(SHIPPED)
    existing = [args.out / n for n in names if (args.out / n).exists()]
    if existing and not args.force:
        print(
            f"refusing to overwrite {', '.join(map(str, existing))}: pass --force to regenerate",
            file=sys.stderr,
        )
        return 1
    for name in names:
        env_id, instance, kwargs = SHIPPED[name]
        # (an Atari game's: scripted key presses, carrt.demos.atari)
        demo = scripted_demo(env_id, instance, kwargs, name=name, noise=NOISE.get(name, 0.0))
        path = save_demo(demo, args.out / name, overwrite=args.force)
        load_demo(str(path), env_id=env_id, instance=instance)  # it replays as stored
        reach = "" if env_id.startswith("ALE/") else f", {len(demo_positions(demo))} positions"
        print(
            f"{name}: {env_id} instance {instance}, {len(demo.actions)} actions{reach} -> "
            f"{path} ({dir_size(path) / 1000:.0f} KB)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
