"""Replay a game run's found cells the way a tester would: through gymnasium's `env.step`.

    python -m carrt.replay RUN_DIR --cell CELL [--gif out.gif]
    python -m carrt.replay RUN_DIR --cell all

For the cell named (as discoveries.parquet writes it, `carrt.records.cell_text`), or every found
cell with `all`, builds `gymnasium.make(env_id)` with the run's own settings (frameskip, sticky
actions off, the action space, the episode limit), resets it on the run's instance, plays the
recorded path with `env.step` (not carrt's AtariGame), and checks that the state it ends in
has that cell. `--gif` draws the path of the one cell named. Exit 0 when every path replayed
reaches its cell, 1 naming the first that does not, 2 on bad input.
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


class ReplayError(Exception):
    """A found cell whose path does not reach it."""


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


def replay_cell(
    config: dict[str, Any], cell: str, actions: list[int], frames: list | None = None
) -> int:
    """Play `actions` from the reset through gymnasium; the steps played. Raises ReplayError
    when the state reached is not in `cell`."""
    env = make_env(config, render=frames is not None)
    name, _ = rom_of(config["env"]["id"])
    of = cell_function(CellSpec.from_config(config["cell"]), GAMES.get(name, GameSpec(name)))
    ale = env.unwrapped.ale
    if frames is not None:
        frames.append(env.render())
    for i, action in enumerate(actions):
        _, _, terminated, truncated, _ = env.step(int(action))
        if frames is not None:
            frames.append(env.render())
        if (terminated or truncated) and i < len(actions) - 1:
            raise ReplayError(f"the game ended on step {i + 1} of {len(actions)}")
    reached = records.cell_text(of(ale.getRAM(), ale))
    env.close()
    if reached != cell:
        raise ReplayError(f"after {len(actions)} actions the state's cell is {reached}")
    return len(actions)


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
    todo = found if cell == "all" else found[found["cell"] == cell]
    frames: list | None = [] if gif is not None and cell != "all" else None
    for row in todo.itertuples(index=False):
        try:
            steps = replay_cell(record["config"], row.cell, list(row.path), frames)
        except ReplayError as e:
            print(f"FAILED cell {row.cell}: {e}", file=sys.stderr)
            return 1
        if cell != "all":
            print(f"cell {row.cell}: reached with gymnasium's step in {steps} actions")
    if cell == "all":
        print(f"{len(todo)} cells: each reached with gymnasium's step ({record['env_id']})")
    if frames:
        write_gif(frames, gif)
        print(f"cell {cell}: {len(frames)} frames -> {gif}")
    return 0
