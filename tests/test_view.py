"""The first-person view drawn from the simulator's state, and the cloned network in numpy."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from helpers import explorer_actions
from hypothesis import given, settings
from hypothesis import strategies as st

from carrt.bc import PaperCNN
from carrt.bc.inference import compile_network
from carrt.envs import PAPER_ENVS
from carrt.sim import Simulator
from carrt.state import LOC_CARRIED, LOC_GRID, STATE_BITS
from carrt.view import FirstPersonView, process_vis, visible_rows

STOCK = [
    "MiniGrid-DoorKey-8x8-v0",
    "MiniGrid-KeyCorridorS3R3-v0",
    "MiniGrid-LavaCrossingS9N1-v0",
    "MiniGrid-Fetch-8x8-N3-v0",
    # a box that hides a key, a ball blocking a door: objects that appear, move and are carried
    "MiniGrid-ObstructedMaze-1Dlh-v0",
    "MiniGrid-BlockedUnlockPickup-v0",
]


def walk(env_id: str, instance: int, steps: int, seed: int, **kwargs):
    """Yield (sim, env) at each state of a random walk that interacts with objects."""
    env = gym.make(env_id, **kwargs)
    env.reset(seed=instance)
    sim = Simulator(env)
    yield sim, env.unwrapped
    for action in explorer_actions(np.random.default_rng(seed), env, steps):
        if sim.step(action):
            sim.reset(seed=instance)
        yield sim, env.unwrapped


@pytest.mark.parametrize("env_id", [*PAPER_ENVS, *STOCK])
def test_view_is_minigrids_pixel_for_pixel(env_id):
    seen = 0
    for sim, env in walk(env_id, 3, 600, seed=1):
        assert np.array_equal(sim.first_person_view(), env.get_pov_render(8))
        seen += 1
    assert seen == 601


@pytest.mark.parametrize(
    "env_id", ["MiniGrid-ObstructedMaze-1Dlh-v0", "MiniGrid-BlockedUnlockPickup-v0"]
)
def test_a_signature_by_pose_is_the_one_cut_from_its_window(env_id):
    """The pose's key (`FirstPersonView.signature`) gives the signature cut from the state's
    window (`_signature_of`, from scratch), along walks that carry objects and, on
    ObstructedMaze, open the box that hides the key: where objects appear, move and go."""
    carried = revealed = False
    for seed in range(20):
        fresh = None
        for sim, _ in walk(env_id, seed, 400, seed):
            if fresh is None or fresh.sim is not sim:
                fresh, hidden = FirstPersonView(sim), set()
            x, y, d, codes = sim.snapshot()
            assert sim.fpv.signature() == FirstPersonView(sim)._signature_of(x, y, d, codes)
            for slot, code in enumerate(codes):
                loc = code >> STATE_BITS
                carried |= loc == LOC_CARRIED
                if loc < LOC_GRID and loc != LOC_CARRIED:
                    hidden.add(slot)
                elif slot in hidden:
                    revealed = True
        if carried and (revealed or "Obstructed" not in env_id):
            break
    assert carried and (revealed or "Obstructed" not in env_id)


@settings(max_examples=25, deadline=None)
@given(
    env_id=st.sampled_from([*PAPER_ENVS, *STOCK]),
    instance=st.integers(0, 10_000),
    seed=st.integers(0, 10_000),
    tile=st.sampled_from([8, 5, 12]),
)
def test_view_matches_minigrid_on_any_map_and_tile_size(env_id, instance, seed, tile):
    for sim, env in walk(env_id, instance, 80, seed):
        assert np.array_equal(sim.first_person_view(tile), env.get_pov_render(tile))


def test_view_with_other_view_sizes_and_see_through_walls():
    for kwargs in ({"agent_view_size": 5}, {"agent_view_size": 9}, {"see_through_walls": True}):
        for sim, env in walk("MiniGrid-DoorKey-8x8-v0", 0, 150, 2, **kwargs):
            assert np.array_equal(sim.first_person_view(), env.get_pov_render(8)), kwargs


@pytest.mark.parametrize(
    "env_id", ["CARRT/DualHallwayDistractors-v0", "CARRT/CascadingLockDoor-v0"]
)
def test_equal_signatures_give_equal_images_across_maps(env_id):
    """The signature keys a cache shared by every map of a process: whatever two states share
    one must look the same, and states that look different must not share one."""
    images: dict[bytes, np.ndarray] = {}
    shared = 0
    for instance in range(4):
        for sim, _ in walk(env_id, instance, 400, seed=instance):
            image = sim.first_person_view()
            signature = sim.view_signature()
            if signature in images:
                shared += 1
                assert np.array_equal(images[signature], image)
            images[signature] = image
    assert shared > 100  # the cache has something to share
    distinct = {im.tobytes() for im in images.values()}
    assert len(distinct) == len(images)  # one signature per image seen


def test_process_vis_is_minigrids():
    from minigrid.core.grid import Grid
    from minigrid.core.world_object import Wall

    rng = np.random.default_rng(0)
    for _ in range(200):
        walls = rng.random((7, 7)) < 0.35
        grid = Grid(7, 7)
        for i, j in zip(*np.nonzero(walls), strict=True):
            grid.set(int(i), int(j), Wall())
        expected = grid.process_vis((3, 6))
        assert np.array_equal(process_vis((~walls).tolist(), 7), expected)


@settings(max_examples=300, deadline=None)
@given(
    size=st.sampled_from([3, 5, 7, 9]),
    seed=st.integers(0, 2**32 - 1),
    density=st.floats(0.0, 1.0),
)
def test_visibility_on_rows_of_bits_is_process_vis(size, seed, density):
    """The signature's occlusion (`visible_rows`, on bits) is the straight port of minigrid's
    loops, which the test above holds to minigrid."""
    see = np.random.default_rng(seed).random((size, size)) < density  # [i, j]
    rows = visible_rows([sum(1 << i for i in range(size) if see[i, j]) for j in range(size)], size)
    got = np.array([[(rows[j] >> i) & 1 for j in range(size)] for i in range(size)], dtype=bool)
    assert np.array_equal(got, process_vis(see.tolist(), size))


# -- the network in numpy ------------------------------------------------------------------------


@pytest.mark.parametrize("shape", [{}, {"kernels": (3, 3), "strides": (2, 2)}])
def test_numpy_network_computes_torchs(shape):
    torch.manual_seed(0)
    model = PaperCNN(**shape).eval()
    network = compile_network(model)
    assert network is not None
    views = [sim.first_person_view() for sim, _ in walk("CARRT/DualHallway-v0", 0, 40, 0)]
    views += list(np.random.default_rng(0).integers(0, 256, (10, 56, 56, 3), dtype=np.uint8))
    with torch.inference_mode():
        logits = model(torch.from_numpy(np.stack(views))).double()
        expected = torch.softmax(logits, dim=1).numpy()
    got = np.stack([network.probabilities(v) for v in views])
    assert np.abs(got - expected).max() < 1e-5
    assert (got.argmax(1) == expected.argmax(1)).all()
    assert np.allclose(got.sum(1), 1.0)


def test_numpy_network_declines_what_it_does_not_cover():
    assert compile_network(torch.nn.Sequential(torch.nn.Linear(3, 7))) is None

    class Strange(PaperCNN):
        pass

    odd = Strange()
    odd.head[3] = torch.nn.Tanh()
    assert compile_network(odd) is None
