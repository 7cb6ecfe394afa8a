"""Behaviour cloning, smoothing and CA-RRT."""

from __future__ import annotations

import json
from collections import deque
from pathlib import Path

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from carrt.bc import PaperCNN, checkpoint, ensure_checkpoint, load_model, load_policy, ship
from carrt.bc.checkpoint import CheckpointError, checkpoint_name, shipped_manifest, weights_digest
from carrt.bc.dataset import mirror, replay_views
from carrt.bc.train import train
from carrt.demos import Demonstration
from carrt.planners import FixedPrior, LaplaceSmoothing, NoSmoothing, Problem, ca_rrt
from carrt.reach import reachable_positions
from carrt.sim import Simulator

DUAL = "CARRT/DualHallway-v0"
HAND = [0.15, 0.15, 0.40, 0.10, 0.05, 0.15, 0.0]
BC = {
    "name": "cnn",
    "model": {"_target_": "carrt.bc.PaperCNN", "channels": [8, 16], "hidden": 16, "dropout": 0.1},
    "epochs": 40,
    "batch_size": 32,
    "lr": 1e-3,
    "weight_decay": 0.0,
    "mirror": False,
    "seed": 0,
}


def shortest_walk(env_id: str, instance: int, target_row: str = "last") -> Demonstration:
    """A demonstration built here: the shortest action sequence to the farthest row."""
    sim = Simulator.make(env_id, instance)
    root = sim.snapshot()
    cells = reachable_positions(sim.env)
    goal = max(cells, key=lambda p: p[1]) if target_row == "last" else min(cells)
    parent = {root: None}
    queue = deque([root])
    while queue:
        state = queue.popleft()
        if (state[0], state[1]) == goal:
            break
        for action in range(6):
            sim.restore(state)
            sim.step(action)
            child = sim.snapshot()
            if child not in parent:
                parent[child] = (state, action)
                queue.append(child)
    actions = []
    while parent[state] is not None:
        state, action = parent[state]
        actions.append(action)
    return Demonstration(env_id, instance, tuple(reversed(actions)), "scripted", {}, "walk")


@pytest.fixture(scope="module")
def demo() -> Demonstration:
    return shortest_walk(DUAL, 1_000_000)


@pytest.fixture(scope="module")
def models(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("models")


@pytest.fixture(scope="module")
def policy(demo, models):
    return load_policy(demo, BC, models)


# -- the network ----------------------------------------------------------------------------------


def test_network_shapes_and_parameter_count():
    net = PaperCNN(channels=(8, 16), hidden=16, dropout=0.1)
    out = net(torch.zeros((5, 56, 56, 3), dtype=torch.uint8))
    assert out.shape == (5, 7)
    linears = [m for m in net.modules() if isinstance(m, torch.nn.Linear)]
    # two fully connected layers of 16, then 7 outputs (the paper, Sec. IV-B)
    assert [m.out_features for m in linears] == [16, 16, 7]
    assert [m.p for m in net.modules() if isinstance(m, torch.nn.Dropout)] == [0.1]
    convs = [m for m in net.modules() if isinstance(m, torch.nn.Conv2d)]
    assert len(convs) == 6  # (conv + residual block of two convs), repeated
    # conv 8x8/8 over the cells, res, conv 3x3, res, fc, fc, out:
    # (3*64*8+8) + 2*584 + 1168 + 2*2320 + (7*7*16*16+16) + (16*16+16) + (16*7+7)
    assert sum(p.numel() for p in net.parameters()) == 21_471
    assert net.features(torch.zeros((1, 3, 56, 56))).shape == (1, 16, 7, 7)  # one per cell
    # 3x3 stride-2 convolutions over the pixels instead: 56 -> 28 -> 14
    pixels = PaperCNN(kernels=(3, 3), strides=(2, 2))
    assert pixels.features(torch.zeros((1, 3, 56, 56))).shape == (1, 16, 14, 14)
    assert sum(p.numel() for p in pixels.parameters()) == 57_783
    with pytest.raises(ValueError, match="kernel=4 with stride=2"):
        PaperCNN(kernels=(4, 3), strides=(2, 1))


def test_replay_views_pairs_each_action_with_the_view_before_it(demo):
    views, actions = replay_views(demo)
    assert views.shape == (len(demo.actions), 56, 56, 3) and views.dtype == np.uint8
    assert list(actions) == list(demo.actions)
    sim = Simulator.make(demo.env_id, demo.instance)
    sim.step(demo.actions[0])
    assert np.array_equal(views[1], sim.first_person_view())


def test_mirror_flips_views_and_swaps_turns():
    views = np.arange(2 * 56 * 56 * 3, dtype=np.uint8).reshape(2, 56, 56, 3)
    flipped, actions = mirror(views, np.array([0, 1]))
    assert list(actions) == [1, 0]
    assert np.array_equal(flipped[:, :, ::-1], views)


# -- training -------------------------------------------------------------------------------------


def test_training_reduces_the_loss_and_fits_the_demonstration(demo):
    payload = train(demo, BC)
    losses = payload["epoch_losses"]
    assert losses[-1] < 0.5 * losses[0]
    assert payload["train_accuracy"] >= 0.85
    assert payload["demo"]["instance"] == demo.instance and payload["torch"] == torch.__version__


def test_training_is_deterministic(demo):
    a, b = train(demo, BC), train(demo, BC)
    assert a["epoch_losses"] == b["epoch_losses"]


def test_checkpoint_is_named_by_demo_and_recipe(demo, models, policy):
    path = models / checkpoint_name(demo, BC)
    assert path.exists() and Path(policy.meta["path"]) == path
    assert checkpoint_name(demo, {**BC, "epochs": 41}) != path.name
    other = Demonstration(demo.env_id, demo.instance, demo.actions[:-1], "scripted", {}, "x")
    assert checkpoint_name(other, BC) != path.name
    # an existing checkpoint is reused, not retrained
    mtime = path.stat().st_mtime_ns
    assert ensure_checkpoint(demo, BC, models) == path and path.stat().st_mtime_ns == mtime


def test_truncated_checkpoint_fails_naming_the_file_and_is_kept(demo, models, policy, tmp_path):
    good = models / checkpoint_name(demo, BC)
    bad = tmp_path / good.name
    bad.write_bytes(good.read_bytes()[:500])
    before = bad.read_bytes()
    with pytest.raises(CheckpointError, match=str(bad)) as err:
        load_policy(demo, BC, tmp_path)
    assert "python -m carrt.train" in str(err.value)
    assert bad.read_bytes() == before


def test_foreign_checkpoint_fails_naming_the_file(demo, models, policy, tmp_path):
    path = tmp_path / checkpoint_name(demo, BC)
    torch.save({"weights": [1, 2, 3]}, path)
    with pytest.raises(CheckpointError, match="not a carrt policy checkpoint"):
        load_policy(demo, BC, tmp_path)
    # a checkpoint of another demonstration, under this one's name
    other = shortest_walk(DUAL, 1_000_001)
    path.write_bytes((models / checkpoint_name(demo, BC)).read_bytes())
    with pytest.raises(ValueError, match="trained on demonstration"):
        load_model(path, other)


def test_checkpoint_of_another_network_shape_fails_naming_the_file(demo, models, policy, tmp_path):
    """Weights saved for one shape of the network, under a recipe that now builds another (a
    checkpoint from before the recipe's defaults changed): refused, named, kept."""
    payload = torch.load(models / checkpoint_name(demo, BC), weights_only=False)
    payload["state_dict"] = PaperCNN(kernels=(3, 3), strides=(2, 2)).state_dict()
    path = tmp_path / checkpoint_name(demo, BC)
    torch.save(payload, path)
    before = path.read_bytes()
    with pytest.raises(CheckpointError, match="do not fit the network") as err:
        load_policy(demo, BC, tmp_path)
    assert str(path) in str(err.value) and "python -m carrt.train" in str(err.value)
    assert path.read_bytes() == before


# -- shipped policies -----------------------------------------------------------------------------

FIGURES = sorted(p.stem for p in (Path(__file__).parents[1] / "experiments/figure").glob("*.yaml"))


def compose_figure(figure: str):
    from hydra import compose, initialize_config_dir

    conf = str(Path(__file__).parents[1] / "conf")
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        return compose(config_name="config", overrides=[f"+figure={figure}", "planner=ca_rrt"])


@pytest.mark.parametrize("figure", FIGURES)
def test_every_experiments_policy_ships_with_the_package(figure):
    from carrt.bc.train import as_demo, as_dict

    cfg = compose_figure(figure)
    name = checkpoint_name(as_demo(cfg.planner.policy.demo), as_dict(cfg.planner.policy.bc))
    assert name in shipped_manifest(), (
        f"{figure}'s CA-RRT policy {name} is not shipped: run `python -m carrt.bc.ship`"
    )
    assert (checkpoint.SHIPPED_DIR / name).is_file()


def test_the_shipped_policies_are_whole_and_none_is_stale():
    assert ship.problems() == []
    for name, entry in shipped_manifest().items():
        _, payload = load_model(checkpoint.SHIPPED_DIR / name)
        assert payload["weights"] == entry["weights"]
        assert payload["bc"]["name"] == entry["bc"] and payload["demo"]["name"] == entry["demo"]


def test_a_shipped_checkpoint_wins_over_models_dir_and_the_record_names_it(tmp_path):
    from carrt.bc.ship import recipe

    demo, bc = recipe("dual_hallway", "cnn")
    name = checkpoint_name(demo, bc)
    (tmp_path / name).write_bytes(b"trained on some other machine")
    assert ensure_checkpoint(demo, bc, tmp_path) == checkpoint.SHIPPED_DIR / name
    policy = load_policy(demo, bc, tmp_path)
    assert policy.meta["source"] == "shipped" and policy.meta["checkpoint"] == Path(name).stem
    assert policy.meta["weights"] == shipped_manifest()[name]["weights"]
    _, result = run_ca(policy, DUAL, 1, 0)
    assert result.extras["bc_checkpoint"] == Path(name).stem
    assert result.extras["bc_checkpoint_weights"] == policy.meta["weights"]
    assert result.extras["bc_checkpoint_source"] == "shipped"


def test_a_trained_checkpoint_is_named_in_the_record_as_trained(demo, models, policy):
    _, result = run_ca(policy, DUAL, 1, 0)
    payload = torch.load(models / checkpoint_name(demo, BC), weights_only=False)
    assert result.extras["bc_checkpoint"] == Path(checkpoint_name(demo, BC)).stem
    assert result.extras["bc_checkpoint_weights"] == weights_digest(payload["state_dict"])
    assert result.extras["bc_checkpoint_source"] == "models_dir"


def test_a_shipped_checkpoint_whose_weights_are_not_the_manifests_is_refused(
    demo, models, policy, tmp_path, monkeypatch
):
    """A damaged package: refused, named, left as it is."""
    name = checkpoint_name(demo, BC)
    shipped_dir = tmp_path / "data"
    shipped_dir.mkdir()
    (shipped_dir / name).write_bytes((models / name).read_bytes())
    manifest = {name: {"weights": "0123456789abcdef"}}
    (shipped_dir / "manifest.json").write_text(json.dumps(manifest))
    monkeypatch.setattr(checkpoint, "SHIPPED_DIR", shipped_dir)
    monkeypatch.setattr(checkpoint, "MANIFEST", shipped_dir / "manifest.json")
    before = (shipped_dir / name).read_bytes()
    assert ensure_checkpoint(demo, BC, models) == shipped_dir / name
    with pytest.raises(CheckpointError, match="0123456789abcdef") as err:
        load_model(shipped_dir / name, demo)
    assert str(shipped_dir / name) in str(err.value) and "python -m carrt.bc.ship" in str(err.value)
    assert (shipped_dir / name).read_bytes() == before


# -- cached inference -----------------------------------------------------------------------------


def test_cached_and_uncached_probabilities_are_identical(policy):
    problem = Problem.make(DUAL, 3)
    sim = problem.sim
    planner = ca_rrt(policy, LaplaceSmoothing(0.1, 1e-5, 0.5), HAND, 2, 30)
    planner.explore(problem, np.random.default_rng(0), 300)
    prior = planner.prior
    assert prior.hits + prior.shared_hits > 0
    rng = np.random.default_rng(1)
    # every cached answer equals a fresh, uncached forward pass of its view
    checked = 0
    walk = [sim.snapshot()]
    for action in rng.integers(0, 6, size=120):
        sim.step(int(action))
        walk.append(sim.snapshot())
    for state in walk:
        sim.restore(state)
        cached = prior.raw(state)
        fresh = policy.probabilities(sim.first_person_view()[None])[0]
        assert np.allclose(np.diff([0.0, *cached]), fresh, atol=1e-12)
        checked += 1
    assert checked == len(walk)


def test_a_view_by_its_tiles_is_the_view_by_its_image(policy):
    """CA-RRT asks by signature, and the network's first layer then reads the view's tile kinds
    instead of its image: the same probabilities, bit for bit, as the image gives, on maps the
    policy never saw."""
    assert policy.network.reads_tiles and policy.meta["engine"] == "numpy, by tile"
    checked = 0
    for env_id, instance in ((DUAL, 5), ("CARRT/CascadingLockDoor-v0", 2)):
        sim = Simulator.make(env_id, instance)
        rng = np.random.default_rng(instance)
        for action in rng.integers(0, 6, size=80):
            sim.step(int(action))
            by_tiles = policy.of_signature(sim.view_signature())
            by_image = policy.probabilities(sim.first_person_view()[None])[0].tolist()
            assert by_tiles == by_image
            checked += 1
    assert checked == 160


def test_a_policy_that_forgets_answers_the_same(policy):
    """`forget` (the benchmark's cold start) empties the cache and the first layer's table of
    tiles; what is computed again is what was computed before."""
    sim = Simulator.make(DUAL, 6)
    signatures = []
    for action in (2, 2, 1, 2, 2, 5, 2, 0, 2):
        sim.step(action)
        signatures.append(sim.view_signature())
    before = [policy.of_signature(s) for s in signatures]
    policy.cache["x"] = [1.0]
    policy.forget()
    assert policy.cache == {} and len(policy.network.first._table) == 0
    assert [policy.of_signature(s) for s in signatures] == before


def test_a_policy_recalls_exactly_what_it_knew(policy):
    """`recall(known())` (the benchmark's repeated rounds): the views cached after `known` are
    forgotten, those before kept, and the first layer's table of tiles is as it was."""
    from carrt import view

    policy.forget()
    try:
        sim = Simulator.make(DUAL, 7)
        signatures = []
        for action in (2, 2, 1, 2, 2, 0, 2, 2):
            sim.step(action)
            signatures.append(sim.view_signature())
        first = [policy.of_signature(s) for s in signatures]
        for k, s in enumerate(signatures):
            policy.cache[s] = ("cached", k)
        known, patterns = policy.known(), view.known_patterns()
        tiles = len(policy.network.first._table)
        later = Simulator.make("CARRT/CascadingLockDoor-v0", 1)
        for action in (2, 1, 2, 2, 0, 2):
            later.step(action)
            policy.cache[later.view_signature()] = policy.of_signature(later.view_signature())
        # the table grew by the kinds of tile new to the process (none when a test before this
        # one met that map: the table holds every kind the process knows)
        assert len(policy.network.first._table) == len(view.atlas(8).tiles) >= tiles
        policy.recall(known)
        view.recall_patterns(patterns)
        assert policy.cache == {s: ("cached", k) for k, s in enumerate(signatures)}
        assert len(policy.network.first._table) == tiles
        assert view.known_patterns().keys() == patterns.keys()
        assert [policy.of_signature(s) for s in signatures] == first  # the table grows again
    finally:
        policy.forget()  # (the fixture's policy, for the tests after this one)


def test_a_network_over_pixels_is_asked_through_the_image():
    """A first layer that does not read whole tiles (3 x 3, stride 2) gets the image, drawn
    from the signature: the same as the simulator's own image gives."""
    from carrt.bc.policy import ClonedPolicy

    torch.manual_seed(0)
    pixels = ClonedPolicy(PaperCNN(kernels=(3, 3), strides=(2, 2)))
    assert not pixels.network.reads_tiles and pixels.meta["engine"] == "numpy"
    sim = Simulator.make(DUAL, 4)
    for action in (2, 2, 0, 2, 5, 2):
        sim.step(action)
        expected = pixels.probabilities(sim.first_person_view()[None])[0].tolist()
        assert pixels.of_signature(sim.view_signature()) == expected


def test_a_view_of_another_size_is_refused_naming_it(policy):
    sim = Simulator.make(DUAL, 0, agent_view_size=5)
    with pytest.raises(ValueError, match="agent_view_size=5.*56x56"):
        policy.of_signature(sim.view_signature())


# -- smoothing ------------------------------------------------------------------------------------


def test_laplace_arithmetic_and_the_switch_at_the_cutoff():
    s = LaplaceSmoothing(alpha0=0.1, rate=1e-5, cutoff=0.5)
    probs = [0.7, 0.1, 0.1, 0.05, 0.05, 0.0, 0.0]
    cum = list(np.cumsum(probs))
    out = s.smooth(cum, 10_000)  # alpha = 0.2
    expected = [(p + 0.2) / (1 + 0.2 * 7) for p in probs]
    assert np.allclose(np.diff([0.0, *out]), expected)
    assert out[-1] == pytest.approx(1.0)
    assert s.switch_at() == pytest.approx(40_000)
    assert s.smooth(cum, 39_999) is not None and s.smooth(cum, 40_000) is None
    assert LaplaceSmoothing(0.1, 1e-3, 0.5).switch_at() == pytest.approx(400)
    assert NoSmoothing().smooth(cum, 10**9) == cum


@settings(max_examples=200, deadline=None)
@given(
    probs=st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7).filter(lambda p: sum(p) > 0.01),
    iteration=st.integers(0, 60_000),
    u=st.floats(0.0, 1.0, exclude_max=True),
)
def test_draws_invert_the_smoothed_cumulative(probs, iteration, u):
    """What the loop draws (`draw`, without building the list) is what `smooth`'s cumulative
    gives for the same u, up to a u within rounding of a step of that cumulative."""
    from bisect import bisect_right

    total = sum(probs)
    cum = list(np.cumsum([p / total for p in probs]))
    cum[-1] = 1.0
    for smoothing in (LaplaceSmoothing(0.1, 1e-5, 0.5), NoSmoothing()):
        smoothed = smoothing.smooth(cum, iteration)
        drawn = smoothing.draw(cum, iteration, u)
        if smoothed is None:
            assert drawn is None
            continue
        expected = bisect_right(smoothed, u * smoothed[-1])
        if drawn != expected:  # only where u sits on a step, within rounding
            assert abs(u * smoothed[-1] - smoothed[min(drawn, expected)]) < 1e-12
        assert 0 <= drawn < 7


def test_prior_switches_to_hand_weights_at_the_cutoff(policy):
    problem = Problem.make(DUAL, 0, ground_truth=None)
    planner = ca_rrt(policy, LaplaceSmoothing(0.1, 1e-3, 0.5), HAND, 0, 0)
    prior = planner.prior
    prior.start(problem)
    state = problem.start
    assert prior.cumulative(None, state, 399) != FixedPrior(HAND).cumulative()
    assert prior.cumulative(None, state, 400) == FixedPrior(HAND).cumulative()
    # draws: from the hand weights from the cutoff on, whatever the policy says
    hand = FixedPrior(HAND)
    us = np.random.default_rng(0).random(500)
    assert [prior.draw(None, state, 400, u) for u in us] == [hand.draw(0, state, 1, u) for u in us]
    before = [prior.draw(None, state, 399, u) for u in us]
    assert before != [hand.draw(0, state, 1, u) for u in us]


# -- CA-RRT ---------------------------------------------------------------------------------------


def run_ca(policy, env_id, instance, seed, budget=1500):
    problem = Problem.make(env_id, instance)
    planner = ca_rrt(policy, LaplaceSmoothing(0.1, 1e-5, 0.5), HAND, 3, 60)
    return problem, planner.explore(problem, np.random.default_rng(seed), budget)


def test_ca_rrt_is_deterministic_for_a_seed(policy):
    _, a = run_ca(policy, DUAL, 2, 7)
    _, b = run_ca(policy, DUAL, 2, 7)
    _, c = run_ca(policy, DUAL, 2, 8)
    assert a.discoveries == b.discoveries and a.env_steps == b.env_steps
    assert a.discoveries != c.discoveries


def test_ca_rrt_seeds_with_rollouts_counted_in_env_steps(policy):
    problem, result = run_ca(policy, DUAL, 4, 0)
    seeded = [row for row in result.discoveries if row[0] == 0]
    assert result.positions_seeded == len(seeded) == result.extras["rollout_positions"] > 1
    # rollout steps are env steps, not iterations (the paper's convention)
    assert result.env_steps == result.iterations + 3 * 60
    assert result.extras["bc_view_cache_misses"] > 0


@pytest.mark.parametrize(
    "env_id",
    [
        "CARRT/SidewaysDualHallway-v0",
        "CARRT/DualHallwayDistractors-v0",
        "CARRT/DualHallwayObstacles-v0",
    ],
)
def test_ca_rrt_runs_on_maps_the_demonstration_never_saw(policy, env_id):
    problem, result = run_ca(policy, env_id, 5, 0)
    found = {(x, y) for _, x, y in result.discoveries}
    assert found <= problem.reachable and len(found) > 20
