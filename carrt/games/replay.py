"""Replay a game run's found cells the way a tester would: through gymnasium's `env.step`.

    python -m carrt.replay RUN_DIR --cell CELL [--gif out.gif]
    python -m carrt.replay RUN_DIR --cell all
    python -m carrt.replay SWEEP_DIR --cell all

For the cell named (as discoveries.parquet writes it, `carrt.records.cell_text`), or every found
cell with `all`, builds `gymnasium.make(env_id)` with the run's own settings (frameskip, sticky
actions off, the action space, the episode limit), resets it on the run's instance, plays the
recorded path with `env.step` (not carrt's AtariGame), and checks that the state it ends in
has that cell. A path that begins another cell's path is checked on the way, where that path
reaches its end: the same steps from the same reset, played once. `--gif` draws the path of the
one cell named. Given a dir that holds run dirs (a sweep's) rather than a run, `--cell all`
replays every game run under it, and says how many of their cells were reached. Exit 0 when
every path replayed reaches its cell, 1 naming those that do not, 2 on bad input.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

from carrt import records
from carrt.games.atari import GAMES, GameSpec, rom_of
from carrt.games.cells import CellSpec, cell_function

FRAME_MS = 60


def make_env(config: dict[str, Any], render: bool = False):
    import ale_py
    import gymnasium as gym

    gym.register_envs(ale_py)
    ale_py.ALEInterface.setLoggerMode(ale_py.LoggerMode.Error)
    env = config["env"]
    made = gym.make(
        env["id"],
        frameskip=env["frameskip"],
        repeat_action_probability=env["repeat_action_probability"],
        full_action_space=env["full_action_space"],
        max_num_frames_per_episode=env["max_frames_per_episode"],
        render_mode="rgb_array" if render else None,
    )
    made.reset(seed=int(config["instance"]))
    return made


def replay_path(
    config: dict[str, Any],
    actions: list[int],
    checks: dict[int, list[str]],
    frames: list | None = None,
) -> list[str]:
    """Play `actions` from the reset through gymnasium, checking after `k` of them that the
    state is in each cell of `checks[k]`; a line for each cell not reached."""
    env = make_env(config, render=frames is not None)
    name, _ = rom_of(config["env"]["id"])
    of = cell_function(CellSpec.from_config(config["cell"]), GAMES.get(name, GameSpec(name)))
    ale = env.unwrapped.ale
    failed: list[str] = []

    def check(k: int) -> None:
        if k in checks:
            reached = records.cell_text(of(ale.getRAM(), ale))
            failed.extend(
                f"cell {cell}: after {k} actions the state's cell is {reached}"
                for cell in checks[k]
                if reached != cell
            )

    if frames is not None:
        frames.append(env.render())
    check(0)
    for i, action in enumerate(actions):
        _, _, terminated, truncated, _ = env.step(int(action))
        if frames is not None:
            frames.append(env.render())
        check(i + 1)
        if (terminated or truncated) and i < len(actions) - 1:
            failed.extend(
                f"cell {cell}: the game ended on step {i + 1} of its {k} actions"
                for k, cells in checks.items()
                if k > i + 1
                for cell in cells
            )
            break
    env.close()
    return failed


def replay_cells(config: dict[str, Any], found: list[tuple[str, tuple[int, ...]]]) -> list[str]:
    """Replay every (cell, path) of `found`; a line for each cell not reached. Paths are taken
    in order: those that begin the next one are checked while it is played (in sorted order the
    paths that begin with a path follow it at once), so that each maximal path is played once."""
    failures: list[str] = []
    ordered = sorted(found, key=lambda item: item[1])
    pending: dict[int, list[str]] = {}
    for i, (cell, path) in enumerate(ordered):
        pending.setdefault(len(path), []).append(cell)
        following = ordered[i + 1][1] if i + 1 < len(ordered) else None
        if following is not None and following[: len(path)] == path:
            continue  # checked on the way along the path it begins
        failures += replay_path(config, list(path), pending)
        pending = {}
    return failures


def write_gif(frames: list[np.ndarray], path: Path) -> None:
    from PIL import Image

    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    durations = [FRAME_MS] * (len(images) - 1) + [FRAME_MS * 25]  # the cell reached, held

    def write(tmp: Path) -> None:
        images[0].save(
            tmp, format="GIF", save_all=True, append_images=images[1:], duration=durations, loop=0
        )

    records.atomic_write(path, write)


def main(run_dir: Path, cell: str, gif: Path | None) -> int:
    if not (run_dir / records.RUN_JSON).exists() and run_dir.is_dir():
        return main_sweep(run_dir, cell, gif)
    try:
        record = records.read_record(run_dir)
    except records.RecordError as e:
        print(f"carrt.replay: error: {e}", file=sys.stderr)
        return 2
    if not record.get("game"):
        print(f"carrt.replay: error: {run_dir} is not a game's run: --cell replays Atari runs")
        return 2
    found = records.read_discoveries(run_dir)
    cells = found["cell"].tolist()
    if cell != "all" and cell not in cells:
        near = ", ".join(cells[:3])
        print(
            f"carrt.replay: error: cell {cell!r} is not among the {len(cells)} cells {run_dir} "
            f"found (e.g. {near}; all of them: --cell all)",
            file=sys.stderr,
        )
        return 2
    if cell == "all":
        failures = replay_cells(record["config"], _found(found))
        for line in failures:
            print(f"FAILED {line}", file=sys.stderr)
        if failures:
            return 1
        print(f"{len(found)} cells: each reached with gymnasium's step ({record['env_id']})")
        return 0
    (path,) = [list(row.path) for row in found.itertuples(index=False) if row.cell == cell]
    frames: list | None = [] if gif is not None else None
    failed = replay_path(record["config"], path, {len(path): [cell]}, frames)
    if failed:
        print(f"FAILED {failed[0]}", file=sys.stderr)
        return 1
    print(f"cell {cell}: reached with gymnasium's step in {len(path)} actions")
    if frames:
        write_gif(frames, gif)
        print(f"cell {cell}: {len(frames)} frames -> {gif}")
    return 0


def _found(frame) -> list[tuple[str, tuple[int, ...]]]:
    return [(row.cell, tuple(int(a) for a in row.path)) for row in frame.itertuples(index=False)]


def main_sweep(sweep_dir: Path, cell: str, gif: Path | None) -> int:
    """Every game run under `sweep_dir`, each found cell replayed."""
    if cell != "all" or gif is not None:
        print(
            f"carrt.replay: error: {sweep_dir} holds no run.json: a dir of runs replays with "
            "--cell all (a cell by name, or --gif, is a run's: give its run dir)",
            file=sys.stderr,
        )
        return 2
    runs = []
    for path in sorted(sweep_dir.rglob(records.RUN_JSON)):
        try:
            record = records.read_record(path.parent)
        except records.RecordError as e:
            print(f"carrt.replay: error: {e}", file=sys.stderr)
            return 2
        if record.get("game"):
            runs.append((path.parent, record))
    if not runs:
        print(f"carrt.replay: error: no game run under {sweep_dir}", file=sys.stderr)
        return 2
    total = reached = 0
    for run_dir, record in runs:
        found = _found(records.read_discoveries(run_dir))
        failures = replay_cells(record["config"], found)
        for line in failures:
            print(f"FAILED {run_dir}: {line}", file=sys.stderr)
        total += len(found)
        reached += len(found) - len(failures)
    share = f"{100 * reached / total:.1f}%" if total else "none"
    print(
        f"{len(runs)} game runs under {sweep_dir}: {reached} of {total} found cells ({share}) "
        "reached with gymnasium's step"
    )
    return 0 if reached == total else 1
