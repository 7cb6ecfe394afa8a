"""Planted game bugs: the config group `bug`, their placement on any minigrid env, and their
detection (issue #14; Lu et al. 2022 measure game testing on planted bugs the same way).

    env = carrt.bugs.make_env(config)      # the bugged env of a run's config, at its start
    bugs = env.unwrapped.bugs              # what was planted, where (carrt.bugs.kinds.Bug)

The kinds and how each one is made of the game's own mechanics: `carrt.bugs.kinds`. A planner
finds them through `Problem.monitor` (`carrt.bugs.monitor.Monitor`, the contract in
docs/ARCHITECTURE.md); `python -m carrt.replay RUN_DIR` replays what it found with minigrid's
own `step`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from carrt.bugs.kinds import (
    HEADINGS,
    KINDS,
    PLACE,
    Bug,
    BuggedResetError,
    BugPlacementError,
    bugged_class,
)
from carrt.bugs.monitor import Monitor
from carrt.objects import BoundedGrid
from carrt.reach import reachable_positions
from carrt.sim import unwrap_minigrid

# The run's independent streams (carrt.run): the planner draws from spawn 1 of the seed, the
# bugs' placement from spawn 2.
BUG_STREAM = 2


def placement_rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(BUG_STREAM,)))


def kinds_of(config: Mapping[str, Any]) -> list[str]:
    """The bug kinds a resolved run config plants (none for `bug=none`, or a config from
    before bugs existed)."""
    bug = config.get("bug") or {}
    kinds = list(bug.get("kinds") or [])
    unknown = [k for k in kinds if k not in KINDS]
    if unknown:
        raise ValueError(f"bug kinds {unknown} are not valid: choose among {', '.join(KINDS)}")
    return kinds


def plant(
    env: gym.Env,
    kinds: Sequence[str],
    seed: int,
    env_name: str = "",
    instance: int | None = None,
) -> list[Bug]:
    """Plant one bug of each kind on the env (reset on its instance), placed from `seed`.

    `instance`: the instance the env was reset on (`env.reset(seed=instance)`). The bugged
    env's `reset()` then rebuilds that instance with the same bugs (`bugged_class`); without
    it, the bugged env refuses every reset, as it cannot tell which map it stands on.

    Raises BugPlacementError, naming the map and the kind, when a kind has no place on it.
    """
    base = unwrap_minigrid(env)
    if not kinds:
        return []
    where = env_name or f"{base.spec.id if base.spec else type(base).__name__}"
    kinds, seed = list(kinds), int(seed)

    def place(env: Any) -> list[Bug]:
        rng = placement_rng(seed)
        reachable = reachable_positions(env)  # the plain map's
        bugs = [PLACE[kind](env, rng, reachable, where) for kind in kinds]
        if any(b.kind == "wall_gap" for b in bugs) and not isinstance(env.grid, BoundedGrid):
            # the agent in the outer wall faces the outside: it reads as wall, as on carrt's maps
            env.grid.__class__ = BoundedGrid
        return bugs

    bugs = place(base)
    plain = getattr(type(base), "plain_class", type(base))
    base.__class__ = bugged_class(plain, bugs, None if instance is None else int(instance), place)
    base.bugs = tuple(bugs)
    return bugs


def make_env(config: Mapping[str, Any], render_mode: str | None = None) -> gym.Env:
    """The env of a resolved run config (a record's `config`), reset on its instance, with the
    config's bugs planted as the run planted them (`env.unwrapped.bugs`).

    Its bugs survive a reset: `reset()` and `reset(seed=<the config's instance>)` rebuild the
    instance with the same bugs, the same objects on the same cells (an agent that resets every
    episode plays the bugged map every episode); a reset onto another instance raises
    `BuggedResetError` (why: `carrt.bugs.kinds.bugged_class`): make that instance's env from
    its own config."""
    env_cfg = config["env"]
    kwargs = dict(env_cfg.get("kwargs") or {})
    if render_mode is not None:
        kwargs["render_mode"] = render_mode
    env = gym.make(env_cfg["id"], **kwargs)
    instance = int(config["instance"])
    env.reset(seed=instance)
    where = f"{env_cfg['id']} instance {instance}"
    plant(env, kinds_of(config), int(config["seed"]), where, instance=instance)
    return env


__all__ = [
    "BUG_STREAM",
    "HEADINGS",
    "KINDS",
    "Bug",
    "BugPlacementError",
    "BuggedResetError",
    "Monitor",
    "kinds_of",
    "make_env",
    "placement_rng",
    "plant",
]
