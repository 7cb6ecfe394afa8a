"""The planners through their Python API: determinism, invariants of a result, saturation,
budgets, seeding, the oracle's reference line, priors and the tree's nearest-neighbour index."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import gymnasium
import numpy as np
import pytest

from carrt.demos import Demonstration
from carrt.envs import PAPER_ENVS
from carrt.planners import (
    RRT,
    BoxSampler,
    DemonstrationSeeder,
    FixedPrior,
    GoExplore,
    Oracle,
    Prior,
    Problem,
    Sampler,
)
from carrt.planners.tree import PositionIndex, Tree
from carrt.run import planner_rng
from carrt.sim import Simulator

DUAL = "CARRT/DualHallway-v0"
WEIGHTS = [0.15, 0.15, 0.4, 0.1, 0.05, 0.15, 0.0]
STOCK_ENVS = ["MiniGrid-DoorKey-8x8-v0", "MiniGrid-KeyCorridorS3R2-v0"]
ALL_ENVS = list(PAPER_ENVS) + STOCK_ENVS
DEMO_INSTANCE = 1000
# a scripted walk: forward three times, toggle, turn right; four times round, so that at least
# one direction leads somewhere from any start cell
DEMO_ACTIONS = (2, 2, 2, 5, 1) * 4 + (2, 2, 2)
# the oracle's breadth-first search over full states does not finish on these (see
# test_oracle_is_tractable_on_cascading_lock_door_3)
ORACLE_INTRACTABLE = {"CARRT/CascadingLockDoor-3-v0", "CARRT/CascadingLockDoor-4-v0"}


def scripted_demo(env_id: str = DUAL, instance: int = DEMO_INSTANCE, actions=DEMO_ACTIONS):
    return Demonstration(
        env_id=env_id,
        instance=instance,
        actions=tuple(actions),
        source="scripted",
        name="test-demo",
    )


def demo_positions(demo: Demonstration) -> set[tuple[int, int]]:
    """The positions a demonstration visits (its start included), replayed independently."""
    sim = Simulator.make(demo.env_id, demo.instance)
    state = sim.snapshot()
    seen = {(state[0], state[1])}
    for action in demo.actions:
        terminal = sim.step(action)
        state = sim.snapshot()
        seen.add((state[0], state[1]))
        if terminal:
            break
    return seen


def make_planner(kind: str, env_id: str = DUAL):
    if kind == "rrt":
        return RRT()
    if kind == "weighted_rrt":
        return RRT(prior=FixedPrior(WEIGHTS), name="weighted_rrt")
    if kind == "hs_rrt":
        return RRT(
            prior=FixedPrior(WEIGHTS),
            seeder=DemonstrationSeeder(scripted_demo(env_id)),
            name="hs_rrt",
        )
    if kind == "go_explore":
        return GoExplore()
    if kind == "oracle":
        return Oracle()
    raise AssertionError(kind)


def instance_for(kind: str, default: int = 0) -> int:
    return DEMO_INSTANCE if kind == "hs_rrt" else default


def check_result(result, problem: Problem, budget: int) -> None:
    """What every planner's result satisfies on any problem."""
    positions = [(x, y) for _, x, y in result.discoveries]
    assert len(positions) == len(set(positions)), "a position discovered twice"
    outside = set(positions) - problem.reachable
    assert not outside, f"positions not reachable: {sorted(outside)}"
    assert result.positions_found == len(positions) <= len(problem.reachable)
    iterations = [it for it, _, _ in result.discoveries]
    assert iterations == sorted(iterations), "discovery iterations decrease"
    assert all(0 <= it <= result.iterations for it in iterations)
    assert 0 <= result.iterations <= budget
    # the start comes first, at iteration 0
    start = problem.start
    assert result.discoveries[0] == (0, start[0], start[1])
    # seeded positions are exactly the discoveries at iteration 0
    assert result.positions_seeded == sum(it == 0 for it in iterations) >= 1
    assert result.env_steps >= result.iterations
    assert result.tree_size >= 1
    if result.saturated_at is not None:
        assert result.positions_found == len(problem.reachable)
        assert result.saturated_at == iterations[-1]
    else:
        assert result.positions_found < len(problem.reachable)


# -- determinism ----------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["rrt", "weighted_rrt", "go_explore", "hs_rrt"])
@pytest.mark.parametrize(
    "make_rng", [np.random.default_rng, planner_rng], ids=["default_rng", "planner_rng"]
)
def test_same_seed_same_run_different_seed_different_run(kind, make_rng):
    instance = instance_for(kind, 3)

    def once(seed):
        result = make_planner(kind).explore(Problem.make(DUAL, instance), make_rng(seed), 1500)
        return result.discoveries, result.iterations, result.env_steps, result.tree_size

    a, b, c = once(7), once(7), once(8)
    assert a == b
    assert a[0] != c[0], "a different seed gave the same discoveries"


def test_planner_rng_streams_differ_from_default_rng():
    # planner_rng(s) is a spawned stream, not default_rng(s): the map instance and the planner
    # must not share randomness
    assert planner_rng(0).random(4).tolist() != np.random.default_rng(0).random(4).tolist()
    assert planner_rng(0).random(4).tolist() == planner_rng(0).random(4).tolist()


@pytest.mark.parametrize("kind", ["rrt", "go_explore"])
def test_exploring_the_same_problem_twice_gives_the_same_run(kind):
    problem = Problem.make(DUAL, 0)
    first = make_planner(kind).explore(problem, planner_rng(0), 500)
    second = make_planner(kind).explore(problem, planner_rng(0), 500)
    assert second.discoveries == first.discoveries


def test_oracle_leaves_the_simulator_at_the_start():
    problem = Problem.make(DUAL, 0)
    first = Oracle().explore(problem, planner_rng(0), 1000)
    assert problem.sim.snapshot() == problem.start
    assert Oracle().explore(problem, planner_rng(1), 1000).discoveries == first.discoveries


# -- invariants on every env ----------------------------------------------------------------------


@pytest.mark.parametrize("env_id", ALL_ENVS)
@pytest.mark.parametrize("kind", ["rrt", "weighted_rrt", "hs_rrt", "go_explore", "oracle"])
def test_result_invariants(kind, env_id):
    if kind == "oracle" and env_id in ORACLE_INTRACTABLE:
        pytest.skip(
            "past the oracle's max_states (see test_oracle_stops_with_a_clear_error_at_its_bound)"
        )
    budget = 1000
    problem = Problem.make(env_id, instance_for(kind))
    result = make_planner(kind, env_id).explore(problem, planner_rng(1), budget)
    check_result(result, problem, budget)
    if kind in ("rrt", "weighted_rrt", "go_explore"):
        assert result.env_steps == result.iterations
        assert result.positions_seeded == 1
    if kind in ("rrt", "weighted_rrt", "hs_rrt"):
        assert result.iterations == budget or result.saturated_at == result.iterations
        # every discovery is a node of the tree
        assert result.tree_size >= result.positions_found
    if kind == "oracle":
        # the oracle knows the map: it always saturates, within what it reports as its expansions
        assert result.saturated_at is not None
        assert result.iterations == result.saturated_at == result.extras["oracle_expansions"]
        assert result.tree_size == result.iterations + 1


def test_oracle_stops_with_a_clear_error_at_its_bound():
    # CascadingLockDoor-3's full state space is far past any bound (keys can lie anywhere): the
    # oracle must stop at max_states with a message naming it, not fill the memory.
    env_id = "CARRT/CascadingLockDoor-3-v0"
    problem = Problem.make(env_id, 0)
    with pytest.raises(RuntimeError, match="max_states=20000"):
        Oracle(max_states=20000).explore(problem, planner_rng(0), 500)
    assert problem.sim.snapshot() == problem.start


# -- saturation -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kind, env_id, instance, seed",
    [
        ("weighted_rrt", DUAL, 0, 0),
        ("rrt", "MiniGrid-KeyCorridorS3R2-v0", 0, 0),
        ("go_explore", "MiniGrid-DoorKey-5x5-v0", 0, 0),
        ("oracle", DUAL, 0, 0),
    ],
)
def test_stop_at_saturation_and_prefix_property(kind, env_id, instance, seed):
    budget = 20000
    stopped_problem = Problem.make(env_id, instance)
    stopped = make_planner(kind).explore(stopped_problem, planner_rng(seed), budget)
    check_result(stopped, stopped_problem, budget)
    total = len(stopped_problem.reachable)
    assert stopped.saturated_at is not None, "expected to saturate within the budget"
    assert stopped.saturated_at == stopped.discoveries[-1][0]
    assert stopped.iterations == stopped.saturated_at < budget
    assert stopped.positions_found == total
    if kind != "oracle":
        assert stopped.env_steps == stopped.iterations

    full_problem = Problem.make(env_id, instance)
    full = make_planner(kind).explore(
        full_problem, planner_rng(seed), budget, stop_at_saturation=False
    )
    check_result(full, full_problem, budget)
    assert full.discoveries == stopped.discoveries  # the same random stream
    assert full.saturated_at == stopped.saturated_at
    if kind == "oracle":
        # the oracle has nothing left to expand once saturated
        assert full.iterations == stopped.iterations
    else:
        assert full.iterations == budget
        assert full.env_steps == budget


def test_a_smaller_budget_is_a_prefix_of_a_larger_one():
    small = make_planner("weighted_rrt").explore(Problem.make(DUAL, 2), planner_rng(2), 700)
    large = make_planner("weighted_rrt").explore(Problem.make(DUAL, 2), planner_rng(2), 3000)
    assert small.iterations == 700
    assert small.discoveries == [d for d in large.discoveries if d[0] <= 700]


# -- budgets --------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["rrt", "weighted_rrt", "hs_rrt", "go_explore", "oracle"])
def test_budget_zero_gives_the_start_and_the_seeded_positions(kind):
    problem = Problem.make(DUAL, instance_for(kind))
    result = make_planner(kind).explore(problem, planner_rng(0), 0)
    check_result(result, problem, 0)
    assert result.iterations == 0
    assert result.saturated_at is None
    assert all(it == 0 for it, _, _ in result.discoveries)
    if kind == "hs_rrt":
        assert {(x, y) for _, x, y in result.discoveries} == demo_positions(scripted_demo())
        assert result.env_steps == len(DEMO_ACTIONS)
    else:
        assert result.discoveries == [(0, problem.start[0], problem.start[1])]
        if kind != "oracle":
            assert result.env_steps == 0


@pytest.mark.parametrize("kind", ["rrt", "hs_rrt", "go_explore", "oracle"])
@pytest.mark.parametrize("budget", [-1, -5, 1.5, 10.0, "10", None, True])
def test_invalid_budget_is_refused_naming_the_value(kind, budget):
    problem = Problem.make(DUAL, instance_for(kind))
    with pytest.raises(ValueError, match=re.escape(f"budget={budget!r}")):
        make_planner(kind).explore(problem, planner_rng(0), budget)


def test_numpy_integer_budget_is_accepted():
    problem = Problem.make(DUAL, 0)
    result = RRT().explore(problem, planner_rng(0), np.int64(50))
    assert result.iterations == 50


# -- HS-RRT ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("env_id", list(PAPER_ENVS))
def test_hs_rrt_seeds_the_demonstration(env_id):
    demo = scripted_demo(env_id)
    visited = demo_positions(demo)
    assert len(visited) >= 2, "the scripted demo should move"
    problem = Problem.make(env_id, DEMO_INSTANCE)
    result = make_planner("hs_rrt", env_id).explore(problem, planner_rng(0), 500)
    check_result(result, problem, 500)
    assert result.env_steps == result.iterations + len(demo.actions)
    assert result.positions_seeded == len(visited)
    at_zero = {(x, y) for it, x, y in result.discoveries if it == 0}
    assert at_zero == visited
    assert result.extras["demo_steps"] == len(demo.actions)


def test_hs_rrt_refuses_a_foreign_instance():
    demo = scripted_demo(DUAL, DEMO_INSTANCE)
    planner = RRT(seeder=DemonstrationSeeder(demo), name="hs_rrt")
    with pytest.raises(ValueError) as info:
        planner.explore(Problem.make(DUAL, 0), planner_rng(0), 100)
    message = str(info.value)
    assert "instance 1000" in message and "instance 0" in message
    # and a foreign env with the same instance number
    with pytest.raises(ValueError, match="CARRT/SidewaysDualHallway-v0"):
        planner.explore(
            Problem.make("CARRT/SidewaysDualHallway-v0", DEMO_INSTANCE), planner_rng(0), 100
        )
    # on its own env and instance it runs
    result = planner.explore(Problem.make(DUAL, DEMO_INSTANCE), planner_rng(0), 100)
    assert result.iterations == 100
    assert result.positions_seeded == len(demo_positions(demo))


# -- the oracle -----------------------------------------------------------------------------------


@pytest.mark.parametrize("instance", [0, 1, 2, 5])
def test_oracle_reference_line_on_dual_hallway(instance):
    problem = Problem.make(DUAL, instance)
    oracle = Oracle().explore(problem, planner_rng(instance), 20000)
    check_result(oracle, problem, 20000)
    total = len(problem.reachable)
    assert total == 213
    assert 250 <= oracle.saturated_at <= 450
    assert oracle.iterations == oracle.saturated_at
    assert oracle.positions_found == total
    # one new position per expansion at most
    assert oracle.saturated_at >= total - 1
    for kind in ("rrt", "weighted_rrt", "go_explore"):
        result = make_planner(kind).explore(
            Problem.make(DUAL, instance), planner_rng(instance), 20000
        )
        if result.saturated_at is not None:
            assert result.saturated_at >= oracle.saturated_at, kind


def test_oracle_needs_the_ground_truth():
    problem = Problem.make(DUAL, 0, ground_truth=None)
    with pytest.raises(ValueError, match="reachable"):
        Oracle().explore(problem, planner_rng(0), 10)


def test_without_ground_truth_planners_never_saturate():
    problem = Problem.make("MiniGrid-DoorKey-5x5-v0", 0, ground_truth=None)
    result = RRT().explore(problem, planner_rng(0), 3000)
    assert result.saturated_at is None
    assert result.iterations == 3000


# -- priors ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "weights",
    [
        [1.0] * 6,
        [1.0] * 8,
        [],
        [0.2, 0.2, 0.2, -0.1, 0.2, 0.2, 0.1],
        [0.0] * 7,
        [1, 1, 1, float("nan"), 1, 1, 1],
        [1, 1, 1, float("inf"), 1, 1, 1],
    ],
    ids=["six", "eight", "empty", "negative", "all-zero", "nan", "inf"],
)
def test_fixed_prior_rejects_bad_weights(weights):
    # Go-Explore takes weights of another length as a game's (weights=atari, the ALE's 18) and
    # refuses them when it meets minigrid's 7 actions
    dual = Problem.make("CARRT/DualHallway-v0", 0, ground_truth=None).sim
    for build in (FixedPrior, lambda w: GoExplore(weights=w).check_game(dual)):
        with pytest.raises(ValueError, match="weights") as info:
            build(weights)
        message = str(info.value)
        if len(weights) == 7:
            assert str([float(w) for w in weights]) in message
        else:  # the count, or the (empty) weights themselves
            assert str(len(weights)) in message or f"weights={weights}" in message


def test_fixed_prior_cumulative():
    prior = FixedPrior(WEIGHTS)
    cum = prior.cumulative(0, None, 1)
    assert len(cum) == 7
    assert cum == pytest.approx(np.cumsum(WEIGHTS).tolist())
    assert FixedPrior.uniform().cumulative(0, None, 1) == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]


def test_a_prior_with_only_cumulative_weights_is_inverted_for_it():
    """A prior written against `cumulative` alone explores as the same weights' `draw` does."""

    class OnlyCumulative(Prior):
        def __init__(self, weights):
            self._cum = np.cumsum(weights).tolist()

        def cumulative(self, node, state, iteration):
            return self._cum

    a = RRT(prior=OnlyCumulative(WEIGHTS)).explore(Problem.make(DUAL, 1), planner_rng(3), 3000)
    b = RRT(prior=FixedPrior(WEIGHTS)).explore(Problem.make(DUAL, 1), planner_rng(3), 3000)
    assert a.discoveries == b.discoveries and a.tree_size == b.tree_size


def test_the_prior_steers_the_actions():
    # turning only: the agent never leaves its cell, and the tree holds its four directions
    turning = RRT(prior=FixedPrior([1, 1, 0, 0, 0, 0, 0])).explore(
        Problem.make(DUAL, 0), planner_rng(0), 500
    )
    assert turning.positions_found == 1
    assert turning.tree_size == 4
    # never forward: nothing moves either, whatever else it does
    still = GoExplore(weights=[1, 1, 0, 1, 1, 1, 1]).explore(
        Problem.make(DUAL, 0), planner_rng(0), 500
    )
    assert still.positions_found == 1


# -- the tree and its index -----------------------------------------------------------------------


def _state(x, y, d=0, objs=()):
    return (x, y, d, objs)


@pytest.mark.parametrize("indexed", [40, 350])  # sparse: the product; dense: the cell lookup
def test_position_index_nearest_matches_brute_force(indexed):
    rng = np.random.default_rng(0)
    width, height = 13, 29
    index = PositionIndex()
    cells = rng.choice(width * height, size=indexed, replace=False)
    positions = [(int(c % width), int(c // width)) for c in cells]
    node_position = {}
    node = 0
    for i, pos in enumerate(positions):
        for _ in range(1 + i % 3):  # 1-3 nodes per position
            index.add(pos, node)
            node_position[node] = pos
            node += 1
    assert len(index) == len(positions)
    centres = np.array([(x + 0.5, y + 0.5) for x, y in positions])
    for qx, qy, u in rng.random((2000, 3)):
        qx, qy = qx * width, qy * height
        got = index.nearest(qx, qy, u)
        want = positions[int(np.argmin(((centres - (qx, qy)) ** 2).sum(axis=1)))]
        assert node_position[got] == want, (qx, qy)


def test_a_query_on_a_cells_edge_takes_the_first_position_added():
    index = PositionIndex()
    index.add((4, 2), 0)
    index.add((3, 2), 1)
    # x = 4.0 is as near to (3, 2)'s centre as to (4, 2)'s: the first added wins, as argmin's
    assert index.nearest(4.0, 2.5, 0.0) == 0
    assert index.nearest(4.5, 2.5, 0.0) == 0 and index.nearest(3.5, 2.5, 0.0) == 1


def test_position_index_interleaved_adds_and_queries():
    # positions added after a query are seen by the next one
    index = PositionIndex()
    index.add((0, 0), 0)
    assert index.nearest(9.5, 9.5, 0.0) == 0
    index.add((9, 9), 1)
    assert index.nearest(9.5, 9.5, 0.0) == 1
    index.add((5, 5), 2)
    assert index.nearest(5.4, 5.6, 0.3) == 2
    assert index.nearest(0.1, 0.2, 0.9) == 0


def test_position_index_picks_every_node_on_a_position():
    index = PositionIndex()
    index.add((3, 3), 100)
    nodes = [0, 1, 2, 3, 4]
    for n in nodes:
        index.add((1, 1), n)
    # u spreads evenly over the position's nodes
    picks = [index.nearest(1.5, 1.5, (i + 0.5) / 500) for i in range(500)]
    counts = {n: picks.count(n) for n in nodes}
    assert set(picks) == set(nodes)
    assert all(c == 100 for c in counts.values())
    rng = np.random.default_rng(1)
    random_picks = [index.nearest(1.5, 1.5, u) for u in rng.random(5000)]
    counts = np.bincount(random_picks, minlength=5)
    assert counts.min() > 800 and counts.max() < 1200


def test_tree_adds_a_state_once_and_never_offers_terminal_states():
    tree = Tree()
    root = _state(1, 1)
    assert tree.add(root, -1) == 0
    assert tree.add(root, 0) is None  # already there
    assert len(tree) == 1
    child = tree.add(_state(1, 1, 2), 0)  # another state on the same position
    assert child == 1
    terminal = tree.add(_state(8, 8), 1, expandable=False)  # a goal, say
    assert terminal == 2
    assert tree.add(_state(8, 8), 0, expandable=True) is None
    assert len(tree) == 3
    assert tree.parents == [-1, 0, 1]
    assert tree.node_of[_state(8, 8)] == 2
    assert len(tree.index) == 1
    # a query right on the terminal state's cell still gets an expandable node
    rng = np.random.default_rng(0)
    for u in rng.random(200):
        assert tree.index.nearest(8.5, 8.5, u) in (0, 1)
    # a state equal by value (not identity) is the same state
    assert tree.add((1, 1, 2, tuple([])), 0) is None


def test_rrt_never_expands_a_terminal_state():
    # DoorKey has a goal: it is found, but no expansion ever restores a state standing on it
    problem = Problem.make("MiniGrid-DoorKey-5x5-v0", 0)
    sim = problem.sim
    env = sim.env
    goals = {
        (x, y)
        for x in range(env.grid.width)
        for y in range(env.grid.height)
        if env.grid.get(x, y) is not None and env.grid.get(x, y).type == "goal"
    }
    restored = []
    real_restore = sim.restore

    def restore(state):
        restored.append((state[0], state[1]))
        real_restore(state)

    sim.restore = restore
    result = RRT().explore(problem, planner_rng(0), 5000, stop_at_saturation=False)
    assert len(restored) == 1 + 5000  # the start state, then one restore per expansion
    assert goals and goals <= {(x, y) for _, x, y in result.discoveries}
    assert not goals & set(restored)


# -- the contracts --------------------------------------------------------------------------------


def test_a_prior_defines_cumulative_or_draw():
    with pytest.raises(TypeError, match="Nothing must define cumulative"):

        class Nothing(Prior):
            pass


def test_the_rrt_takes_only_its_contracts_objects():
    for part in ("prior", "seeder", "sampler", "nearest"):
        with pytest.raises(TypeError, match=f"{part}=.* must be a carrt.planners"):
            RRT(**{part: object()})


def test_the_default_sampler_and_index_are_the_papers():
    """Handing in the defaults explicitly changes nothing; a sampler handed in is the one used."""
    default = RRT(prior=FixedPrior(WEIGHTS)).explore(Problem.make(DUAL, 1), planner_rng(3), 2000)
    explicit = RRT(
        prior=FixedPrior(WEIGHTS), sampler=BoxSampler(), nearest=PositionIndex()
    ).explore(Problem.make(DUAL, 1), planner_rng(3), 2000)
    assert explicit.discoveries == default.discoveries and explicit.tree_size == default.tree_size

    class Corner(Sampler):  # every point at the map's origin: the tree grows from its corner node
        def sample(self, u):
            return np.zeros_like(u)

    cornered = RRT(prior=FixedPrior(WEIGHTS), sampler=Corner()).explore(
        Problem.make(DUAL, 1), planner_rng(3), 2000
    )
    assert cornered.discoveries != default.discoveries


def test_problem_make_passes_the_env_kwargs_and_the_ground_truth():
    problem = Problem.make(DUAL, 2, ground_truth=None, agent_view_size=5)
    assert problem.sim.env.agent_view_size == 5 and problem.reachable is None
    assert problem.start == problem.sim.snapshot() and problem.instance == 2
    calls = []
    problem = Problem.make(DUAL, 2, ground_truth=lambda env: calls.append(env) or frozenset())
    assert calls == [problem.sim.env] and problem.reachable == frozenset()


def test_the_layers_below_the_maps_never_import_them():
    """carrt.sim, carrt.reach and the planners work on any MiniGridEnv: importing them imports no
    map, and the paper's ids resolve all the same (carrt registers them)."""
    code = (
        "import sys\n"
        "import carrt.planners, carrt.reach, carrt.sim\n"
        "print(sorted(m for m in sys.modules if m.startswith('carrt.envs')))\n"
        "problem = carrt.planners.Problem.make('CARRT/DualHallway-v0', 0)\n"
        "print(len(problem.reachable))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[:2] == ["[]", "213"]


def test_the_readmes_extending_example_runs():
    """README's "Extending" adds a game and a planner against the contracts: it runs as shown."""
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = readme[readme.index("## Extending") : readme.index("### carrt beside minigrid")]
    tree = ast.parse(section.split("```python\n")[1].split("```")[0])
    tree.body[-1] = ast.Assign([ast.Name("result", ast.Store())], tree.body[-1].value, lineno=0)
    names = {"Prior": Prior, "RRT": RRT, "Problem": Problem, "gymnasium": gymnasium, "np": np}
    try:
        exec(compile(ast.fix_missing_locations(tree), "README.md", "exec"), names)
    finally:
        gymnasium.registry.pop("Room-v0", None)
    assert names["result"].positions_found == 25 and names["result"].saturated_at is not None
