"""A bugged env stays bugged (issue #30): `carrt.bugs.make_env(config)` then `env.reset()` or
`env.reset(seed=instance)` rebuilds the instance with every planted bug, the same objects on the
same cells and the same crash; a reset onto another instance is refused and changes nothing."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from helpers import ALL_ACTIONS, explorer_actions
from omegaconf import OmegaConf

from carrt import bugs
from carrt.bugs.kinds import BuggedResetError, Guard, KeySkipDoor
from carrt.objects import encode_full
from carrt.reach import reachable_positions
from carrt.sim import GameCrash, Simulator
from carrt.state import PICKUP

CONF = Path(__file__).resolve().parents[1] / "conf" / "bug"
# every bug config but `none` (which plants nothing): wall_gap, softlock, key_skip, crash, all
BUG_CONFIGS = sorted(p.stem for p in CONF.glob("*.yaml") if p.stem != "none")
PAPER = "CARRT/DualHallway-v0"
ENVS = [PAPER, "CARRT/CascadingLockDoor-v0", "MiniGrid-DoorKey-8x8-v0"]


def kinds_of(name: str) -> list[str]:
    return list(OmegaConf.load(CONF / f"{name}.yaml").kinds)


def config(env_id: str, name: str, seed: int, instance: int | None = None) -> dict:
    return {
        "seed": seed,
        "instance": seed if instance is None else instance,
        "env": {"id": env_id, "kwargs": {}, "name": env_id},
        "bug": {"name": name, "kinds": kinds_of(name)},
    }


def planted(env) -> tuple:
    """The map as the bugs make it, told apart from the plain map: each cell's object by its
    class (a gap encodes as a wall, a trap and its guards as empty floor) and its encoding, a
    guard's trap, a broken door's heading and locks; the grid's class (a gap's map reads its
    outside as wall), the crash's trigger, the agent and what it carries."""
    base = env.unwrapped
    cells = []
    for index, obj in enumerate(base.grid.grid):
        if obj is None:
            continue
        extra: tuple = ()
        if isinstance(obj, Guard):
            extra = (obj.trap, obj.env is base)
        elif isinstance(obj, KeySkipDoor):
            extra = (obj.heading, tuple(sorted(obj.locks)), obj.is_open)
        cells.append((index, type(obj).__name__, tuple(int(v) for v in encode_full(obj)), extra))
    return (
        type(base).__name__,
        type(base.grid).__name__,
        getattr(base, "crash_at", None),
        (int(base.agent_pos[0]), int(base.agent_pos[1]), int(base.agent_dir)),
        base.carrying,
        tuple(cells),
    )


def _plain(env_id: str, instance: int):
    env = gym.make(env_id)
    env.reset(seed=instance)
    return env


def _play(env, actions) -> bool:
    """Play actions with minigrid's own step; True when the last one crashed the game."""
    for i, action in enumerate(actions):
        try:
            env.step(action)
        except GameCrash:
            assert i == len(actions) - 1, "crashed before the path's end"
            return True
    return False


def _path(env, bug) -> list[int]:
    """A shortest path from the env's state to where the bug shows (a crash: ending with the
    pickup that crashes), breadth first through the Simulator; a crash on the way is a dead
    end (`bug=all`: a pickup may crash where another bug's path passes)."""
    sim = Simulator(env)
    bug.bind(sim)
    start = sim.snapshot()
    parent: dict = {start: None}
    queue = deque([start])
    found = None
    while queue and found is None:
        state = queue.popleft()
        for action in ALL_ACTIONS:
            sim.restore(state)
            try:
                sim.step(action)
            except GameCrash:
                if bug.kind == "crash":
                    found = (state, action)
                    break
                continue
            child = sim.snapshot()
            if child in parent:
                continue
            parent[child] = (state, action)
            if bug.kind != "crash" and bug.shows(child):
                found = parent[child]
                break
            queue.append(child)
    sim.restore(start)
    assert found is not None, f"{bug.tag}: no path"
    node, action = found
    path = [action]
    while parent[node] is not None:
        node, action = parent[node]
        path.append(action)
    return path[::-1]


@pytest.mark.parametrize("env_id", ENVS)
@pytest.mark.parametrize("name", BUG_CONFIGS)
def test_a_reset_on_its_instance_keeps_every_bug(env_id, name):
    for seed in (0, 3):
        env = bugs.make_env(config(env_id, name, seed))
        base = env.unwrapped
        made, listed, cls = planted(env), base.bugs, type(base)
        assert len(listed) == len(kinds_of(name))
        assert made != planted(_plain(env_id, seed))  # the bugs are on this map, not the plain one
        reachable = reachable_positions(env)
        rng = np.random.default_rng(seed)
        for reset in ({"seed": seed}, {}, {"seed": seed, "options": {}}):
            # an episode first: to a bug (a door opened, the agent in the wall or trapped, a
            # crash), then on at random
            _play(env, _path(env, listed[-1]))
            _wander(env, rng)
            obs, _ = env.reset(**reset)
            assert planted(env) == made, reset
            assert base.bugs is listed and type(base) is cls
            assert reachable_positions(env) == reachable  # the bugged map's ground truth
            # the first observation is of the bugged map (gen_obs after the bugs)
            assert (obs["image"] == base.gen_obs()["image"]).all()
            assert obs["direction"] == made[3][2]


@pytest.mark.parametrize("name", BUG_CONFIGS)
def test_after_a_reset_every_bug_still_shows_through_minigrids_step(name):
    """What an agent that resets every episode meets: the bugs of the first episode again,
    each shown (or crashed into) by the path that shows it on a fresh env."""
    cfg = config(PAPER, name, 5)
    fresh = bugs.make_env(cfg)
    paths = {bug.name: _path(fresh, bug) for bug in fresh.unwrapped.bugs}
    env = bugs.make_env(cfg)
    rng = np.random.default_rng(0)
    for _ in range(2):  # two episodes of each
        for bug in env.unwrapped.bugs:
            _wander(env, rng)  # an episode of its own before the reset
            env.reset()
            crashed = _play(env, paths[bug.name])
            assert crashed if bug.kind == "crash" else bug.shows_env(env.unwrapped), bug.tag


def _wander(env, rng, steps: int = 60) -> None:
    for action in explorer_actions(rng, env, steps):
        try:
            env.step(action)
        except GameCrash:
            pass


@pytest.mark.parametrize("name", BUG_CONFIGS)
def test_a_reset_onto_another_instance_is_refused_and_changes_nothing(name):
    env = bugs.make_env(config(PAPER, name, 3))
    sim = Simulator(env)
    state = sim.snapshot()
    env.step(2)  # the agent moved: the refusal must not reset it either
    before = planted(env)
    with pytest.raises(BuggedResetError) as refused:
        env.reset(seed=4)
    message = str(refused.value)
    assert "seed=4" in message and "instance 3" in message and "reset(seed=3)" in message
    for bug in env.unwrapped.bugs:
        assert bug.tag in message
    assert "make_env" in message  # how to get instance 4's bugs
    assert planted(env) == before
    env.reset(seed=3)
    assert Simulator(env).snapshot() == state


def test_the_instance_is_the_configs_not_the_seeds():
    """HS-RRT runs many seeds on one instance: the bugs are drawn from the seed, on the
    config's instance, and a reset keeps to that instance."""
    env = bugs.make_env(config(PAPER, "all", seed=7, instance=3))
    made = planted(env)
    assert env.unwrapped.bug_instance == 3
    env.reset(seed=3)
    assert planted(env) == made
    with pytest.raises(BuggedResetError, match="instance 3"):
        env.reset(seed=7)


def test_bugs_planted_without_their_instance_refuse_any_reset():
    env = _plain(PAPER, 2)
    bugs.plant(env, ["wall_gap"], 2, PAPER)
    made = planted(env)
    for reset in ({}, {"seed": 2}):
        with pytest.raises(BuggedResetError, match=r"instance=\.\.\..*make_env"):
            env.reset(**reset)
    assert planted(env) == made
    again = _plain(PAPER, 2)
    bugs.plant(again, ["wall_gap"], 2, PAPER, instance=2)
    assert planted(again) == made
    again.reset()
    assert planted(again) == made


def test_without_bugs_the_env_resets_as_minigrid_does():
    cfg = {**config(PAPER, "wall_gap", 3), "bug": {"name": "none", "kinds": []}}
    env = bugs.make_env(cfg)
    assert type(env.unwrapped).__name__ == "DualHallwayEnv"
    env.reset(seed=4)  # any instance: it is the plain game
    assert planted(env) == planted(_plain(PAPER, 4))


def test_the_simulators_reset_rebuilds_the_bugged_instance():
    """`Simulator.reset` resets its env: on a bugged env, the bugged instance, crash included."""
    env = bugs.make_env(config(PAPER, "all", 6))
    sim = Simulator(env)
    start = sim.snapshot()
    crash = env.unwrapped.crash_at
    _wander(env, np.random.default_rng(0))
    assert sim.reset() == start
    assert sim.reset(seed=6) == start
    x, y, d = crash
    sim.restore((x, y, d, start[3]))
    front = env.unwrapped.grid.get(*env.unwrapped.front_pos)
    if not (front and front.can_pickup()):
        with pytest.raises(GameCrash):
            sim.step(PICKUP)
