"""carrt.sim.Simulator: same transitions as minigrid's step, faithful snapshot/restore, canonical
snapshots, first-person views and argument errors."""

from __future__ import annotations

import functools
import random
from collections import deque

import gymnasium as gym
import numpy as np
import pytest
from helpers import ALL_ACTIONS, TinyEnv, explorer_actions, full_state
from hypothesis import given, settings
from hypothesis import strategies as st
from minigrid.core.world_object import Ball, Box, Door, Goal, Key, Lava
from minigrid.minigrid_env import MiniGridEnv

import carrt.sim
from carrt.envs import PAPER_ENVS, DualHallwayEnv, MultiLockDoor
from carrt.sim import Simulator
from carrt.state import (
    DONE,
    DROP,
    FORWARD,
    LEFT,
    LOC_CARRIED,
    LOC_GRID,
    PICKUP,
    RIGHT,
    TOGGLE,
    location,
    position,
)

STOCK_IDS = [
    "MiniGrid-DoorKey-16x16-v0",
    "MiniGrid-KeyCorridorS6R3-v0",
    "MiniGrid-MultiRoom-N6-v0",
    "MiniGrid-ObstructedMaze-1Dlhb-v0",  # boxes hiding keys, balls in the way
    "MiniGrid-LavaGapS5-v0",
]
ALL_IDS = STOCK_IDS + list(PAPER_ENVS)


def agent(env) -> tuple:
    return (int(env.agent_pos[0]), int(env.agent_pos[1])), int(env.agent_dir)


# -- equivalence with minigrid's own step ---------------------------------------------------------


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_step_matches_minigrid(env_id):
    changes = 0
    for seed in (0, 1):
        real = gym.make(env_id).unwrapped
        real.reset(seed=seed)
        other = gym.make(env_id).unwrapped
        other.reset(seed=seed)
        sim = Simulator(other)
        # envs that override step may end episodes the Simulator does not model (documented)
        same_end = type(real).step is MiniGridEnv.step or env_id in PAPER_ENVS
        rng = np.random.default_rng(seed)
        previous = real.grid.encode()
        for t, action in enumerate(explorer_actions(rng, real, 300)):
            _, _, terminated, _, _ = real.step(action)
            ended = sim.step(action)
            assert agent(other) == agent(real), (t, action)
            assert (other.carrying is None) == (real.carrying is None)
            if real.carrying is not None:
                assert other.carrying.encode() == real.carrying.encode()
            grid = real.grid.encode()
            assert np.array_equal(other.grid.encode(), grid), (t, action)
            assert full_state(other) == full_state(real)  # box contents too
            if same_end:
                assert ended == terminated, (t, action)
            changes += not np.array_equal(grid, previous) or real.carrying is not None
            previous = grid
    # the random walk did move or open things, so the comparison above covered them
    assert changes > 0 or sim.mutable_objects == 0


def test_terminated_flag_on_lava_and_goal():
    # LavaGap: the Simulator reports the end of the game where minigrid does
    ends = 0
    for seed in range(10):
        real = gym.make("MiniGrid-LavaGapS5-v0").unwrapped
        real.reset(seed=seed)
        other = gym.make("MiniGrid-LavaGapS5-v0").unwrapped
        other.reset(seed=seed)
        sim = Simulator(other)
        for action in explorer_actions(np.random.default_rng(seed), real, 60):
            _, _, terminated, _, _ = real.step(action)
            assert sim.step(action) == terminated
            ends += terminated
    assert ends > 0

    # and by hand: lava ahead, goal ahead, a wall ahead
    for obj, expected in ((Lava(), True), (Goal(), True), (None, False)):

        def build(env, grid, obj=obj):
            grid.set(3, 2, obj)
            env.agent_pos, env.agent_dir = (2, 2), 0

        env = TinyEnv(build)
        env.reset(seed=0)
        assert Simulator(env).step(FORWARD) is expected
        assert agent(env)[0] == (3, 2)  # as in minigrid, the agent does step onto it


# -- snapshot / restore ---------------------------------------------------------------------------

SNAPSHOT_IDS = [
    "MiniGrid-DoorKey-8x8-v0",
    "MiniGrid-KeyCorridorS3R2-v0",
    "MiniGrid-ObstructedMaze-1Dlhb-v0",
    "MiniGrid-LavaGapS5-v0",
    *PAPER_ENVS,
]


@functools.cache
def env_for(env_id: str):
    return gym.make(env_id).unwrapped


def is_plain_state(state) -> bool:
    """Immutable and hashable all the way down: nested tuples of ints."""
    if isinstance(state, tuple):
        return all(is_plain_state(v) for v in state)
    return type(state) is int


@pytest.mark.parametrize("env_id", SNAPSHOT_IDS)
@settings(max_examples=60, deadline=None)
@given(
    actions=st.lists(st.integers(0, 6), max_size=200),
    seed=st.integers(0, 5),
    shuffle=st.randoms(use_true_random=False),
)
def test_snapshot_restore_roundtrip(env_id, actions, seed, shuffle):
    env = env_for(env_id)
    env.reset(seed=seed)
    sim = Simulator(env)
    records = [(sim.snapshot(), full_state(env))]
    for action in actions:
        sim.step(action)
        records.append((sim.snapshot(), full_state(env)))
    for snap, _ in records:
        assert is_plain_state(snap)
        hash(snap)
        x, y, d, objs = snap
        assert (x, y) == position(snap) and d in range(4)

    # restore in random order: the env shows exactly the recorded state
    order = list(range(len(records)))
    shuffle.shuffle(order)
    for i in order:
        snap, state = records[i]
        sim.restore(snap)
        assert full_state(env) == state, i
        assert sim.snapshot() == snap

    # from a restored state the Simulator continues as before, and so does minigrid's real
    # step: on a second env of the same instance (snapshots are states of the instance), with a
    # fresh Simulator each time, since a real step changes the env behind the Simulator's back
    other = gym.make(env_id).unwrapped
    for i in order[:8]:
        if i == len(actions):
            continue
        sim.restore(records[i][0])
        sim.step(actions[i])
        assert sim.snapshot() == records[i + 1][0]
        other.reset(seed=seed)
        Simulator(other).restore(records[i][0])
        assert full_state(other) == records[i][1]
        other.step(actions[i])
        assert full_state(other) == records[i + 1][1]


@pytest.mark.parametrize("kept", [None, 2])
def test_restore_along_the_cascade(kept, monkeypatch):
    # uniform random actions rarely touch objects in the paper's maps: walk the cascade of
    # CascadingLockDoor with a heavy-handed explorer and restore every state in random order,
    # twice (the second time by the transitions the first kept), and with room for two
    # transitions only (the Simulator forgets them as it goes)
    if kept is not None:
        monkeypatch.setattr(carrt.sim, "PLANS_KEPT", kept)
    env = env_for("CARRT/CascadingLockDoor-v0")
    for seed in range(3):
        env.reset(seed=seed)
        sim = Simulator(env)
        records = [(sim.snapshot(), full_state(env))]
        for action in explorer_actions(np.random.default_rng(seed), env, 3000):
            sim.step(action)
            records.append((sim.snapshot(), full_state(env)))
        assert len({r[1][4] for r in records}) > 3  # several object configurations visited
        rng = random.Random(seed)
        order = rng.sample(records, len(records))
        for snap, state in order + order:
            sim.restore(snap)
            assert full_state(env) == state
            assert sim.snapshot() == snap
        assert len(sim._plans) <= (kept or carrt.sim.PLANS_KEPT)


# -- equal states <=> equal snapshots -------------------------------------------------------------


def test_turning_back_gives_the_same_snapshot():
    env = env_for("CARRT/DualHallway-v0")
    env.reset(seed=0)
    sim = Simulator(env)
    start = sim.snapshot()
    sim.step(LEFT)
    assert sim.snapshot() != start
    sim.step(RIGHT)
    assert sim.snapshot() == start
    for _ in range(4):
        sim.step(RIGHT)
    assert sim.snapshot() == start
    sim.step(DONE)
    assert sim.snapshot() == start


@pytest.mark.parametrize("kind", [Key, Ball])
def test_swapping_identical_objects_gives_the_same_snapshot(kind):
    a, b = kind("blue"), kind("blue")

    def build(env, grid):
        grid.set(3, 2, a)  # right of the agent
        grid.set(1, 2, b)  # left of the agent
        env.agent_pos, env.agent_dir = (2, 2), 0

    env = TinyEnv(build)
    env.reset(seed=0)
    sim = Simulator(env)
    start, start_state = sim.snapshot(), full_state(env)
    # the agent ends where it started, facing right, with a and b swapped
    script = [PICKUP, RIGHT, DROP]  # a -> below the agent
    script += [RIGHT, PICKUP, LEFT, LEFT, DROP]  # b -> right
    script += [RIGHT, PICKUP, RIGHT, DROP, LEFT, LEFT]  # a -> left
    snaps = []
    for action in script:
        sim.step(action)
        snaps.append(sim.snapshot())
    assert env.grid.get(3, 2) is b and env.grid.get(1, 2) is a  # really swapped
    assert full_state(env) == start_state
    assert sim.snapshot() == start
    assert len(set(snaps[:-1])) == len(script) - 1  # all the states on the way differ
    # and restoring the start again keeps the env consistent
    sim.restore(snaps[5])
    sim.restore(start)
    assert full_state(env) == start_state


def build_door_key(env, grid):
    grid.vert_wall(3, 0)
    grid.set(3, 2, Door("yellow", is_locked=True))
    grid.set(1, 1, Key("yellow"))
    grid.set(4, 3, Ball("red"))
    env.agent_pos, env.agent_dir = (1, 3), 0


def build_two_keys(env, grid):
    grid.set(1, 1, Key("red"))
    grid.set(3, 3, Key("red"))
    grid.set(3, 1, Key("blue"))
    env.agent_pos, env.agent_dir = (2, 2), 0


def build_multilock(env, grid):
    grid.horz_wall(0, 3)
    grid.set(2, 3, MultiLockDoor("red", ["red", "green"]))
    grid.set(1, 1, Key("red"))
    grid.set(3, 1, Key("green"))
    env.agent_pos, env.agent_dir = (2, 2), 0


def build_box(env, grid):
    box = Box("green")
    box.contains = Key("red")
    grid.set(3, 1, box)
    grid.set(1, 3, Box("purple"))  # an empty box: opening it removes it
    env.agent_pos, env.agent_dir = (2, 2), 0


@pytest.mark.parametrize(
    "build, size",
    [
        (build_door_key, (6, 5)),
        (build_two_keys, (5, 5)),
        (build_multilock, (5, 6)),
        (build_box, (5, 5)),
    ],
)
def test_snapshots_identify_states_exactly(build, size):
    """Exhaustive search of a tiny world: snapshot -> state and state -> snapshot are both
    functions (equal snapshots <=> equal observable states), whatever was restored before."""
    env = TinyEnv(build, *size)
    env.reset(seed=0)
    sim = Simulator(env)
    start = sim.snapshot()
    state_of = {start: full_state(env)}
    snap_of = {full_state(env): start}
    queue = deque([start])
    rng = random.Random(0)
    while queue:
        snap = queue.popleft()
        # restore from an unrelated state first, so that restore has real work to do
        sim.restore(rng.choice(list(state_of)))
        sim.restore(snap)
        assert full_state(env) == state_of[snap] and sim.snapshot() == snap
        for action in ALL_ACTIONS:
            sim.restore(snap)
            sim.step(action)
            child, state = sim.snapshot(), full_state(env)
            if child not in state_of:
                queue.append(child)
            assert state_of.setdefault(child, state) == state
            assert snap_of.setdefault(state, child) == child
    assert len(state_of) == len(snap_of) > 50


def two_identical_boxes(env, grid):
    for x in (1, 3):  # two red boxes, each hiding a blue key: four interchangeable-looking objects
        box = Box("red")
        box.contains = Key("blue")
        grid.set(x, 1, box)
    env.agent_pos, env.agent_dir = (2, 2), 0


def test_identical_boxes_with_identical_contents():
    # Regression: canonicalization once swapped the keys' roles regardless of which box hid
    # which, so a box could "hide" the carried key. It showed or not by id() order (the sort's
    # tie-break), in ~40% of fresh envs, hence the many tries.
    for _ in range(20):
        env = TinyEnv(two_identical_boxes)
        env.reset(seed=0)
        sim = Simulator(env)
        start = sim.snapshot()
        for action in (FORWARD, LEFT, TOGGLE, PICKUP, LEFT, FORWARD, FORWARD, RIGHT):
            sim.step(action)  # open the right box, take its key, stand facing the left box
        carrying_facing_box = sim.snapshot()
        sim.restore(start)
        for action in (LEFT, FORWARD, LEFT, TOGGLE, LEFT, LEFT, TOGGLE):
            sim.step(action)  # open both boxes
        sim.restore(carrying_facing_box)
        sim.step(TOGGLE)  # open the left box
        assert env.carrying is not None and env.grid.get(1, 1) is not None
        assert env.carrying is not env.grid.get(1, 1), "one key in hand and on the floor"
        assert sim.snapshot()[3].count(1 << 8 | 0) == 1, "the snapshot lost the carried key"


# -- first-person view ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "env_id", ["CARRT/DualHallway-v0", "CARRT/CascadingLockDoor-v0", "MiniGrid-DoorKey-8x8-v0"]
)
def test_first_person_view(env_id):
    env = env_for(env_id)
    env.reset(seed=0)
    sim = Simulator(env)
    start = sim.snapshot()
    view = sim.first_person_view()
    assert view.shape == (56, 56, 3) and view.dtype == np.uint8
    assert np.array_equal(view, env.get_pov_render(8))
    views = {start: view}
    for action in explorer_actions(np.random.default_rng(0), env, 40):
        sim.step(action)
        views.setdefault(sim.snapshot(), sim.first_person_view())
    assert len(views) > 5
    # the same state always looks the same, whatever was shown in between
    for snap, expected in reversed(list(views.items())):
        assert np.array_equal(sim.view(snap), expected)
        assert sim.snapshot() == snap
    # turning changes what the agent sees
    sim.restore(start)
    sim.step(LEFT)
    assert not np.array_equal(sim.first_person_view(), view)
    sim.restore(start)
    assert np.array_equal(sim.first_person_view(), view)


def test_first_person_view_shows_door_state():
    env = TinyEnv(build_door_key, 6, 5)
    env.reset(seed=0)
    sim = Simulator(env)
    closed = sim.first_person_view()
    # what the agent looks at, seen with the door open: the door's code at (3, 2), state 0
    x, y, d, objs = sim.snapshot()
    door = 2 + 2 * env.width + 3
    opened_objs = tuple(c & ~0xFF if c >> 8 == door else c for c in objs)
    assert opened_objs != objs
    sim.restore((x, y, d, opened_objs))
    opened = sim.first_person_view()
    assert not np.array_equal(closed, opened)
    assert np.array_equal(opened, env.get_pov_render(8))


# -- errors ---------------------------------------------------------------------------------------


def test_simulator_needs_a_reset_minigrid_env():
    with pytest.raises(ValueError, match="reset"):
        Simulator(gym.make("MiniGrid-DoorKey-5x5-v0"))
    with pytest.raises(ValueError, match="reset"):
        Simulator(DualHallwayEnv())
    with pytest.raises(TypeError, match="MiniGridEnv"):
        Simulator(gym.make("CartPole-v1"))


@pytest.mark.parametrize("action", [7, -1, 100])
def test_unknown_action(action):
    env = env_for("CARRT/DualHallway-v0")
    env.reset(seed=0)
    sim = Simulator(env)
    before = sim.snapshot()
    with pytest.raises(ValueError, match="action"):
        sim.step(action)
    assert sim.snapshot() == before


def test_numpy_actions_and_wrapped_envs():
    # planners sample actions with numpy; gym.make returns a wrapped env
    wrapped = gym.make("MiniGrid-DoorKey-8x8-v0")
    wrapped.reset(seed=3)
    a = Simulator(wrapped)
    plain = gym.make("MiniGrid-DoorKey-8x8-v0").unwrapped
    plain.reset(seed=3)
    b = Simulator(plain)
    assert a.env is wrapped.unwrapped
    for action in explorer_actions(np.random.default_rng(3), plain, 200):
        a.step(np.int64(action))
        b.step(action)
        assert a.snapshot() == b.snapshot()


def test_simulator_reset_rescans():
    env = gym.make("CARRT/CascadingLockDoor-v0").unwrapped
    env.reset(seed=0)
    sim = Simulator(env)
    for action in explorer_actions(np.random.default_rng(0), env, 100):
        sim.step(action)
    state = sim.reset(seed=5)
    fresh = gym.make("CARRT/CascadingLockDoor-v0").unwrapped
    fresh.reset(seed=5)
    assert state == sim.snapshot() == Simulator(fresh).snapshot()
    assert full_state(env) == full_state(fresh)


@pytest.mark.parametrize(
    "env_id", ["MiniGrid-ObstructedMaze-1Dlhb-v0", "CARRT/CascadingLockDoor-v0"]
)
def test_read_only_views_follow_the_state(env_id):
    """`agent`, `codes`, `cells`, `objects` and `slot` are what the state says, after any step or
    restore: each object's code holds where it lies (carrt.state's layout)."""
    sim = Simulator.make(env_id, 0)
    rng = random.Random(0)
    states = [sim.snapshot()]
    for _ in range(300):
        sim.restore(rng.choice(states))
        sim.step(rng.choice(ALL_ACTIONS))
        states.append(sim.snapshot())
        x, y, d, codes = states[-1]
        assert sim.agent == (x, y, d) and sim.codes == codes
        assert len(sim.objects) == len(codes) == sim.mutable_objects
        for slot, (obj, code) in enumerate(zip(sim.objects, codes, strict=True)):
            assert sim.slot(obj) == slot
            where = location(code)
            if where >= LOC_GRID:
                assert sim.cells[where - LOC_GRID] is obj
            elif where == LOC_CARRIED:
                assert sim.env.carrying is obj
        static = [c for c in sim.cells if c is not None and c not in sim.objects]
        assert static and all(sim.slot(c) is None for c in static)


@pytest.mark.parametrize(
    "env_id, kwargs, named",
    [
        ("MiniGrid-Nope-v0", {}, "env id 'MiniGrid-Nope-v0' is not a registered env"),
        ("CartPole-v1", {}, "needs a minigrid MiniGridEnv, got CartPoleEnv"),
        ("MiniGrid-Empty-5x5-v0", {"size": 2}, "{'size': 2}: `assert width >= 3` failed"),
        ("CARRT/DualHallway-v0", {"n_distractors": -1}, "n_distractors=-1 is out of range"),
    ],
    ids=["unknown-id", "not-minigrid", "minigrid-assertion", "out-of-range"],
)
def test_make_names_bad_input(env_id, kwargs, named):
    """Bad input from the env layer is one ValueError naming it (the runner prints it in a line)."""
    with pytest.raises(ValueError) as info:
        Simulator.make(env_id, 0, **kwargs)
    assert named in str(info.value) and info.value.__suppress_context__
