"""Atari demonstrations: the scripted Montezuma demonstration, and an Atari dataset's format.

**The format** of an Atari demonstration dataset (carrt's writer here and the browser
recorder's alike; `carrt.demos.storage` writes and loads both kinds): one Minari dataset, one
episode, as a minigrid demonstration, with

- ``observations``: the first-person view a cloned policy reads, one per step
  (``len(actions) + 1``: after ``env.reset(seed=instance)`` and after each ``env.step``), uint8
  of shape (56, 56, 3): `carrt.games.atari.view_window` of the RAM and of the RGB observation
  gymnasium's ``env.step`` gave (the screen's 56 x 56 window around the player, black past its
  edge);
- ``actions``: the ALE action index (the full action space's order, ALE's ``Action`` enum:
  NOOP 0, FIRE 1, UP 2, RIGHT 3, LEFT 4, DOWN 5, ..., DOWNLEFTFIRE 17), as
  ``env.step`` takes it with ``full_action_space=True``;
- ``rewards``, ``terminations``, ``truncations``: as ``env.step`` gave them;
- ``infos["ram"]``: the 128 bytes of RAM at every step (uint8, (n + 1, 128)), what the view's
  window is placed by and what a loader checks the replay against;
- the episode's ``seed`` is the instance, ``env_spec`` is ``ALE/<Game>-v5`` with the
  demonstration's env kwargs, gymnasium's own names: ``frameskip`` 4,
  ``repeat_action_probability`` 0.0, ``full_action_space`` true (`ENV_KWARGS`);
- the metadata's ``carrt`` entry as a minigrid demonstration's (env id, instance, env kwargs,
  source, name), its ``observations`` text naming this format (`OBSERVATIONS`).

Loading replays the actions through carrt's `AtariGame` and checks every view and every RAM
byte against the stored ones: a dataset that gymnasium's ``env.step`` wrote replays exactly
through the game the planners explore.

**The shipped Montezuma demonstration** (`montezuma_demo`, carrt/demos/data/montezuma) is
scripted key presses: `SCRIPT`, a fixed list of (action, times held) worked out by hand against
the RAM's player position, through the first room the way a player takes it: down the middle
ladder, a jump onto the rope and from it onto the right ledge, down the right ladder, past the
skull along the floor, up the left ladder to the key; back the same way (the skull jumped
again), up the middle ladder, a jump over the gap to the left floor, through the left door
(which the key opens) and into room 0. No life is lost; `montezuma_demo` checks each of these
milestones on the play and refuses a script that misses one.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from carrt.demos.base import Demonstration
from carrt.games.atari import GAMES, VIEW, AtariGame, GameSpec, view_window
from carrt.games.cells import CellSpec

# gymnasium's ALE/<Game>-v5 kwargs of every Atari demonstration: carrt's env=atari settings
ENV_KWARGS = {"frameskip": 4, "repeat_action_probability": 0.0, "full_action_space": True}
MONTEZUMA = "ALE/MontezumaRevenge-v5"
RAM_BYTES = 128
OBSERVATIONS = (
    "carrt.games.atari.view_window of each step's RAM and RGB observation: the 56x56x3 "
    "first-person view around the player; actions are ALE action indices (full action space); "
    "infos.ram is the RAM at every step"
)

# The Montezuma script: (action, times held, what it does). RAM x and y are the player's
# (x grows rightwards, y upwards: 235 the top floor, 192 the ledges, 148 the bottom floor).
SCRIPT: tuple[tuple[str, int, str], ...] = (
    ("NOOP", 1, "the game starts: the player on the top platform, x 77 y 235"),
    ("DOWN", 8, "down the middle ladder onto the conveyor ledge (y 192)"),
    ("RIGHT", 10, "right along the conveyor to its edge"),
    ("RIGHTFIRE", 1, "jump right onto the rope (x 109)"),
    ("NOOP", 8, "land on the rope"),
    ("RIGHTFIRE", 1, "jump right off the rope onto the right ledge"),
    ("NOOP", 12, "land (x 131, y 192)"),
    ("DOWN", 20, "down the right ladder to the bottom floor (x 133, y 148)"),
    ("LEFT", 8, "left along the floor toward the skull"),
    ("LEFTFIRE", 1, "jump over the skull"),
    ("LEFT", 20, "on to the left ladder's foot (x 20)"),
    ("UP", 20, "up the left ladder to the key's ledge (y 192)"),
    ("LEFT", 2, "under the key"),
    ("FIRE", 1, "jump for the key: it is in the inventory (score 100)"),
    ("NOOP", 12, "land"),
    ("RIGHT", 3, "back to the left ladder"),
    ("DOWN", 20, "down to the bottom floor"),
    ("NOOP", 45, "wait for the skull to come back within a jump"),
    ("RIGHT", 13, "right toward the skull"),
    ("RIGHTFIRE", 1, "jump over the skull"),
    ("RIGHT", 15, "on to the right ladder's foot (x 133)"),
    ("UP", 20, "up the right ladder to the right ledge"),
    ("LEFT", 2, "to the ledge's edge"),
    ("LEFTFIRE", 1, "jump left onto the rope"),
    ("NOOP", 12, "hang on"),
    ("LEFTFIRE", 1, "jump left off the rope onto the conveyor"),
    ("NOOP", 12, "land (x 75)"),
    ("UP", 15, "up the middle ladder to the top platform (x 77, y 235)"),
    ("LEFT", 2, "to the platform's left edge"),
    ("LEFTFIRE", 1, "jump the gap onto the left floor"),
    ("NOOP", 10, "land (x 50)"),
    ("LEFT", 13, "left: the key opens the left door (score 400), then into room 0"),
)


class ScriptError(RuntimeError):
    """The scripted play missed a milestone."""


def is_atari(env_id: str) -> bool:
    """Whether a demonstration's env is an ALE game (gymnasium's `ALE/<Game>-v5`)."""
    return str(env_id).startswith("ALE/")


def game_spec(env_id: str) -> GameSpec:
    name = str(env_id).removeprefix("ALE/").removesuffix("-v5")
    spec = GAMES.get(name, GameSpec(name))
    if spec.extra.get("view") is None:
        raise ValueError(
            f"a demonstration on {env_id} has no first-person view to store: carrt knows where "
            "the player is drawn on ALE/MontezumaRevenge-v5 only"
        )
    return spec


def make_game(demo: Demonstration) -> AtariGame:
    """carrt's game of the demonstration: its env kwargs (gymnasium's names), a lost life not
    ending anything (a demonstration's play goes on as the player's did)."""
    kwargs = dict(demo.env_kwargs)
    spec = game_spec(demo.env_id)
    kind = spec.default_cell
    return AtariGame(
        demo.env_id,
        CellSpec(name=kind, kind=kind),
        int(demo.instance),
        frameskip=int(kwargs.get("frameskip", 4)),
        repeat_action_probability=float(kwargs.get("repeat_action_probability", 0.0)),
        full_action_space=bool(kwargs.get("full_action_space", False)),
        max_frames_per_episode=int(kwargs.get("max_num_frames_per_episode", 108000)),
        life_loss="continues",
    )


def replay(demo: Demonstration) -> tuple[np.ndarray, np.ndarray]:
    """(views, rams) of every step through carrt's `AtariGame`: len(actions) + 1 of each."""
    game = make_game(demo)
    views, rams = [game.first_person_view()], [game.ale.getRAM().copy()]
    for step, action in enumerate(demo.actions):
        if not 0 <= int(action) < game.n_actions:
            raise ValueError(
                f"action {action!r} at step {step} is not valid: valid actions are "
                f"0..{game.n_actions - 1} ({demo.env_id}'s)"
            )
        game.step(int(action))
        views.append(game.first_person_view())
        rams.append(game.ale.getRAM().copy())
    return np.stack(views).astype(np.uint8), np.stack(rams).astype(np.uint8)


def replay_views(demo: Demonstration) -> tuple[np.ndarray, np.ndarray]:
    """(views, actions): the first-person view the player saw before each action."""
    if not demo.actions:
        raise ValueError(f"demonstration {demo.name or demo.env_id!r} has no actions to clone")
    views, _ = replay(demo)
    return views[:-1], np.asarray(demo.actions, dtype=np.int64)


# -- the dataset ----------------------------------------------------------------------------------


def record_episode(demo: Demonstration) -> dict[str, Any]:
    """Play the demonstration through gymnasium's own `env.step`: what is stored is what the
    ALE env gives (loading checks that carrt's game agrees)."""
    import ale_py
    import gymnasium as gym

    gym.register_envs(ale_py)
    ale_py.ALEInterface.setLoggerMode(ale_py.LoggerMode.Error)
    spec = game_spec(demo.env_id)
    env = gym.make(demo.env_id, **dict(demo.env_kwargs))
    try:
        obs, _ = env.reset(seed=int(demo.instance))
        ale = env.unwrapped.ale
        views, rams = [view_window(spec, ale.getRAM(), obs)], [ale.getRAM().copy()]
        rewards, terminations, truncations = [], [], []
        n = len(demo.actions)
        for step, action in enumerate(demo.actions):
            if not 0 <= int(action) < env.action_space.n:
                raise ValueError(
                    f"action {action!r} at step {step} is not valid: valid actions are "
                    f"0..{env.action_space.n - 1}"
                )
            obs, reward, terminated, truncated, _ = env.step(int(action))
            views.append(view_window(spec, ale.getRAM(), obs))
            rams.append(ale.getRAM().copy())
            rewards.append(float(reward))
            terminations.append(bool(terminated))
            truncations.append(bool(truncated))
            if (terminated or truncated) and step < n - 1:
                raise ValueError(
                    f"the game ended at step {step} of {n}: a demonstration cannot go on after "
                    "its episode ends"
                )
        n_actions = int(env.action_space.n)
    finally:
        env.close()
    return {
        "observations": np.asarray(views, dtype=np.uint8),
        "actions": np.asarray(demo.actions, dtype=np.int64),
        "rewards": rewards,
        "terminations": terminations,
        "truncations": truncations,
        "infos": {"ram": np.asarray(rams, dtype=np.uint8)},
        "n_actions": n_actions,
    }


def observation_space() -> spaces.Box:
    return spaces.Box(0, 255, (VIEW, VIEW, 3), np.uint8)


def check_episode(episode: Any, file: Any, fix: str, error: type) -> tuple[np.ndarray, ...]:
    """(actions, views, rams) of a stored Atari episode, their shapes checked."""
    try:
        actions = np.asarray(episode.actions, dtype=np.int64).reshape(-1)
        views = np.asarray(episode.observations, dtype=np.uint8)
        rams = np.asarray(episode.infos["ram"], dtype=np.uint8)
    except (KeyError, TypeError, ValueError) as e:
        raise error(f"{file} lacks part of a carrt Atari demonstration ({e}); {fix}") from e
    n = len(actions)
    if views.shape != (n + 1, VIEW, VIEW, 3) or rams.shape != (n + 1, RAM_BYTES):
        raise error(
            f"{file}: {n} actions need {n + 1} views of {VIEW}x{VIEW}x3 and {n + 1} RAMs of "
            f"{RAM_BYTES} bytes, found {views.shape} and {rams.shape}; {fix}"
        )
    return actions, views, rams


def differs(demo: Demonstration, views: np.ndarray, rams: np.ndarray) -> str | None:
    """Where carrt's game, replaying `demo`, first differs from the stored views and RAM (None:
    nowhere)."""
    got_views, got_rams = replay(demo)
    for step in range(len(got_views)):
        when = "at the start" if step == 0 else f"after step {step}"
        if not np.array_equal(got_rams[step], rams[step]):
            byte = int(np.flatnonzero(got_rams[step] != rams[step])[0])
            return (
                f"{when} RAM byte {byte} is {got_rams[step][byte]}, the demonstration says "
                f"{rams[step][byte]}"
            )
        if not np.array_equal(got_views[step], views[step]):
            return f"{when} the view differs from the stored observation"
    return None


# -- the scripted demonstration -------------------------------------------------------------------


def montezuma_demo(instance: int, name: str = "montezuma") -> Demonstration:
    """The scripted Montezuma demonstration (`SCRIPT`) on ALE seed `instance`, its milestones
    checked: the key picked up, then the left door opened, then room 0 entered, no life lost."""
    demo = Demonstration(
        env_id=MONTEZUMA,
        instance=int(instance),
        actions=(),
        source="scripted",
        env_kwargs=dict(ENV_KWARGS),
        name=name,
    )
    game = make_game(demo)
    index = {n: i for i, n in enumerate(game.action_names)}
    spec = game.spec
    actions: list[int] = []
    lives = game.ale.lives()
    key_at = door_at = room_at = None
    for action, times, _ in SCRIPT:
        for _ in range(times):
            game.step(index[action])
            actions.append(index[action])
            ram = game.ale.getRAM()
            score = game.snapshot()[4]
            if game.ale.lives() < lives or ram[spec.death] != 0:
                raise ScriptError(f"the Montezuma script loses a life at step {len(actions)}")
            if key_at is None and score >= 100:
                key_at = len(actions)
            if door_at is None and score >= 400:
                door_at = len(actions)
            if room_at is None and int(ram[spec.room]) != 1:
                room_at = len(actions)
    if key_at is None or door_at is None or room_at is None or not key_at < door_at <= room_at:
        raise ScriptError(
            f"the Montezuma script misses a milestone: key at step {key_at}, door at step "
            f"{door_at}, another room at step {room_at}"
        )
    return Demonstration(
        env_id=MONTEZUMA,
        instance=int(instance),
        actions=tuple(actions),
        source="scripted",
        env_kwargs=dict(ENV_KWARGS),
        name=name,
    )
