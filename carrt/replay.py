"""Replay a run's bug reports the way a tester would: with minigrid's own `env.step`.

    python -m carrt.replay RUN_DIR [--bug NAME] [--gif out.gif]
    python -m carrt.replay RUN_DIR --cell CELL|all [--gif out.gif]   (an Atari run's cells:
                                                                     carrt.games.replay)

For every bug the run found (or the one named by --bug), builds the bugged env from the run
record's config (`carrt.bugs.make_env`, on the instance's reset), plays the recorded `actions`
through the env's own `step` (not carrt's Simulator), and checks that the bug shows at the end
(a crash: that the last action raises, and no earlier one). `--gif` draws the path as an
animated GIF (the bug named, or the first found). Exit 0 when every bug replayed reproduces, 1
naming the first that does not, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from carrt import records
from carrt.bugs import make_env
from carrt.bugs.kinds import Bug
from carrt.sim import GameCrash, unwrap_minigrid
from carrt.state import ACTION_NAMES

TILE = 16  # pixels a cell in the GIF
FRAME_MS = 120


class ReplayError(Exception):
    """A bug report that does not reproduce."""


def _bug_of(env, name: str) -> Bug:
    for bug in unwrap_minigrid(env).bugs:
        if bug.name == name:
            return bug
    raise ReplayError(f"the rebuilt env has no bug {name!r}: was it made with this carrt?")


def replay(
    config: dict[str, Any], entry: dict[str, Any], frames: list | None = None
) -> tuple[int, str]:
    """Play one bug report on a fresh bugged env; (steps, what showed). Raises ReplayError
    naming what went wrong. With `frames`, appends the full-map image of every state."""
    env = make_env(config)
    base = unwrap_minigrid(env)
    bug = _bug_of(env, entry["name"])
    actions = list(entry["actions"] or [])

    def frame() -> None:
        if frames is not None:
            frames.append(base.get_frame(highlight=False, tile_size=TILE))

    frame()
    for i, action in enumerate(actions):
        try:
            env.step(int(action))
        except GameCrash as crash:
            if bug.kind == "crash" and i == len(actions) - 1:
                return len(actions), f"the game crashed on step {i + 1} ({crash})"
            raise ReplayError(
                f"step {i + 1} of {len(actions)} ({ACTION_NAMES[int(action)]}) crashed the game "
                "before the report's end"
            ) from None
        frame()
    if bug.kind == "crash":
        raise ReplayError(f"the {len(actions)} actions end without the crash")
    if not bug.shows_env(base):
        x, y = (int(v) for v in base.agent_pos)
        raise ReplayError(
            f"after {len(actions)} actions the agent stands at ({x}, {y}) and the bug does not "
            f"show ({bug.description})"
        )
    return len(actions), "the bug shows"


def write_gif(frames: Sequence[np.ndarray], path: Path) -> None:
    from PIL import Image

    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    # the last frame held longer: the bug on screen
    durations = [FRAME_MS] * (len(images) - 1) + [FRAME_MS * 15]

    def write(tmp: Path) -> None:
        images[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=durations,
            loop=0,
            optimize=True,
        )

    records.atomic_write(path, write)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m carrt.replay", description=__doc__.split("\n")[0]
    )
    parser.add_argument(
        "run_dir", type=Path, help="a run dir (its run.json); with --cell all, or a dir of runs"
    )
    parser.add_argument("--bug", help="replay only this bug (its name in run.json's bugs)")
    parser.add_argument("--gif", type=Path, help="write the path as an animated GIF here")
    parser.add_argument("--cell", help="an Atari run's found cell to replay, or all")
    args = parser.parse_args(argv)
    if args.cell is not None:
        from carrt.games import replay as games_replay

        return games_replay.main(args.run_dir, args.cell, args.gif)
    try:
        record = records.read_record(args.run_dir)
    except records.RecordError as e:
        print(f"carrt.replay: error: {e}", file=sys.stderr)
        return 2
    entries = record.get("bugs") or []
    if args.bug is not None:
        names = [e["name"] for e in entries]
        if args.bug not in names:
            print(
                f"carrt.replay: error: bug {args.bug!r} is not in {args.run_dir}: its bugs are "
                f"{', '.join(names) or 'none (a run without bugs)'}",
                file=sys.stderr,
            )
            return 2
        entries = [e for e in entries if e["name"] == args.bug]
    found = [e for e in entries if e.get("found_at") is not None]
    for e in entries:
        if e.get("found_at") is None:
            print(f"{e['name']}: not found by this run, nothing to replay")
    if not found:
        print(f"carrt.replay: {args.run_dir}: no found bug to replay")
        return 0
    frames: list | None = [] if args.gif else None
    for i, entry in enumerate(found):
        try:
            steps, what = replay(record["config"], entry, frames if i == 0 else None)
        except ReplayError as e:
            print(f"FAILED {entry['name']} ({entry['kind']}): {e}", file=sys.stderr)
            return 1
        print(
            f"{entry['name']} ({entry['kind']}): reproduced with minigrid's step in {steps} "
            f"actions: {what} ({entry['description']})"
        )
    if frames:
        write_gif(frames, args.gif)
        print(f"{found[0]['name']}: {len(frames)} frames -> {args.gif}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
