"""carrt.reach: the quotient search finds exactly the positions a full brute-force search finds,
returns sane positions, leaves the env alone and caches per instance."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from helpers import TinyEnv, explorer_actions, full_state
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from minigrid.core.world_object import Ball, Box, Door, Key, Lava, Wall

from carrt.envs import PAPER_ENVS, CascadingLockDoorEnv, DualHallwayEnv
from carrt.reach import instance_key, reachable_positions, reachable_positions_bruteforce
from carrt.sim import Simulator
from carrt.state import PICKUP


def stock(env_id):
    return lambda: gym.make(env_id).unwrapped


# (name, env factory, seeds, brute-force state limit)
CASES = [
    ("DualHallway-short", lambda: DualHallwayEnv(hallway_length=3), range(4), None),
    (
        "Distractors-short",
        lambda: DualHallwayEnv(hallway_length=4, n_distractors=3),
        range(3),
        None,
    ),
    (
        "Obstacles-short",
        lambda: DualHallwayEnv(hallway_length=4, n_distractors=2, n_obstacles=4),
        range(6),
        None,
    ),
    (
        "Sideways-obstacles",
        lambda: DualHallwayEnv(hallway_length=3, sideways=True, width=7, n_obstacles=3),
        range(4),
        None,
    ),
    ("CLD-2x3", lambda: CascadingLockDoorEnv(num_rooms=2, room_size=3), range(2), None),
    ("DoorKey-5x5", stock("MiniGrid-DoorKey-5x5-v0"), range(5), None),
    ("DoorKey-8x8", stock("MiniGrid-DoorKey-8x8-v0"), range(3), None),
    ("DoorKey-16x16", stock("MiniGrid-DoorKey-16x16-v0"), range(1), None),
    ("KeyCorridorS3R1", stock("MiniGrid-KeyCorridorS3R1-v0"), range(5), None),
    ("KeyCorridorS3R2", stock("MiniGrid-KeyCorridorS3R2-v0"), range(3), 500_000),
    ("UnlockPickup", stock("MiniGrid-UnlockPickup-v0"), range(1), 500_000),
    ("MultiRoom-N6", stock("MiniGrid-MultiRoom-N6-v0"), range(3), None),
    ("LavaGapS5", stock("MiniGrid-LavaGapS5-v0"), range(5), None),
    ("ObstructedMaze-1Dl", stock("MiniGrid-ObstructedMaze-1Dl-v0"), range(1), 500_000),
    pytest.param(
        "ObstructedMaze-1Dlh",  # the door's key hidden in a box, nothing else to carry
        stock("MiniGrid-ObstructedMaze-1Dlh-v0"),
        range(1),
        500_000,
        id="ObstructedMaze-1Dlh",
    ),
]


@pytest.mark.parametrize(
    "name, factory, seeds, max_states", CASES, ids=[getattr(c, "id", None) or c[0] for c in CASES]
)
def test_quotient_equals_bruteforce(name, factory, seeds, max_states):
    env = factory()
    for seed in seeds:
        env.reset(seed=seed)
        try:
            expected = reachable_positions_bruteforce(env, max_states=max_states)
        except RuntimeError:
            pytest.skip(f"{name} seed {seed}: brute force needs more than {max_states} states")
        assert reachable_positions(env) == expected, f"{name} seed {seed}"


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(2))
def test_quotient_equals_bruteforce_three_rooms(seed):
    # three keys in tiny rooms: ~15 s of brute force per instance
    env = CascadingLockDoorEnv(num_rooms=3, room_size=2)
    env.reset(seed=seed)
    assert reachable_positions(env) == reachable_positions_bruteforce(env)


def test_quotient_handles_boxes_and_lava():
    # a key hidden in a box opens the door; lava ends the game where it is stepped on
    def build(env, grid):
        grid.vert_wall(4, 0)
        grid.set(4, 2, Door("yellow", is_locked=True))
        box = Box("green")
        box.contains = Key("yellow")
        grid.set(1, 1, box)
        grid.set(2, 3, Lava())
        grid.set(5, 3, Lava())
        grid.set(6, 3, Ball("red"))
        env.agent_pos, env.agent_dir = (3, 1), 2

    env = TinyEnv(build, 8, 5)
    env.reset(seed=0)
    positions = reachable_positions(env)
    assert positions == reachable_positions_bruteforce(env)
    assert (4, 2) in positions and (5, 3) in positions and (6, 1) in positions
    assert (1, 1) in positions  # the box's cell, once it is opened and the key taken


def test_quotient_handles_lava_and_boxes_with_full_hands():
    # the same map with a ball to carry on the start side: the box is opened with full hands too
    def build(env, grid):
        grid.vert_wall(4, 0)
        grid.set(4, 2, Door("yellow", is_locked=True))
        box = Box("green")
        box.contains = Key("yellow")
        grid.set(1, 1, box)
        grid.set(2, 3, Lava())
        grid.set(3, 3, Ball("red"))
        grid.set(5, 3, Lava())
        env.agent_pos, env.agent_dir = (3, 1), 2

    env = TinyEnv(build, 8, 5)
    env.reset(seed=0)
    positions = reachable_positions(env)
    assert positions == reachable_positions_bruteforce(env)
    assert (5, 3) in positions and (6, 1) in positions and (2, 3) in positions


# -- sanity of the positions ----------------------------------------------------------------------


@pytest.mark.parametrize("env_id", list(PAPER_ENVS))
def test_positions_inside_the_grid_and_never_walls(env_id):
    env = gym.make(env_id).unwrapped
    for seed in range(5):
        env.reset(seed=seed)
        positions = reachable_positions(env)
        assert (int(env.agent_pos[0]), int(env.agent_pos[1])) in positions
        for x, y in positions:
            assert type(x) is int and type(y) is int
            assert 0 <= x < env.width and 0 <= y < env.height
            assert not isinstance(env.grid.get(x, y), Wall), (x, y)
            on_border = x in (0, env.width - 1) or y in (0, env.height - 1)
            assert not on_border or isinstance(env.grid.get(x, y), Door)  # the final door
        # DualHallway's doors all lie on reachable cells (the final door included)
        doors = [
            (i % env.width, i // env.width)
            for i, o in enumerate(env.grid.grid)
            if isinstance(o, Door)
        ]
        if "Obstacles" not in env_id:
            assert set(doors) <= positions


def test_stock_positions_inside_the_grid():
    env = gym.make("MiniGrid-MultiRoom-N6-v0").unwrapped
    env.reset(seed=0)
    for x, y in reachable_positions(env):
        assert 0 <= x < env.width and 0 <= y < env.height
        assert not isinstance(env.grid.get(x, y), Wall)


# -- the env is left alone; the cache -------------------------------------------------------------


@pytest.mark.parametrize(
    "env_id",
    ["CARRT/CascadingLockDoor-v0", "CARRT/DualHallwayObstacles-v0", "MiniGrid-DoorKey-8x8-v0"],
)
def test_env_left_as_it_was(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=11)
    sim = Simulator(env)
    # a state away from the reset one: the agent has done things
    for action in explorer_actions(np.random.default_rng(0), env, 400):
        sim.step(action)
    before, state = sim.snapshot(), full_state(env)
    # (the brute force is only affordable on the small map)
    fns = [reachable_positions] + [reachable_positions_bruteforce] * env_id.startswith("MiniGrid")
    for fn in fns:
        positions = fn(env)
        assert sim.snapshot() == before and full_state(env) == state, fn.__name__
        assert Simulator(env).snapshot() == before
        assert (int(env.agent_pos[0]), int(env.agent_pos[1])) in positions


def test_result_is_cached_per_instance():
    env = gym.make("CARRT/CascadingLockDoor-v0").unwrapped
    env.reset(seed=2)
    first = reachable_positions(env)
    assert isinstance(first, frozenset)
    assert reachable_positions(env) is first
    # a second env object on the same instance hits the same entry
    twin = gym.make("CARRT/CascadingLockDoor-v0").unwrapped
    twin.reset(seed=2)
    assert instance_key(twin) == instance_key(env)
    assert reachable_positions(twin) is first
    # another instance, or the same instance in another state, is a different entry
    env.reset(seed=3)
    assert instance_key(env) != instance_key(twin)
    other = reachable_positions(env)
    assert other is not first and len(other) == len(first) == 74
    sim = Simulator(twin)
    sim.step(0)  # turning changes the key (the agent's direction is part of it) ...
    assert instance_key(twin) != instance_key(env)
    assert reachable_positions(twin) == first  # ... not the answer


def test_reach_counts_what_the_agent_carries():
    # the start state matters: a carried key opens the door without a key on the map
    def build(env, grid):
        grid.vert_wall(3, 0)
        grid.set(3, 2, Door("red", is_locked=True))
        env.agent_pos, env.agent_dir = (1, 2), 0

    env = TinyEnv(build, 8, 5)
    env.reset(seed=0)
    locked_in = reachable_positions(env)
    assert len(locked_in) == 6
    env.carrying = Key("red")
    with_key = reachable_positions(env)
    assert with_key == reachable_positions_bruteforce(env)
    assert len(with_key) == 6 + 1 + 9  # left room, door, right room


def three_red_keys(env, grid):
    for x, y in ((1, 1), (3, 3), (4, 4)):
        grid.set(x, y, Key("red"))
    env.agent_pos, env.agent_dir = (3, 2), 3


def two_red_keys(env, grid):
    for x, y in ((1, 1), (2, 1)):
        grid.set(x, y, Key("red"))
    env.agent_pos, env.agent_dir = (3, 2), 3


@pytest.mark.parametrize(
    "build, fn",
    [
        (two_red_keys, reachable_positions),
        (three_red_keys, reachable_positions),
        pytest.param(three_red_keys, reachable_positions_bruteforce),
    ],
)
def test_existing_simulator_survives_reach(build, fn):
    # carrt.run builds the planner's Simulator, then asks for the ground truth on the same env;
    # with look-alike keys the search must not leave that Simulator tracking the wrong objects
    env = TinyEnv(build, 6, 6)
    env.reset(seed=0)
    planner_sim = Simulator(env)
    fn(env)
    ref = TinyEnv(build, 6, 6)
    ref.reset(seed=0)
    ref_sim = Simulator(ref)
    for action in explorer_actions(np.random.default_rng(0), ref, 300):
        planner_sim.step(action)
        ref_sim.step(action)
        assert full_state(env) == full_state(ref)
        assert planner_sim.snapshot() == ref_sim.snapshot()


# -- random small instances -----------------------------------------------------------------------


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    hallway_length=st.integers(1, 6),
    room_depth=st.integers(1, 4),
    distractors=st.integers(0, 6),
    obstacles=st.integers(0, 6),
    sideways=st.booleans(),
    seed=st.integers(0, 10_000),
)
def test_random_small_dual_hallways(
    hallway_length, room_depth, distractors, obstacles, sideways, seed
):
    # the sideways map of the paper is 7 wide; distractors need an even width
    width = 8 if distractors or not sideways else 7
    env = DualHallwayEnv(
        hallway_length=hallway_length,
        room_depth=room_depth,
        width=width,
        sideways=sideways,
        n_distractors=min(distractors, hallway_length),
        n_obstacles=obstacles,
    )
    env.reset(seed=seed)
    try:
        expected = reachable_positions_bruteforce(env, max_states=100_000)
    except RuntimeError:
        assume(False)  # too big for the brute force: draw another
    assert reachable_positions(env) == expected


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000), pickup_first=st.booleans())
def test_random_small_cascades(seed, pickup_first):
    env = CascadingLockDoorEnv(num_rooms=2, room_size=2)
    env.reset(seed=seed)
    if pickup_first:  # start from a state with a key in hand, when the key is right there
        Simulator(env).step(PICKUP)
    assert reachable_positions(env) == reachable_positions_bruteforce(env)
