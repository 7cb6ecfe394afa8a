"""CA-Go-Explore's rules (planner=ca_go_explore): the cloned policy's rollouts are the archive's
first cells, counted in env_steps at iteration 0; the exploration's prior is asked at the state
the simulator stands at; the same seed gives the same run; bugs found through rollout cells
replay from the start; bad settings are refused by name."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

import hydra
import numpy as np
import pytest
import yaml
from helpers import ALL_ACTIONS, bfs
from hydra import compose, initialize_config_dir

from carrt.planners import (
    ClonedPrior,
    Frontier,
    GoExplore,
    LaplaceSmoothing,
    Prior,
    Problem,
    RolloutNodes,
    RolloutSeeder,
    ca_go_explore,
)
from carrt.planners.base import Discoveries
from carrt.planners.go_explore import CellAbstraction
from carrt.planners.priors import PolicyPrior, StateClonedPrior
from carrt.planners.trace import GameCrash
from carrt.planners.tree import Tree
from carrt.run import build_problem
from carrt.state import PICKUP, position

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
MODELS = tempfile.mkdtemp(prefix="carrt-test-models-")
HAND = [0.15, 0.15, 0.40, 0.10, 0.05, 0.15, 0.0]


def planner(*overrides: str):
    """ca_go_explore as conf/planner/ca_go_explore.yaml builds it (the shipped policy)."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(
            config_name="config",
            overrides=["planner=ca_go_explore", f"models_dir={MODELS}", *overrides],
        )
    return hydra.utils.instantiate(cfg.planner, _convert_="all")


class SurePolicy:
    """A cloned policy that always gives `action` probability 1."""

    def __init__(self, action: int):
        self.probs = [0.0] * 7
        self.probs[action] = 1.0
        self.cache: dict = {}
        self.meta = {"checkpoint": "sure", "weights": "w", "source": "test"}

    def of_signature(self, signature):
        return list(self.probs)


def on_minigrid(value):
    """A setting as minigrid resolves it: `${carrt.on_game:<minigrid's>,<a game's>}` (carrt/
    schema.py) is its first value (on Atari: tests/test_ca_go_explore_atari.py)."""
    found = re.fullmatch(r"\$\{carrt\.on_game:([^,]+),[^}]+\}", str(value))
    return yaml.safe_load(found.group(1)) if found else value


def test_its_go_explore_settings_are_go_explores():
    mine = yaml.safe_load((CONF / "planner" / "ca_go_explore.yaml").read_text())
    theirs = yaml.safe_load((CONF / "planner" / "go_explore.yaml").read_text())
    shared = set(theirs) - {"defaults", "_target_", "name", "weights"}
    assert shared <= set(mine)
    assert {k: mine[k] for k in shared} == {k: theirs[k] for k in shared}
    built = planner()
    assert isinstance(built, GoExplore) and isinstance(built.prior, ClonedPrior)
    assert built.name == "ca_go_explore"
    assert built.explore_steps == on_minigrid(theirs["explore_steps"]) == 8


def test_the_rollouts_are_in_the_archive_before_the_first_iteration():
    problem = Problem.make("CARRT/DualHallway-v0", 0)
    sim = problem.sim
    stepped: list = []
    original = sim.step

    def step(action: int) -> bool:
        terminal = original(action)
        stepped.append(sim.snapshot())
        return terminal

    ca = planner()
    sim.step = step
    try:
        seeded = ca.explore(problem, np.random.default_rng(0), 0)
    finally:
        del sim.step
    # budget 0: no iteration, every step a rollout's, each rollout at most N steps
    k, n = ca.seeder.rollouts, ca.seeder.steps
    assert seeded.iterations == 0 and 0 < seeded.env_steps == len(stepped) <= k * n
    # every state they visited made its cell: the archive holds those cells and the start's
    cells = CellAbstraction(problem, ca.doors)
    made = {(s[0], s[1], cells.context(s[3], s[0], s[1])) for s in [problem.start, *stepped]}
    assert seeded.extras["archive_cells"] == seeded.tree_size == len(made) > 1
    # every position they reached counts at iteration 0
    reached = {(s[0], s[1]) for s in [problem.start, *stepped]}
    assert {(x, y) for _, x, y in seeded.discoveries} == reached
    assert all(i == 0 for i, _, _ in seeded.discoveries)
    assert seeded.positions_seeded == len(reached) == seeded.extras["rollout_positions"]
    # a run with a budget: the same rollouts first (the same stream), then the budget's steps
    run = planner().explore(problem, np.random.default_rng(0), 500, stop_at_saturation=False)
    assert run.iterations == 500 and run.env_steps == 500 + seeded.env_steps
    assert [r for r in run.discoveries if r[0] == 0] == seeded.discoveries
    assert run.positions_seeded == seeded.positions_seeded


def test_the_rollouts_are_ca_rrts_from_the_same_stream():
    problem = Problem.make("CARRT/SidewaysDualHallway-v0", 2)
    ours = planner("env=sideways").explore(problem, np.random.default_rng(7), 0)
    prior = ClonedPrior(planner("env=sideways").prior.policy, LaplaceSmoothing(), HAND)
    tree = Tree()
    tree.add(problem.start, -1)
    found = Discoveries(problem.reachable)
    found.record(position(problem.start), 0)
    RolloutSeeder(prior, 8, 400).seed(tree, problem, np.random.default_rng(7), found)
    assert ours.discoveries == found.rows and len(found.rows) > 1


class Recording(Prior):
    """Uniform, recording the state it is asked at and the state the simulator stands at."""

    def __init__(self) -> None:
        self.asked: list = []

    def start(self, problem: Problem) -> None:
        self.sim = problem.sim

    def draw(self, node, state, iteration, u) -> int:
        self.asked.append((node, state, self.sim.snapshot()))
        return int(u * 7)


def test_the_prior_is_asked_at_the_state_the_simulator_stands_at():
    problem = Problem.make("CARRT/CascadingLockDoor-v0", 1)
    prior = Recording()
    result = GoExplore(explore_steps=8, repeat_prob=0.0, prior=prior).explore(
        problem, np.random.default_rng(0), 2000
    )
    assert len(prior.asked) == result.iterations  # repeat_prob 0: a new action every step
    assert all(node is None and state == here for node, state, here in prior.asked)
    assert len({state for _, state, _ in prior.asked}) > 100  # not one state throughout
    # the cloned prior looks the view up by the state: the view the simulator shows there
    ca = planner("env=cascading_lock_door")
    sim = problem.sim
    signatures: list = []
    start = ca.prior.start

    def start_watching(problem):  # the run's draw is bound at its start (ClonedPrior)
        start(problem)
        draw = ca.prior.draw

        def draw_here(node, state, iteration, u):
            signatures.append((state, sim.view_signature()))
            return draw(node, state, iteration, u)

        ca.prior.draw = draw_here

    ca.prior.start = start_watching
    ca.explore(problem, np.random.default_rng(0), 300, stop_at_saturation=False)
    assert len(signatures) == 300
    sim.restore(problem.start)  # the simulator elsewhere: the state alone decides
    assert all(sim.fpv.signature(state) == seen for state, seen in signatures)


def test_determinism_by_seed():
    problem = Problem.make("CARRT/DualHallway-v0", 3)
    a = planner().explore(problem, np.random.default_rng(3), 3000)
    b = planner().explore(problem, np.random.default_rng(3), 3000)
    c = planner().explore(problem, np.random.default_rng(4), 3000)
    assert a.discoveries == b.discoveries and a.iterations == b.iterations
    # (the view cache's counts say what earlier runs of the process had asked the network)
    same = lambda r: {k: v for k, v in r.extras.items() if not k.startswith("bc_")}  # noqa: E731
    assert same(a) == same(b) and a.env_steps == b.env_steps
    assert a.discoveries != c.discoveries


class Route(PolicyPrior):
    """Rolls out a fixed route (as `draw_cloned`), then turns left."""

    def __init__(self, route: list[int]):
        self.route = route

    def start(self, problem: Problem) -> None:
        self.k = 0

    def draw(self, node, state, iteration, u) -> int:
        return 1  # the exploration's: right (never used before the rollout's end)

    def action_weights(self, node, state, iteration, actions) -> list[float]:
        return [1.0] * len(actions)  # (Frontier's order: the seed's alone)

    def draw_cloned(self, node, state, iteration, u) -> int:
        self.k += 1
        return self.route[self.k - 1] if self.k <= len(self.route) else 0


def bugged(kind: str, seed: int = 0):
    cfg = {
        "seed": seed,
        "instance": seed,
        "env": {"id": "CARRT/DualHallway-v0", "kwargs": {}, "name": "dual_hallway"},
        "bug": {"name": kind, "kinds": [kind]},
    }
    problem = build_problem(cfg)
    (bug,) = problem.monitor.bugs
    return problem, bug


def route_to(problem: Problem, bug) -> list[int]:
    sim = problem.sim
    sim.restore(problem.start)
    if bug.kind == "crash":
        x, y, d = sim.env.crash_at
        at = bfs(sim, lambda env: (*map(int, env.agent_pos), env.agent_dir) == (x, y, d))
        return [*at, PICKUP]
    return bfs(sim, lambda env: bug.shows_env(env), ALL_ACTIONS)


def replays(problem: Problem, actions: list[int]):
    """The state the actions reach from the start."""
    sim = problem.sim
    sim.restore(problem.start)
    for a in actions:
        sim.step(a)
    return sim.snapshot()


@pytest.mark.parametrize("make", [GoExplore, Frontier])
@pytest.mark.parametrize("extra", [5, 0])
@pytest.mark.parametrize("kind", ["crash", "wall_gap"])
def test_a_bug_a_rollout_meets_is_found_at_iteration_zero_by_its_route(kind, extra, make):
    """Found on the rollout's way, or (extra = 0) by its very last step: either way the run
    stops before its first iteration, every bug found (ca_go_explore's and ca_frontier's
    seeding)."""
    problem, bug = bugged(kind)
    route = route_to(problem, bug)
    prior = Route(route)
    seeder = RolloutNodes(prior, 1, len(route) + extra)
    result = make(prior=prior, seeder=seeder).explore(problem, np.random.default_rng(0), 100)
    (entry,) = problem.monitor.report()
    assert entry["found_at"] == 0 and entry["actions"] == route
    assert result.iterations == 0  # its one bug found: the run stops before the first
    if kind == "crash":  # the rollout went on from the state before the crash (a step too)
        assert result.env_steps == len(route) + extra
        replays(problem, entry["actions"][:-1])
        with pytest.raises(GameCrash):  # the report ends with the step that crashes
            problem.sim.step(entry["actions"][-1])
    else:
        assert bug.shows(replays(problem, entry["actions"]))


def test_every_state_met_through_rollout_cells_has_its_exact_path():
    """The monitor's paths from the start: a rollout's actions, then the exploration's from a
    cell they made (or from a cell the rollouts replaced)."""
    problem = Problem.make("CARRT/CascadingLockDoor-v0", 0)

    class Paths:
        done = False  # never every bug: there is none

        def __init__(self) -> None:
            self.checked: list = []

        def check(self, state, iteration, path) -> bool:
            self.checked.append((iteration, state, tuple(path())))
            return False

        def crashed(self, iteration, path) -> bool:
            raise AssertionError("no step crashes on an unbugged map")

    problem.monitor = Paths()
    ca = planner("env=cascading_lock_door")
    ca.explore(problem, np.random.default_rng(0), 3000)
    checked = problem.monitor.checked
    seeding = [c for c in checked if c[0] == 0]
    exploring = [c for c in checked if c[0] > 0]
    assert len(seeding) > 50 and len(exploring) > 50
    # the exploration goes on from states the rollouts reached, far from the start: their
    # paths begin with a rollout's
    rollout_paths = {p for _, _, p in seeding if len(p) > 3 * ca.explore_steps}
    through = [p for _, _, p in exploring if any(p[:k] in rollout_paths for k in range(len(p)))]
    assert len(through) > 10
    for _, state, path in checked[::3]:
        assert replays(problem, path) == state


def test_a_bug_found_by_ca_go_explore_replays_with_minigrids_step(tmp_path):
    from carrt.replay import main as replay_main
    from carrt.run import run

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(
            config_name="config",
            overrides=[
                "planner=ca_go_explore",
                f"models_dir={MODELS}",
                "+bug_map=dual_hallway",
                "bug=all",
                "budget=3000",
                "seed=1",
                "progress=false",
            ],
        )
    record = run(cfg, tmp_path)
    found = [b for b in record["bugs"] if b["found_at"] is not None]
    assert len(found) >= 2
    for bug in found:
        assert replay_main([str(tmp_path), "--bug", bug["name"]]) == 0


def test_bad_settings_are_refused_naming_the_value_and_the_choices():
    policy, smoothing = SurePolicy(0), LaplaceSmoothing()
    with pytest.raises(ValueError, match=r"rollouts=-1 is not valid: it must be a non-negative"):
        ca_go_explore(policy, smoothing, HAND, -1, 400)
    with pytest.raises(ValueError, match=r"rollout_steps=2.5 is not valid"):
        ca_go_explore(policy, smoothing, HAND, 8, 2.5)
    with pytest.raises(ValueError, match=r"rollout_prior='raw' is not valid: choose cloned or"):
        ca_go_explore(policy, smoothing, HAND, 8, 400, rollout_prior="raw")
    with pytest.raises(ValueError, match=r"doors='some'.*'none', 'adjacent', 'all'"):
        ca_go_explore(policy, smoothing, HAND, 8, 400, doors="some")
    with pytest.raises(ValueError, match="fallback"):
        ca_go_explore(policy, smoothing, HAND, 8, 400, weights=HAND)
    # and through the config
    with pytest.raises(Exception, match=r"rollouts=-3 is not valid"):
        planner("planner.rollouts=-3")


@pytest.mark.parametrize("env", ["dual_hallway", "cascading_lock_door"])
def test_the_prior_kept_by_state_draws_as_the_cloned_prior_does(env):
    """StateClonedPrior's shortcut (a state's probabilities by the state, not its view's
    signature) changes no draw and no count of the record."""
    for seed in range(2):
        fast, slow = planner(f"env={env}"), planner(f"env={env}")
        assert isinstance(fast.prior, StateClonedPrior)
        plain = ClonedPrior(slow.prior.policy, slow.prior.smoothing, slow.prior.fallback.weights)
        slow.prior = plain
        slow.seeder = RolloutNodes(plain, slow.seeder.rollouts, slow.seeder.steps)
        env_id = "CARRT/DualHallway-v0" if env == "dual_hallway" else "CARRT/CascadingLockDoor-v0"
        a = fast.explore(Problem.make(env_id, seed), np.random.default_rng(seed), 3000, False)
        b = slow.explore(Problem.make(env_id, seed), np.random.default_rng(seed), 3000, False)
        assert a.discoveries == b.discoveries and a.env_steps == b.env_steps

        # (the network's misses, and the views an earlier run cached, depend on the order the
        # two ran: their sum does not)
        def views(r) -> int:
            extras = r.extras
            return extras.pop("bc_view_cache_misses") + extras.pop("bc_view_cache_shared_hits")

        assert views(a) == views(b)
        a.extras.pop("bc_inference_s")
        b.extras.pop("bc_inference_s")
        assert a.extras == b.extras and a.extras["bc_view_cache_hits"] > 100
