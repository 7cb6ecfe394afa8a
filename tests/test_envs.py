"""The paper's environments and objects: counts, geometry, determinism, object semantics,
gymnasium conformance and parameter validation."""

from __future__ import annotations

import itertools
import math
import subprocess
import sys
import types
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from helpers import WALK, TinyEnv, bfs, front, full_state, walk_to_face
from minigrid.core.constants import COLOR_NAMES, COLOR_TO_IDX, OBJECT_TO_IDX, STATE_TO_IDX
from minigrid.core.grid import Grid
from minigrid.core.world_object import Ball, Door, Key, Wall, WorldObj
from minigrid.minigrid_env import MiniGridEnv

import carrt.envs
from carrt.envs import PAPER_ENVS, CascadingLockDoorEnv, DualHallwayEnv, HeavyBall, MultiLockDoor
from carrt.objects import (
    CARRT_OBJECT_TO_IDX,
    BoundedGrid,
    decode_full,
    draw_tile,
    encode_full,
    encode_grid_full,
)
from carrt.reach import reachable_positions, reachable_positions_bruteforce
from carrt.sim import Simulator
from carrt.state import DONE, DROP, FORWARD, LEFT, PICKUP, RIGHT, TOGGLE

SEEDS = range(20)


def make(env_id: str, **kwargs):
    return gym.make(env_id, **kwargs).unwrapped


def objects(env, kind: str | type) -> list[tuple[int, int, WorldObj]]:
    """(x, y, obj) of every object on the grid of minigrid type `kind` (a name), or of exactly
    the class `kind`."""
    w = env.grid.width

    def match(o) -> bool:
        return o.type == kind if isinstance(kind, str) else type(o) is kind

    return [(i % w, i // w, o) for i, o in enumerate(env.grid.grid) if o is not None and match(o)]


# -- reachable counts (the paper's numbers) -------------------------------------------------------


@pytest.mark.parametrize(
    "env_id, count, size",
    [
        ("CARRT/DualHallway-v0", 213, (8, 50)),
        ("CARRT/SidewaysDualHallway-v0", 201, (50, 7)),
        ("CARRT/DualHallwayDistractors-v0", 218, (8, 50)),
        ("CARRT/CascadingLockDoor-v0", 74, (8, 15)),
        ("CARRT/CascadingLockDoor-3-v0", 111, (8, 22)),
        ("CARRT/CascadingLockDoor-4-v0", 148, (8, 29)),
    ],
)
def test_reachable_count_is_the_papers_on_every_instance(env_id, count, size):
    env = make(env_id)
    for seed in SEEDS:
        env.reset(seed=seed)
        assert (env.width, env.height) == size
        assert len(reachable_positions(env)) == count, f"{env_id} seed {seed}"


def test_cascading_lock_door_first_locked_door_is_37th():
    # 36 cells of the first room, then the first door; the rest lies behind it.
    env = make("CARRT/CascadingLockDoor-v0")
    for seed in range(5):
        env.reset(seed=seed)
        positions = reachable_positions(env)
        door0 = tuple(int(v) for v in env.doors[0].cur_pos)
        first_room = {p for p in positions if p[1] < door0[1]}
        assert len(first_room) == 36
        assert door0 in positions


def test_obstacles_count_varies_by_instance():
    env = make("CARRT/DualHallwayObstacles-v0")
    counts = []
    for seed in SEEDS:
        env.reset(seed=seed)
        counts.append(len(reachable_positions(env)))
    # obstacles only ever take cells away from the distractors map
    assert all(0 < c <= 218 for c in counts)
    assert len(set(counts)) > 1, counts


@pytest.mark.parametrize(
    "kwargs, seeds",
    [
        ({"hallway_length": 6, "n_distractors": 3, "n_obstacles": 5}, range(8)),
        ({"hallway_length": 6, "sideways": True, "width": 7, "n_obstacles": 5}, range(8)),
        ({"hallway_length": 4, "n_obstacles": 8}, range(4)),
    ],
)
def test_obstacles_count_equals_bruteforce_small(kwargs, seeds):
    env = DualHallwayEnv(**kwargs)
    counts = set()
    for seed in seeds:
        env.reset(seed=seed)
        quotient = reachable_positions(env)
        assert quotient == reachable_positions_bruteforce(env, max_states=300_000), seed
        counts.add(len(quotient))
    assert len(counts) > 1  # the obstacles really cut cells off on some instances


@pytest.mark.slow
@pytest.mark.parametrize("seed", [7, 15])  # 167 and 212 positions: obstacles that matter
def test_obstacles_count_equals_bruteforce_paper_size(seed):
    env = make("CARRT/DualHallwayObstacles-v0")
    env.reset(seed=seed)
    assert reachable_positions(env) == reachable_positions_bruteforce(env)


# -- determinism ----------------------------------------------------------------------------------


def instance(env) -> tuple:
    return (env.grid.encode().tobytes(), tuple(int(v) for v in env.agent_pos), int(env.agent_dir))


@pytest.mark.parametrize("env_id", list(PAPER_ENVS))
def test_reset_seed_is_deterministic(env_id):
    a, b = make(env_id), make(env_id)
    seen = set()
    for seed in SEEDS:
        a.reset(seed=seed)
        first = instance(a)
        a.reset(seed=seed + 1000)  # something else in between
        a.reset(seed=seed)
        b.reset(seed=seed)
        assert instance(a) == first == instance(b)
        seen.add(first)
    # different seeds give different instances (almost always)
    assert len(seen) >= len(SEEDS) - 2


# -- geometry -------------------------------------------------------------------------------------


def check_dual_hallway_core(env, doors):
    """The five hallway/final doors of the 8x50 map (`doors` holds exactly those)."""
    assert len(doors) == 5
    assert len({o.color for _, _, o in doors}) == 5
    assert all(type(o) is Door and not o.is_open and not o.is_locked for _, _, o in doors)
    by_row = {}
    for x, y, _ in doors:
        by_row.setdefault(y, []).append(x)
    assert sorted(by_row) == [7, 42, 49]
    for row in (7, 42):  # one door in each hallway: columns 1-2 and 5-6
        left, right = sorted(by_row[row])
        assert left in (1, 2) and right in (5, 6)
    assert 1 <= by_row[49][0] <= 6  # the final door, in the outer wall
    x, y = env.agent_pos
    assert 1 <= x <= 6 and 1 <= y <= 6 and env.agent_dir in range(4)
    # walls: the outer ring, rows 7 and 42, the double middle wall between them
    for x, y in itertools.product(range(8), range(50)):
        cell = env.grid.get(x, y)
        wall = x in (0, 7) or y in (0, 7, 42, 49) or (x in (3, 4) and 7 <= y <= 42)
        if wall:
            assert isinstance(cell, (Wall, Door)), (x, y)
        elif cell is not None:
            assert type(cell) in (Door, HeavyBall), (x, y, type(cell))


def test_dual_hallway_geometry():
    env = make("CARRT/DualHallway-v0")
    columns = set()
    for seed in SEEDS:
        env.reset(seed=seed)
        assert objects(env, HeavyBall) == [] and objects(env, "key") == []
        doors = objects(env, "door")
        check_dual_hallway_core(env, doors)
        columns.update((x, y) for x, y, _ in doors)
    # door columns are random: both columns of each hallway occur at the entry
    assert {(1, 7), (2, 7), (5, 7), (6, 7)} <= columns


def test_sideways_geometry():
    env = make("CARRT/SidewaysDualHallway-v0")
    for seed in SEEDS:
        env.reset(seed=seed)
        doors = objects(env, "door")
        assert len(doors) == 5 and len({o.color for _, _, o in doors}) == 5
        cols = {}
        for x, y, _ in doors:
            cols.setdefault(x, []).append(y)
        assert sorted(cols) == [7, 42, 49]
        for col in (7, 42):  # one door in each hallway: rows 1-2 and 4-5 (single middle wall row 3)
            top, bottom = sorted(cols[col])
            assert top in (1, 2) and bottom in (4, 5)
        assert all(isinstance(env.grid.get(x, 3), Wall) for x in range(7, 43))
        x, y = env.agent_pos
        assert 1 <= x <= 6 and 1 <= y <= 5


def test_distractors_geometry():
    env = make("CARRT/DualHallwayDistractors-v0")
    for seed in SEEDS:
        env.reset(seed=seed)
        doors = objects(env, "door")
        assert len(doors) == 10
        # the final door may lie in column 3 or 4 too: tell distractors by their row
        extra = [d for d in doors if d[1] not in (7, 42, 49)]
        core = [d for d in doors if d[1] in (7, 42, 49)]
        assert len(extra) == 5 and all(x in (3, 4) for x, _, _ in extra)
        check_dual_hallway_core(env, core)
        rows = [y for _, y, _ in extra]
        assert len(set(rows)) == 5 and all(8 <= y <= 41 for y in rows)


def test_obstacles_geometry():
    env = make("CARRT/DualHallwayObstacles-v0")
    for seed in SEEDS:
        env.reset(seed=seed)
        balls = objects(env, HeavyBall)
        assert len(balls) == 5 and len(objects(env, "ball")) == 5
        assert tuple(env.agent_pos) not in {(x, y) for x, y, _ in balls}
        assert len(objects(env, "door")) == 10


def test_cascading_lock_door_geometry():
    env = make("CARRT/CascadingLockDoor-v0")
    for seed in SEEDS:
        env.reset(seed=seed)
        doors = objects(env, MultiLockDoor)
        keys = objects(env, "key")
        assert [y for _, y, _ in doors] == [7, 14]
        (_, _, d0), (_, _, d1) = doors
        c0, c1 = d0.color, d1.color
        assert c0 != c1
        assert d0.locks == {c0} and d1.locks == {c0, c1}  # door i needs c_i ... c_0
        assert not d0.is_open and not d1.is_open and d0.is_locked
        key_rows = {o.color: y for _, y, o in keys}
        assert len(keys) == 2 and 1 <= key_rows[c0] <= 6 and 8 <= key_rows[c1] <= 13
        assert 1 <= env.agent_pos[1] <= 6 and env.carrying is None


# -- MultiLockDoor --------------------------------------------------------------------------------


def door_env(door: MultiLockDoor) -> TinyEnv:
    """Agent at (2, 2) facing up at `door` on (2, 1)."""

    def build(env, grid):
        grid.set(2, 1, door)
        env.agent_pos, env.agent_dir = (2, 2), 3

    env = TinyEnv(build)
    env.reset(seed=0)
    return env


def test_multilockdoor_locks_open_one_by_one():
    door = MultiLockDoor("red", locks=["red", "blue"])
    env = door_env(door)
    assert env.grid.get(2, 1) is door and door.is_locked and not door.is_open

    # no key, a wrong key: nothing happens
    env.step(TOGGLE)
    assert door.locks == {"red", "blue"} and not door.is_open
    env.carrying = Key("green")
    env.step(TOGGLE)
    assert door.locks == {"red", "blue"} and not door.is_open and env.carrying.color == "green"
    env.carrying = Ball("blue")  # the right colour, but not a key
    env.step(TOGGLE)
    assert door.locks == {"red", "blue"}

    # the blue key opens the blue lock and stays in hand; the door stays closed
    blue = Key("blue")
    env.carrying = blue
    env.step(TOGGLE)
    assert door.locks == {"red"} and door.is_locked and not door.is_open
    assert env.carrying is blue
    env.step(TOGGLE)  # that lock is already open: still nothing else
    assert door.locks == {"red"} and not door.is_open
    env.step(FORWARD)  # a locked door blocks
    assert tuple(env.agent_pos) == (2, 2)

    # the last lock: the door swings open
    env.carrying = Key("red")
    env.step(TOGGLE)
    assert door.locks == set() and not door.is_locked and door.is_open
    assert env.carrying.color == "red"

    # from now on an ordinary unlocked door, with or without a key
    env.carrying = None
    env.step(TOGGLE)
    assert not door.is_open and not door.is_locked
    env.step(FORWARD)
    assert tuple(env.agent_pos) == (2, 2)
    env.step(TOGGLE)
    assert door.is_open
    env.step(FORWARD)
    assert tuple(env.agent_pos) == (2, 1)


def test_multilockdoor_constructor_validates():
    with pytest.raises(ValueError, match="not minigrid colours"):
        MultiLockDoor("red", locks=["crimson"])
    with pytest.raises(ValueError):
        MultiLockDoor("red", locks=["red"], is_open=True)
    assert MultiLockDoor("red", locks=[]).is_locked is False


def test_minigrid_encodes_them_as_door_and_ball():
    # what minigrid's encoders (gen_obs, Grid.encode, every wrapper) see
    door, ball = OBJECT_TO_IDX["door"], OBJECT_TO_IDX["ball"]
    red = COLOR_TO_IDX["red"]
    assert MultiLockDoor("red", ["red", "blue"]).encode() == (door, red, STATE_TO_IDX["locked"])
    assert MultiLockDoor("red", ["blue"]).encode() == (door, red, STATE_TO_IDX["locked"])
    assert MultiLockDoor("red", []).encode() == (door, red, STATE_TO_IDX["closed"])
    assert MultiLockDoor("red", [], is_open=True).encode() == (door, red, STATE_TO_IDX["open"])
    # a ball that cannot be picked up: locked, where a stock ball is open
    assert HeavyBall("blue").encode() == (ball, COLOR_TO_IDX["blue"], STATE_TO_IDX["locked"])
    assert Ball("blue").encode() == (ball, COLOR_TO_IDX["blue"], STATE_TO_IDX["open"])
    assert MultiLockDoor("red").type == "door" and HeavyBall().type == "ball"


def test_full_encoding_has_its_own_indices():
    stock = set(OBJECT_TO_IDX.values())
    ours = {CARRT_OBJECT_TO_IDX["multilockdoor"], CARRT_OBJECT_TO_IDX["heavyball"]}
    assert len(ours) == 2 and not ours & stock
    assert {k: CARRT_OBJECT_TO_IDX[k] for k in OBJECT_TO_IDX} == OBJECT_TO_IDX
    assert "multilockdoor" not in OBJECT_TO_IDX and "heavyball" not in OBJECT_TO_IDX
    assert encode_full(MultiLockDoor("red", ["red"]))[0] == CARRT_OBJECT_TO_IDX["multilockdoor"]
    assert encode_full(HeavyBall())[0] == CARRT_OBJECT_TO_IDX["heavyball"]
    assert encode_full(Door("red", is_locked=True)) == Door("red", is_locked=True).encode()
    with pytest.raises(ValueError, match="unknown object index 99"):
        decode_full(99, 0, 0)


def door_variants() -> list[MultiLockDoor]:
    doors = [MultiLockDoor("red", locks) for locks in ([], ["red"], ["blue"], ["red", "blue"])]
    doors.append(MultiLockDoor("red", [], is_open=True))
    doors.append(MultiLockDoor("purple", COLOR_NAMES))  # every lock: the largest state code
    return doors


def toggle_outcomes(door: MultiLockDoor) -> list[tuple]:
    """How the door reacts to a sequence of toggles with every key colour (and none)."""
    out = []
    for carried in [None, *[Key(c) for c in COLOR_NAMES], None, None]:
        changed = door.toggle(types.SimpleNamespace(carrying=carried), (0, 0))
        out.append((changed, door.encode(), door.is_open, sorted(door.locks)))
    return out


@pytest.mark.parametrize("index", range(6))
def test_multilockdoor_decode_roundtrip(index):
    door = door_variants()[index]
    copy = decode_full(*encode_full(door))
    assert type(copy) is MultiLockDoor
    assert encode_full(copy) == encode_full(door) and copy.color == door.color
    assert copy.locks == door.locks and copy.is_open == door.is_open
    assert all(0 <= v <= 255 for v in encode_full(door))  # fits a uint8 encoding
    assert toggle_outcomes(copy) == toggle_outcomes(door)
    # minigrid's own decode reads it as the stock door it encodes as
    stock = WorldObj.decode(*door.encode())
    assert type(stock) is Door and stock.color == door.color
    assert (stock.is_open, stock.is_locked) == (door.is_open, door.is_locked)


def test_multilockdoor_grid_roundtrip():
    grid = Grid(6, 4)
    grid.wall_rect(0, 0, 6, 4)
    for x, door in zip(range(1, 5), door_variants()[1:5], strict=True):
        grid.set(x, 1, door)
    grid.set(1, 2, HeavyBall("blue"))
    # minigrid's encoding decodes to the stock objects it names, which encode the same, but
    # for the HeavyBall: minigrid has no ball that cannot be picked up
    encoded = grid.encode()
    decoded, _ = Grid.decode(encoded)
    assert type(decoded.get(1, 2)) is Ball and type(decoded.get(1, 1)) is Door
    again = decoded.encode()
    assert tuple(again[1, 2]) == Ball("blue").encode()
    again[1, 2] = encoded[1, 2]
    assert np.array_equal(again, encoded)
    # the full one keeps every lock
    full = encode_grid_full(grid)
    assert np.array_equal(
        full[:, :, 0] == CARRT_OBJECT_TO_IDX["multilockdoor"], encoded[:, :, 0] == 4
    )
    for x in range(1, 5):
        a, b = grid.get(x, 1), decode_full(*full[x, 1])
        assert type(b) is MultiLockDoor and b.locks == a.locks and b.is_open == a.is_open
    assert type(decode_full(*full[1, 2])) is HeavyBall
    assert decode_full(*full[2, 2]) is None  # an empty cell, as minigrid's decode gives it


@pytest.mark.parametrize("render", [draw_tile, BoundedGrid.render_tile])
def test_multilockdoor_renders_by_lock_set(render):
    tiles = [render(d, tile_size=32) for d in door_variants()]
    for a, b in itertools.combinations(range(len(tiles)), 2):
        assert not np.array_equal(tiles[a], tiles[b]), (a, b)
    # and differs from a stock locked door of its colour
    stock = render(Door("red", is_locked=True), tile_size=32)
    assert not any(np.array_equal(stock, t) for t in tiles[1:4])
    # an unlocked one looks like the stock door it encodes as
    assert np.array_equal(tiles[0], draw_tile(Door("red"), tile_size=32))
    assert np.array_equal(tiles[4], draw_tile(Door("red", is_open=True), tile_size=32))


def test_stock_tiles_are_minigrids():
    # draw_tile is minigrid's render_tile without its cache: the same pixels
    for obj in (None, Wall(), Key("red"), Ball("green"), Door("blue", is_locked=True)):
        for extra in ({}, {"highlight": True}, {"agent_dir": 3, "highlight": True}):
            assert np.array_equal(
                draw_tile(obj, tile_size=8, **extra), Grid.render_tile(obj, tile_size=8, **extra)
            )
            assert np.array_equal(
                BoundedGrid.render_tile(obj, tile_size=8, **extra),
                Grid.render_tile(obj, tile_size=8, **extra),
            )


def test_drawing_multilockdoors_leaves_minigrids_tile_cache_alone():
    # a locked MultiLockDoor encodes as minigrid's locked door of its colour: drawing one must
    # not leave its look in minigrid's cache, where a stock locked door would then find it
    env = make("CARRT/CascadingLockDoor-v0", render_mode="rgb_array")
    env.reset(seed=0)
    color = env.doors[1].color
    Grid.tile_cache.clear()
    env.get_frame(highlight=True, tile_size=16)
    env.get_frame(tile_size=16, agent_pov=True)
    Simulator(env).first_person_view(16)
    assert not any(key[:3] == Door(color, is_locked=True).encode() for key in Grid.tile_cache)
    stock = Grid.render_tile(Door(color, is_locked=True), tile_size=16)
    assert np.array_equal(stock, draw_tile(Door(color, is_locked=True), tile_size=16))


def test_env_frames_show_the_remaining_locks():
    env = make("CARRT/CascadingLockDoor-v0", render_mode="rgb_array")
    env.reset(seed=0)
    door = env.doors[1]  # locks c1 and c0
    x, y = door.cur_pos
    frames = []
    for locks in (door.locks, {door.color}, set(env.doors[0].locks)):
        door.locks = frozenset(locks)
        frame = env.get_frame(highlight=False, tile_size=16)
        frames.append(frame[y * 16 : (y + 1) * 16, x * 16 : (x + 1) * 16])
        # tiles are floats, which the frame stores as uint8
        assert np.array_equal(frames[-1], draw_tile(door, tile_size=16).astype(np.uint8))
    for a, b in itertools.combinations(frames, 2):
        assert not np.array_equal(a, b)


def lock_twins() -> list[TinyEnv]:
    """Two rooms split by a MultiLockDoor, with a red key on the agent's side: one door opens
    with that key, the other also needs a blue one. minigrid encodes both as a locked door."""
    envs = []
    for locks in (["red"], ["red", "blue"]):

        def build(env, grid, locks=locks):
            grid.vert_wall(3, 0)
            grid.set(3, 2, MultiLockDoor("green", locks))
            grid.set(1, 1, Key("red"))
            env.agent_pos, env.agent_dir = (1, 2), 0  # facing the door

        env = TinyEnv(build, width=7, height=5)
        env.reset(seed=0)
        envs.append(env)
    return envs


def test_simulator_view_and_ground_truth_see_the_remaining_locks():
    one, two = lock_twins()
    assert np.array_equal(one.grid.encode(), two.grid.encode())  # minigrid's: the same
    assert np.array_equal(one.gen_obs()["image"], two.gen_obs()["image"])
    a, b = Simulator(one), Simulator(two)
    assert a.snapshot() != b.snapshot()
    assert a.view_signature() != b.view_signature()
    assert not np.array_equal(a.first_person_view(), b.first_person_view())
    assert np.array_equal(a.first_person_view(), one.get_pov_render(8))
    assert np.array_equal(b.first_person_view(), two.get_pov_render(8))
    # the red key opens the one door only (a cache keyed by minigrid's encoding would mix them)
    assert len(reachable_positions(one)) == 13 and len(reachable_positions(two)) == 6


# -- HeavyBall ------------------------------------------------------------------------------------


def ball_env(ball) -> TinyEnv:
    def build(env, grid):
        grid.set(3, 2, ball)
        env.agent_pos, env.agent_dir = (2, 2), 0  # facing the ball

    env = TinyEnv(build)
    env.reset(seed=0)
    return env


@pytest.mark.parametrize("use_sim", [False, True])
def test_heavyball_is_immovable(use_sim):
    ball = HeavyBall("blue")
    env = ball_env(ball)
    step = Simulator(env).step if use_sim else env.step
    before = env.grid.encode()
    for action in (PICKUP, FORWARD, TOGGLE, DROP):
        step(action)
        assert env.grid.get(3, 2) is ball
        assert env.carrying is None
        assert tuple(env.agent_pos) == (2, 2)
        assert np.array_equal(env.grid.encode(), before)
    assert not ball.can_pickup() and not ball.can_overlap()
    # a stock ball in the same place is picked up: the test above can fail
    env = ball_env(Ball("blue"))
    env.step(PICKUP)
    assert env.carrying is not None and env.grid.get(3, 2) is None


def test_heavyball_encoding_and_render():
    for color in ("grey", "blue"):
        heavy, stock = HeavyBall(color), Ball(color)
        assert heavy.encode() != stock.encode()  # told apart by minigrid's encoding too
        assert encode_full(heavy)[0] != encode_full(stock)[0]
        assert encode_full(heavy)[1] == COLOR_TO_IDX[color]
        assert type(decode_full(*encode_full(heavy))) is HeavyBall
        assert type(WorldObj.decode(*heavy.encode())) is Ball
        assert not np.array_equal(
            Grid.render_tile(heavy, tile_size=32), Grid.render_tile(stock, tile_size=32)
        )


# -- the full cascade, scripted -------------------------------------------------------------------


def cascade_seeds(n: int = 4) -> list[int]:
    """Instances where no key sits in a doorway's only approach cell (the plan below walks
    straight to each door; elsewhere a key would have to be moved out of the way first)."""
    env = make("CARRT/CascadingLockDoor-v0")
    good = []
    for seed in range(50):
        env.reset(seed=seed)
        d0, d1 = (tuple(int(v) for v in d.cur_pos) for d in env.doors)
        blocked = {(d0[0], d0[1] - 1), (d0[0], d0[1] + 1), (d1[0], d1[1] - 1)}
        if not blocked & {(x, y) for x, y, _ in objects(env, "key")}:
            good.append(seed)
        if len(good) == n:
            return good
    raise AssertionError("not enough instances")


def plan_cascade(env) -> tuple[list[int], list[tuple[int, tuple]]]:
    """Plan the full cascade on a CascadingLockDoor-v0 instance with the Simulator, asserting
    every intermediate fact. Returns the actions and (step index, full state) checkpoints."""
    sim = Simulator(env)
    d0, d1 = env.doors
    c0, c1 = d0.color, d1.color
    p0, p1 = (tuple(int(v) for v in d.cur_pos) for d in (d0, d1))
    (k0,) = [(x, y) for x, y, o in objects(env, "key") if o.color == c0]
    (k1,) = [(x, y) for x, y, o in objects(env, "key") if o.color == c1]
    actions: list[int] = []
    checkpoints: list[tuple[int, tuple]] = []

    def do(*acts):
        for a in acts:
            sim.step(a)
        actions.extend(acts)

    def walk(target):
        actions.extend(walk_to_face(sim, target))

    def checkpoint():
        checkpoints.append((len(actions), full_state(env)))

    walk(k0)
    do(PICKUP)
    assert env.carrying.color == c0 and env.grid.get(*k0) is None
    checkpoint()

    walk(p0)
    do(FORWARD)  # a locked door does not let the agent in
    assert front(env) == p0 and not d0.is_open
    do(TOGGLE)
    assert d0.is_open and d0.locks == set() and env.carrying.color == c0
    assert d1.locks == {c0, c1} and not d1.is_open
    checkpoint()

    do(FORWARD)  # into the doorway, then on into the second room
    assert tuple(env.agent_pos) == p0
    walk(p1)
    assert env.agent_pos[1] > p0[1]
    do(TOGGLE)
    assert d1.locks == {c1} and d1.is_locked and not d1.is_open
    assert env.carrying.color == c0  # the key stays in hand
    do(FORWARD)
    assert front(env) == p1  # still closed
    checkpoint()

    # trade keys: drop key 0 on a free cell of room 2, away from both doorways
    keep_clear = {(p0[0], p0[1] + 1), (p1[0], p1[1] - 1)}
    actions.extend(
        bfs(
            sim,
            lambda e: (
                p0[1] < front(e)[1] < p1[1]
                and e.grid.get(*front(e)) is None
                and front(e) not in keep_clear
            ),
            actions=WALK,
        )
    )
    dropped = front(env)
    do(DROP)
    assert env.carrying is None and env.grid.get(*dropped).color == c0
    walk(k1)
    do(PICKUP)
    assert env.carrying.color == c1 and env.grid.get(*dropped).color == c0
    checkpoint()

    walk(p1)
    do(TOGGLE)
    assert d1.locks == set() and d1.is_open
    do(FORWARD)
    assert tuple(env.agent_pos) == p1 and env.carrying.color == c1
    checkpoint()
    return actions, checkpoints


@pytest.mark.parametrize("seed", cascade_seeds())
def test_cascade_scripted_and_replayed_on_gymnasium(seed):
    planned = make("CARRT/CascadingLockDoor-v0")
    planned.reset(seed=seed)
    actions, checkpoints = plan_cascade(planned)
    assert len(reachable_positions(planned)) == 74  # (reach leaves the state alone)

    # the same actions through gymnasium's real step (PassiveEnvChecker and all)
    env = gym.make("CARRT/CascadingLockDoor-v0")
    env.reset(seed=seed)
    states = [full_state(env)]
    for action in actions:
        obs, reward, terminated, truncated, _ = env.step(action)
        assert reward == 0 and not terminated and not truncated
        states.append(full_state(env))
    for index, expected in checkpoints:
        assert states[index] == expected, f"checkpoint after {index} actions"
    assert states[-1] == full_state(planned)
    base = env.unwrapped
    assert all(d.is_open and not d.locks for d in base.doors)
    assert tuple(base.agent_pos) == tuple(int(v) for v in base.doors[1].cur_pos)


# -- the outer wall -------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 3])
def test_outer_wall_door_never_crashes_step(seed):
    # walk (with the Simulator) into the final door, facing out of the grid ...
    env = make("CARRT/DualHallway-v0")
    env.reset(seed=seed)
    ((fx, fy, _),) = [d for d in objects(env, "door") if d[1] == 49]
    sim = Simulator(env)
    plan = bfs(
        sim, lambda e: tuple(e.agent_pos) == (fx, fy), actions=(LEFT, RIGHT, FORWARD, TOGGLE)
    )
    plan += walk_to_face(sim, (fx, fy + 1))

    # ... then replay on gymnasium's real env and try every action there
    real = gym.make("CARRT/DualHallway-v0")
    real.reset(seed=seed)
    for action in plan:
        real.step(action)
    base = real.unwrapped
    assert tuple(base.agent_pos) == (fx, fy) and base.agent_dir == 1
    grid = base.grid.encode()
    for carried in (None, Key("red")):
        base.carrying = carried
        for action in (FORWARD, PICKUP, DROP, TOGGLE, DONE, LEFT, RIGHT):
            obs, *_ = real.step(action)
            assert obs["image"].shape == (7, 7, 3)
            assert tuple(base.agent_pos) == (fx, fy)  # the outside is wall
            assert base.carrying is carried  # nothing dropped into nowhere
            assert np.array_equal(base.grid.encode(), grid)
            if action in (LEFT, RIGHT):
                real.step(RIGHT if action == LEFT else LEFT)  # face out again
        # the Simulator does the same out there
        s = Simulator(base)
        for action in (FORWARD, PICKUP, DROP, TOGGLE, DONE):
            assert s.step(action) is False
            assert tuple(base.agent_pos) == (fx, fy) and base.carrying is carried


# -- gymnasium conformance ------------------------------------------------------------------------


@pytest.mark.parametrize("env_id", list(PAPER_ENVS))
def test_check_env(env_id):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gym.make(env_id, render_mode="rgb_array").unwrapped)
    # check_env reports soft failures as warnings; pygame's font fallback is not one
    complaints = [str(w.message) for w in caught if "font" not in str(w.message)]
    assert complaints == []


def test_make_with_module_prefix_in_fresh_interpreter():
    # "module:id" imports carrt.envs itself; check it in a process that never imported it
    code = (
        "import gymnasium as gym\n"
        "env = gym.make('carrt.envs:CARRT/DualHallway-v0')\n"
        "env.reset(seed=0)\n"
        "print(type(env.unwrapped).__name__, env.unwrapped.width, env.unwrapped.height)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["DualHallwayEnv", "8", "50"]
    assert "CARRT/DualHallway-v0" in gym.registry and carrt.envs.PAPER_ENVS


# -- parameter validation -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "factory, names",
    [
        (lambda: DualHallwayEnv(hallway_length=0), ["hallway_length"]),
        (lambda: DualHallwayEnv(n_distractors=50, hallway_length=10), ["n_distractors"]),
        (lambda: DualHallwayEnv(width=7, n_distractors=2), ["n_distractors", "width"]),
        (lambda: DualHallwayEnv(width=4), ["width"]),
        (lambda: DualHallwayEnv(n_obstacles=-1), ["n_obstacles"]),
        (lambda: DualHallwayEnv(hallway_length=2.5), ["hallway_length"]),
        (lambda: CascadingLockDoorEnv(num_rooms=0), ["num_rooms"]),
        (lambda: CascadingLockDoorEnv(num_rooms=9), ["num_rooms"]),
        (lambda: CascadingLockDoorEnv(room_size=0), ["room_size"]),
    ],
)
def test_bad_parameters_name_themselves(factory, names):
    with pytest.raises(ValueError) as info:
        factory()
    for name in names:
        assert name in str(info.value)


@pytest.mark.parametrize(
    "factory, name",
    [
        # room 0 is a single cell: the agent stands on it, key 0 has nowhere to go
        (lambda: CascadingLockDoorEnv(room_size=1), "room_size"),
        # ~15 free cells for 100 obstacles
        (lambda: DualHallwayEnv(hallway_length=1, room_depth=1, n_obstacles=100), "n_obstacles"),
    ],
    ids=["cld-room_size-1", "dual-hallway-too-many-obstacles"],
)
def test_unplaceable_objects_are_rejected(factory, name, monkeypatch):
    # regression (these used to hang in reset): bound minigrid's rejection sampling so that a
    # missing check fails here instead of looping forever
    place_obj = MiniGridEnv.place_obj

    def bounded(self, obj, top=None, size=None, reject_fn=None, max_tries=math.inf):
        return place_obj(self, obj, top, size, reject_fn, max_tries=min(max_tries, 10_000))

    monkeypatch.setattr(MiniGridEnv, "place_obj", bounded)
    with pytest.raises(ValueError, match=name):
        factory().reset(seed=0)
