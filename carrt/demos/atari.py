"""An Atari game's demonstration: its episode as carrt's game plays it, and its replay through
gymnasium's own `env.step`.

The dataset is a minigrid demonstration's (carrt.demos.storage: one Minari episode, the `carrt`
entry of format carrt.demo/1 in its metadata, named and loaded alike), holding what an Atari
episode has:

- **observations**: the first-person view, 56 x 56 x 3 uint8, before the first action and after
  each: the frame's window around the player that a cloned policy reads
  (`carrt.games.atari.view_window`; the paper's input size, so that its network takes it as it
  is). Not the 210 x 160 screen: a screen is 100 KB a step and a policy never reads it, and the
  view is what `carrt.bc` learns from. A game without a view (carrt knows where the player is
  drawn on Montezuma only) has no demonstration: its dataset would hold nothing to clone.
- **infos**: `ram`, the 128 bytes of RAM; `position`, the player's position in the sampling box
  as a planner's state holds it (`AtariGame`'s first two fields); `lives`; and `frame_digest`,
  the BLAKE2b-128 digest of each screen, so that a replay checks every pixel without the dataset
  storing them.
- **rewards, terminations, truncations** as gymnasium's env gives them (game over; ALE's frame
  limit).
- the demonstration's `env_kwargs` are gymnasium's `ALE/<Game>-v5` keywords it was played under
  (`ENV_KWARGS`: 4 frames an action, sticky actions off, the full action set, ALE's frame
  limit); its instance is the ALE seed (`AtariGame`'s; the episode is reset with it). Atari
  demonstrations live on `DEMO_INSTANCE` as minigrid's do, though no ALE game here draws
  anything from its seed with sticky actions off.

The episode is played through `carrt.games.atari.AtariGame`, on ALE's own interface, as a
planner plays the game; `verify_replay` plays the same actions through
`gym.make(env_id, **env_kwargs)` reset with the instance, with `env.step`, and names the first
step whose RAM, screen, view, position, lives, reward or ending differs. The browser recorder
(carrt.recorder) and the scripted tester write this one format.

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

import hashlib
from typing import Any

import numpy as np
from gymnasium import spaces

from carrt.demos.base import Demonstration

# gymnasium's keywords of an ALE/<Game>-v5 env, as carrt plays Atari (carrt/games/conf/env/
# atari.yaml's defaults): every demonstration names these; ALE's frame limit only where it is not
# ALE/<Game>-v5's own (`MAX_FRAMES`), so that a recorded Montezuma demonstration and the shipped
# one have the same kwargs (a cloned policy's checkpoint is named by them, carrt.bc.checkpoint)
ENV_KWARGS: dict[str, Any] = {
    "frameskip": 4,
    "repeat_action_probability": 0.0,
    "full_action_space": True,
}
MAX_FRAMES = 108000
KWARGS = (*ENV_KWARGS, "max_num_frames_per_episode")
MONTEZUMA = "ALE/MontezumaRevenge-v5"
VIEW_SHAPE = (56, 56, 3)
RAM_SIZE = 128
DIGEST_SIZE = 16
OBSERVATIONS = (
    "the first-person view, 56x56x3 uint8 (the frame's window around the player, "
    "carrt.games.atari.view_window); infos.ram is the RAM, infos.position the player's position "
    "in the sampling box, infos.lives the lives, infos.frame_digest each screen's BLAKE2b-128"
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
    """Whether `env_id` names an ALE game (gymnasium's ALE/<Game>-v5)."""
    return str(env_id).startswith("ALE/")


def env_kwargs_of(env: dict[str, Any]) -> dict[str, Any]:
    """gymnasium's keywords for an `env=atari` config (carrt/games/conf/env/atari.yaml)."""
    kwargs = {
        "frameskip": int(env["frameskip"]),
        "repeat_action_probability": float(env["repeat_action_probability"]),
        "full_action_space": bool(env["full_action_space"]),
    }
    if int(env["max_frames_per_episode"]) != MAX_FRAMES:
        kwargs["max_num_frames_per_episode"] = int(env["max_frames_per_episode"])
    return kwargs


def _kwargs(demo: Demonstration) -> dict[str, Any]:
    unknown = sorted(set(demo.env_kwargs) - set(KWARGS))
    if unknown:
        raise ValueError(
            f"env_kwargs {unknown} of {demo.env_id} are not valid for an Atari demonstration: "
            f"it takes {', '.join(KWARGS)}"
        )
    return {**ENV_KWARGS, "max_num_frames_per_episode": MAX_FRAMES, **dict(demo.env_kwargs)}


def check_recordable(env_id: str) -> None:
    """A ValueError naming the games that have a demonstration when `env_id`'s has none (no
    first-person view), or when it is no ALE game."""
    from carrt.games.atari import GAMES, GameSpec, has_view, rom_of

    name, _ = rom_of(env_id)
    if not has_view(GAMES.get(name, GameSpec(name))):
        games = [g.name for g in GAMES.values() if has_view(g)]
        raise ValueError(
            f"{env_id} has no first-person view for a cloned policy, so a demonstration of it "
            f"would hold nothing to clone (carrt knows where the player is drawn on "
            f"{', '.join(games)} only): record env.game={games[0]}"
        )


def make_game(env_id: str, instance: int, env_kwargs: dict[str, Any], cell: Any = None):
    """carrt's game (`AtariGame`, ALE's interface) of a demonstration: a lost life goes on, as
    the player goes on; `cell` (a `CellSpec`) counts what is found, the game's own by default."""
    from carrt.games.atari import GAMES, AtariGame, GameSpec, rom_of
    from carrt.games.cells import CellSpec

    if cell is None:
        name, _ = rom_of(env_id)
        kind = GAMES.get(name, GameSpec(name)).default_cell
        cell = CellSpec(kind, kind)
    kwargs = {**ENV_KWARGS, "max_num_frames_per_episode": MAX_FRAMES, **env_kwargs}
    return AtariGame(
        env_id,
        cell,
        int(instance),
        frameskip=kwargs["frameskip"],
        repeat_action_probability=kwargs["repeat_action_probability"],
        full_action_space=kwargs["full_action_space"],
        max_frames_per_episode=kwargs["max_num_frames_per_episode"],
        life_loss="continues",
    )


def frame_digest(frame: np.ndarray) -> np.ndarray:
    return np.frombuffer(
        hashlib.blake2b(np.ascontiguousarray(frame).tobytes(), digest_size=DIGEST_SIZE).digest(),
        dtype=np.uint8,
    )


def ended(ale: Any) -> tuple[bool, bool]:
    """(terminated, truncated) as gymnasium's ALE env says them after a step."""
    return bool(ale.game_over(with_truncation=False)), bool(ale.game_truncated())


def observation_space() -> spaces.Box:
    return spaces.Box(0, 255, VIEW_SHAPE, np.uint8)


def record_episode(demo: Demonstration) -> dict[str, Any]:
    """The episode of `demo` played through carrt's game: what a dataset stores."""
    check_recordable(demo.env_id)
    game = make_game(demo.env_id, demo.instance, _kwargs(demo))
    state = game.snapshot()
    views, rams = [game.first_person_view()], [game.ale.getRAM().copy()]
    positions, lives = [state[:2]], [state[5]]
    digests = [frame_digest(game.frame())]
    rewards, terminations, truncations = [], [], []
    n = len(demo.actions)
    for step, action in enumerate(demo.actions):
        if not 0 <= int(action) < game.n_actions:
            raise ValueError(
                f"action {action!r} at step {step} is not valid: valid actions are "
                f"0..{game.n_actions - 1} ({', '.join(game.action_names)})"
            )
        score = state[4]
        game.step(int(action))
        state = game.snapshot()
        terminated, truncated = ended(game.ale)
        views.append(game.first_person_view())
        rams.append(game.ale.getRAM().copy())
        positions.append(state[:2])
        lives.append(state[5])
        digests.append(frame_digest(game.frame()))
        rewards.append(float(state[4] - score))
        terminations.append(terminated)
        truncations.append(truncated)
        if (terminated or truncated) and step < n - 1:
            end = "game is over" if terminated else "frame limit is reached"
            raise ValueError(
                f"the {end} at step {step} of {n}: a demonstration cannot go on after its "
                "episode ends"
            )
    return {
        "observations": np.asarray(views, dtype=np.uint8),
        "actions": np.asarray(demo.actions, dtype=np.int64),
        "rewards": rewards,
        "terminations": terminations,
        "truncations": truncations,
        "infos": {
            "ram": np.asarray(rams, dtype=np.uint8),
            "position": np.asarray(positions, dtype=np.int64),
            "lives": np.asarray(lives, dtype=np.int64),
            "frame_digest": np.asarray(digests, dtype=np.uint8),
        },
    }


def action_space(demo: Demonstration) -> spaces.Discrete:
    game = make_game(demo.env_id, demo.instance, _kwargs(demo))
    return spaces.Discrete(game.n_actions)


def requirements() -> list[str]:
    from importlib import metadata

    return [f"ale-py=={metadata.version('ale-py')}"]


def check_episode(episode: Any, n: int) -> dict[str, np.ndarray] | str:
    """The stored arrays of an Atari episode of `n` actions, or what is wrong with them."""
    try:
        stored = {
            "views": np.asarray(episode.observations, dtype=np.uint8),
            "ram": np.asarray(episode.infos["ram"], dtype=np.uint8),
            "position": np.asarray(episode.infos["position"], dtype=np.int64),
            "lives": np.asarray(episode.infos["lives"], dtype=np.int64).reshape(-1),
            "frame_digest": np.asarray(episode.infos["frame_digest"], dtype=np.uint8),
            "rewards": np.asarray(episode.rewards, dtype=np.float64).reshape(-1),
            "terminations": np.asarray(episode.terminations, dtype=bool).reshape(-1),
            "truncations": np.asarray(episode.truncations, dtype=bool).reshape(-1),
        }
    except (KeyError, TypeError, ValueError) as e:
        return f"it lacks part of an Atari demonstration ({e})"
    shapes = {
        "views": (n + 1, *VIEW_SHAPE),
        "ram": (n + 1, RAM_SIZE),
        "position": (n + 1, 2),
        "lives": (n + 1,),
        "frame_digest": (n + 1, DIGEST_SIZE),
        "rewards": (n,),
        "terminations": (n,),
        "truncations": (n,),
    }
    for key, shape in shapes.items():
        if stored[key].shape != shape:
            return f"{n} actions need {key} of shape {shape}, found {stored[key].shape}"
    return stored


def verify_replay(demo: Demonstration, stored: dict[str, np.ndarray]) -> str | None:
    """Play `demo` through gymnasium's env (`env.step`) from its reset and compare every step
    with `stored` (`check_episode`'s arrays); the first difference, or None."""
    import ale_py
    import gymnasium as gym

    from carrt.games.atari import GAMES, GameSpec, rom_of, view_window

    gym.register_envs(ale_py)
    name, _ = rom_of(demo.env_id)
    spec = GAMES.get(name, GameSpec(name))
    # the position as carrt's game reads it from RAM (the sampling box)
    position = make_game(demo.env_id, demo.instance, _kwargs(demo)).position_of
    env = gym.make(demo.env_id, **_kwargs(demo))
    try:
        frame, _ = env.reset(seed=int(demo.instance))
        ale = env.unwrapped.ale

        def differs(step: int, frame: np.ndarray) -> str | None:
            ram = ale.getRAM()
            if not np.array_equal(ram, stored["ram"][step]):
                where = np.flatnonzero(ram != stored["ram"][step]).tolist()
                return f"its RAM differs at bytes {where[:8]}"
            if not np.array_equal(frame_digest(frame), stored["frame_digest"][step]):
                return "its screen differs"
            if not np.array_equal(view_window(spec, ram, frame), stored["views"][step]):
                return "its first-person view differs from the stored observation"
            if tuple(position(ram.tobytes())) != tuple(stored["position"][step]):
                return f"the player is at {position(ram.tobytes())}, the demonstration says " + str(
                    tuple(stored["position"][step])
                )
            if ale.lives() != stored["lives"][step]:
                return f"{ale.lives()} lives, the demonstration says {stored['lives'][step]}"
            return None

        problem, step = differs(0, frame), 0
        if problem is None:
            for step, action in enumerate(demo.actions, start=1):
                frame, reward, terminated, truncated, _ = env.step(int(action))
                problem = differs(step, frame)
                said = stored["rewards"][step - 1]
                if problem is None and float(reward) != said:
                    problem = f"reward {reward}, the demonstration says {said}"
                if problem is None and (terminated, truncated) != (
                    bool(stored["terminations"][step - 1]),
                    bool(stored["truncations"][step - 1]),
                ):
                    problem = f"the episode's end (terminated {terminated}, truncated {truncated})"
                if problem is not None:
                    break
    finally:
        env.close()
    if problem is None:
        return None
    return f"{'at the start' if step == 0 else f'after step {step}'}: {problem}"


# -- what a cloned policy learns from -------------------------------------------------------------


def replay(demo: Demonstration) -> tuple[np.ndarray, np.ndarray]:
    """(views, rams) of every step through carrt's `AtariGame`: len(actions) + 1 of each."""
    game = make_game(demo.env_id, demo.instance, _kwargs(demo))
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
    game = make_game(demo.env_id, demo.instance, _kwargs(demo))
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
