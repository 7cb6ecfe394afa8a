"""Draws that do not depend on the CPU: the network's last bits can move, its draws cannot.

Another machine's BLAS sums the network's products in another order, fused or not, which moves
the last bits of every layer. Here that is played by nudging the compiled float64 network's
weights and inputs by a few ulps, and by the torch float64 network (other kernels, other
summation orders) as a second implementation: the probabilities on the grid, and every action
a CA-RRT run draws, must stay the same, while the unrounded probabilities do move.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from hypothesis import given
from hypothesis import strategies as st

from carrt.bc import load_policy
from carrt.bc.inference import (
    GRID_BITS,
    LinearLayer,
    ResidualLayer,
    TileConvLayer,
    on_grid,
    softmax,
)
from carrt.bc.model import TILE_SIZE
from carrt.bc.policy import ClonedPolicy
from carrt.planners import LaplaceSmoothing, Problem, ca_rrt
from carrt.view import atlas, kinds_of

CONF = Path(__file__).resolve().parents[1] / "conf"
HAND = [0.15, 0.15, 0.40, 0.10, 0.05, 0.15, 0.0]
STEP = 2.0**-GRID_BITS


@pytest.fixture(scope="module")
def shipped(tmp_path_factory) -> ClonedPolicy:
    """The DualHallway policy the experiments use, from the package."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["demo=dual_hallway", "bc=cnn"])
    policy = load_policy(cfg.demo, cfg.bc, tmp_path_factory.mktemp("models"))
    assert policy.meta["source"] == "shipped"
    return policy


def nudged(policy: ClonedPolicy, ulps: int, seed: int) -> ClonedPolicy:
    """The same policy with every non-zero weight of its compiled network, and every row its
    first layer hands on, moved by up to `ulps` float64 ulps either way."""
    twin = ClonedPolicy(copy.deepcopy(policy.model), dict(policy.meta))
    rng = np.random.default_rng(seed)

    def nudge(array: np.ndarray) -> None:
        steps = rng.integers(-ulps, ulps + 1, array.shape) * np.spacing(np.abs(array))
        array += np.where(array != 0.0, steps, 0.0)

    network = twin.network
    first = network.first
    assert isinstance(first, TileConvLayer)
    nudge(first.weight)
    nudge(first.bias)
    row = first.row

    def nudged_row(tile: np.ndarray) -> np.ndarray:  # the input of the rest of the network
        new = tile.tobytes() not in first._by_content
        found = row(tile)  # kept by the layer, so nudged once
        if new:
            nudge(found[:-1])
        return found

    first.row = nudged_row
    touched = 0
    for layer in network.layers:
        convs = (layer.conv1, layer.conv2) if isinstance(layer, ResidualLayer) else (layer,)
        for part in convs:
            if hasattr(part, "weight"):
                nudge(part.weight)
                touched += 1
    assert touched >= 7 and any(isinstance(layer, LinearLayer) for layer in network.layers)
    return twin


def run_draws(policy: ClonedPolicy, env_id: str, instance: int, budget: int):
    """Every action a CA-RRT run draws (rollouts and expansions), and its result."""
    problem = Problem.make(env_id, instance)
    planner = ca_rrt(policy, LaplaceSmoothing(rate=1e-5), HAND, rollouts=8, rollout_steps=200)
    prior, actions = planner.prior, []

    def logging(draw):
        def logged(node, state, iteration, u):
            action = draw(node, state, iteration, u)
            actions.append(action)
            return action

        return logged

    # the rollouts draw from pi_BC (draw_cloned), the loop from the smoothed prior (draw):
    # both wrapped once the run's start has bound them (ClonedPrior's docstring)
    start = prior.start

    def logged_start(problem):
        start(problem)
        prior.draw, prior.draw_cloned = logging(prior.draw), logging(prior.draw_cloned)

    prior.start = logged_start
    result = planner.explore(problem, np.random.default_rng(instance), budget, False)
    return actions, result, list(policy.cache)


@given(st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7).filter(lambda p: sum(p) > 1e-3))
def test_probabilities_on_the_grid_are_exact_and_within_a_step(raw):
    total = sum(raw)
    got = on_grid(raw)
    assert sum(got) == 1.0 and all(p >= 0 for p in got)
    assert all((p / STEP).is_integer() for p in got)
    cum_raw = np.cumsum(raw) / total
    assert np.all(np.abs(np.cumsum(got) - cum_raw) <= STEP / 2 + 1e-12)


@pytest.mark.parametrize("bad", [[0.0] * 7, [float("nan"), *[0.1] * 6], [-0.1, 1.1, *[0.0] * 5]])
def test_what_is_not_a_distribution_is_refused_naming_it(bad):
    with pytest.raises(ValueError, match="not a distribution") as error:
        on_grid(bad)
    assert str(bad[0]) in str(error.value)


@pytest.mark.parametrize(
    "env_id, instance", [("CARRT/DualHallway-v0", 3), ("CARRT/DualHallwayDistractors-v0", 5)]
)
def test_a_few_ulps_anywhere_in_the_network_change_no_draw_of_a_ca_rrt_run(
    shipped, env_id, instance
):
    shipped.forget()
    actions, result, views = run_draws(shipped, env_id, instance, budget=4000)
    assert len(actions) > 5000 and len(views) > 200
    tiles = atlas(TILE_SIZE).tiles
    unrounded = {s: softmax(shipped.network.logits_of_tiles(kinds_of(s), tiles)) for s in views}
    for seed in (1, 2):
        twin = nudged(shipped, ulps=4, seed=seed)
        moved = 0
        for signature in views:
            raw = softmax(twin.network.logits_of_tiles(kinds_of(signature), tiles))
            moved += raw != unrounded[signature]
            assert on_grid(raw) == shipped.of_signature(signature), signature
        # the nudge is real: the unrounded probabilities of most views moved
        assert moved > len(views) // 2
        twin_actions, twin_result, _ = run_draws(twin, env_id, instance, budget=4000)
        assert twin_actions == actions
        assert twin_result.discoveries == result.discoveries
        assert twin_result.tree_size == result.tree_size


def test_torch_in_float64_gives_the_same_probabilities_on_the_grid(shipped):
    """A second implementation of the same network: torch's own convolutions and products."""
    shipped.forget()
    _, _, views = run_draws(shipped, "CARRT/SidewaysDualHallway-v0", 2, budget=2000)
    model = copy.deepcopy(shipped.model).double().eval()
    tiles = atlas(TILE_SIZE)
    images = np.stack([tiles.image(s) for s in views])
    with torch.inference_mode():
        logits = model(torch.from_numpy(images)).numpy()
    moved = 0
    for signature, row in zip(views, logits, strict=True):
        ours = softmax(shipped.network.logits_of_tiles(kinds_of(signature), tiles.tiles))
        theirs = softmax(row)
        moved += ours != theirs
        assert on_grid(theirs) == shipped.of_signature(signature), signature
    assert moved > 0  # two implementations, other last bits: the grid is what agrees
