"""The demo-free explorers' rules: Go-Explore's cells and selection weights, Frontier's untried
actions first, exact paths for the bug hook, determinism by seed; the stock figure's config."""

from __future__ import annotations

import tempfile
from pathlib import Path

import hydra
import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from carrt.objects import MultiLockDoor
from carrt.planners import Frontier, GoExplore, Problem
from carrt.planners.go_explore import CellAbstraction, better
from carrt.run import run
from carrt.state import FORWARD, LOC_CARRIED, LOC_GRID, STATE_BITS, STATE_MASK

ROOT = Path(__file__).resolve().parents[1]
MODELS = tempfile.mkdtemp(prefix="carrt-test-models-")


def ca_go_explore() -> GoExplore:
    """planner=ca_go_explore as its config builds it (the shipped policy)."""
    return hydra.utils.instantiate(make_cfg("planner=ca_go_explore").planner, _convert_="all")


@pytest.fixture(scope="module")
def dual_hallway() -> Problem:
    return Problem.make("CARRT/DualHallway-v0", 0)


def test_a_cells_selection_weight_is_the_papers_count_terms_plus_missing_neighbours():
    planner = GoExplore(
        seen=(0.1, 0.5), chosen=(1.0, 0.5), chosen_since_new=(2.0, 1.0), neighbour_weight=3.0
    )
    w = planner.weights(
        np.array([3.0, 0.0]), np.array([8.0, 0.0]), np.array([1.0, 0.0]), np.array([2.0, 0.0])
    )
    assert w[0] == pytest.approx(0.1 / 2 + 1.0 / 3 + 2.0 / 2 + 3.0 * 2)
    # a cell never seen nor chosen, all of its neighbours known: every count term at its weight
    assert w[1] == pytest.approx(0.1 + 1.0 + 2.0)
    # more visits, fewer neighbours missing: a smaller weight
    more = planner.weights(np.array([9.0]), np.array([8.0]), np.array([1.0]), np.array([1.0]))
    assert more[0] < w[0]


def test_the_level_term_divides_a_cell_per_level_below_the_best_and_doors_ahead_add():
    planner = GoExplore(
        seen=(1.0, 0.5),
        chosen=(0, 0.5),
        chosen_since_new=(0, 0.5),
        neighbour_weight=0.0,
        low_level_weight=0.1,
        door_weight=5.0,
    )
    counts = np.zeros(3)
    w = planner.weights(counts, counts, counts, counts, np.array([2.0, 1.0, 0.0]))
    assert w == pytest.approx([1.0, 0.1, 0.01])
    # a door next to a cell not passed yet adds door_weight, under the same level factor
    doors = np.array([0.0, 1.0, 2.0])
    w = planner.weights(counts, counts, counts, counts, np.array([2.0, 1.0, 0.0]), doors)
    assert w == pytest.approx([1.0, 0.1 * 6.0, 0.01 * 11.0])
    # the defaults (1, 0) leave levels and doors out of the selection
    default = GoExplore()
    assert default.weights(counts, counts, counts, counts, np.array([4.0, 0.0, 1.0]), doors) == (
        pytest.approx(default.weights(counts, counts, counts, counts))
    )


@pytest.mark.parametrize(
    "env_id, settings",
    [
        ("CARRT/DualHallway-v0", {}),
        ("CARRT/CascadingLockDoor-v0", {}),  # levels: locks opened
        ("CARRT/CascadingLockDoor-v0", {"doors": "all", "reset_on_update": True}),
        ("CARRT/CascadingLockDoor-v0", {"doors": "adjacent", "low_level_weight": 1.0}),
        ("MiniGrid-KeyCorridorS3R3-v0", {"chosen_since_new": (2.0, 1.5), "door_weight": 3.0}),
    ],
)
def test_the_archives_kept_weights_are_the_selection_weights_bit_for_bit(
    env_id, settings, monkeypatch
):
    """`ArchiveWeights` keeps `GoExplore.weights` entry by entry: at every episode of a run,
    its cumulative is the one `weights` over the whole archive gives, exactly."""
    from carrt.planners import go_explore

    base = OmegaConf.to_container(make_cfg("planner=go_explore").planner, resolve=True)
    base.pop("_target_"), base.pop("name")
    planner = GoExplore(**{**base, **settings})
    checked = []

    class Checked(go_explore.ArchiveWeights):
        def cumulative(self):
            got = super().cumulative()
            terms = [
                np.array(x, dtype=np.float64)
                for x in (self.seen, self.chosen, self.since_new, self.missing, self.level)
            ]
            w = planner.weights(*terms, np.array(self.doors, dtype=np.float64))
            want = np.cumsum(w * self._live[: len(self.seen)])
            assert np.array_equal(got, want), (got, want)
            checked.append(len(self.seen))
            return got

    monkeypatch.setattr(go_explore, "ArchiveWeights", Checked)
    result = planner.explore(Problem.make(env_id, 0), np.random.default_rng(1), 3000, False)
    assert len(checked) == result.extras["episodes"] and max(checked) > 20


def test_a_better_state_replaces_a_cells_a_higher_score_first_then_a_shorter_trajectory():
    assert better(3, 50, 2, 10)  # a door more open beats a shorter way
    assert better(2, 9, 2, 10)
    assert not better(2, 10, 2, 10)
    assert not better(1, 1, 2, 10)


def test_bad_selection_terms_are_named():
    with pytest.raises(ValueError, match="seen"):
        GoExplore(seen=(0.1,))
    with pytest.raises(ValueError, match="neighbour_weight"):
        GoExplore(neighbour_weight=-1)
    with pytest.raises(ValueError, match="low_level_weight"):
        GoExplore(low_level_weight=-0.5)
    with pytest.raises(ValueError, match="repeat_prob"):
        GoExplore(repeat_prob=1.0)
    with pytest.raises(ValueError, match=r"doors='some'.*'none', 'adjacent', 'all'"):
        GoExplore(doors="some")


def test_a_cell_is_position_carried_object_and_the_doors_it_holds_not_direction():
    problem = Problem.make("CARRT/CascadingLockDoor-v0", 0)
    x, y, d, codes = problem.start
    key = next(i for i, obj in enumerate(problem.sim.objects) if obj.can_pickup())
    carried = list(codes)
    carried[key] = LOC_CARRIED << STATE_BITS
    carried = tuple(carried)
    every = CellAbstraction(problem, "all")
    assert every.doors  # the MultiLockDoors are doors
    assert every.context(codes, x, y) == (tuple(codes[i] for i in every.doors), -1)
    # carrying an object changes the cell; the direction is not in it
    assert every.context(carried, x, y)[1] == key
    assert CellAbstraction(problem, "none").context(codes, x, y) == ((), -1)
    # adjacent: a door's state only in the cells next to it
    near = CellAbstraction(problem, "adjacent")
    door = every.doors[0]
    where = (codes[door] >> STATE_BITS) - LOC_GRID
    dx, dy = where % problem.sim.width, where // problem.sim.width
    assert near.context(codes, dx, dy - 1) == ((codes[door],), -1)
    assert near.context(codes, dx + 3, dy - 3) == ((), -1)


def test_a_states_score_counts_doors_opened_locks_opened_and_an_object_carried():
    """The score (the better state of a cell) counts every progress; the level (the selection's
    level term) only the locks opened, which no action undoes."""
    problem = Problem.make("CARRT/CascadingLockDoor-v0", 0)
    cells = CellAbstraction(problem, "none")
    codes = problem.start[3]
    assert cells.score(codes) == cells.level(codes) == 0
    key = next(i for i, obj in enumerate(problem.sim.objects) if obj.can_pickup())
    carried = list(codes)
    carried[key] = LOC_CARRIED << STATE_BITS
    assert cells.score(tuple(carried)) == 1 and cells.level(tuple(carried)) == 0
    # one lock of the first MultiLockDoor opened, then all of them and the door swung open
    door = CellAbstraction(problem, "all").doors[0]
    state = codes[door] & STATE_MASK
    locks = (state & ~MultiLockDoor.STAYS_OPEN) >> 1
    assert locks, "the first door starts locked"
    lowest = locks & -locks
    one_open = list(codes)
    one_open[door] = codes[door] - (lowest << 1)
    assert cells.score(tuple(one_open)) == cells.level(tuple(one_open)) == 1
    swung = list(codes)
    swung[door] = (codes[door] >> STATE_BITS << STATE_BITS) | (state & MultiLockDoor.STAYS_OPEN)
    n = bin(locks).count("1")
    assert cells.score(tuple(swung)) == n + 1 and cells.level(tuple(swung)) == n
    # minigrid's own doors: a point of score when open, no level (closing undoes it)
    dual = Problem.make("CARRT/DualHallway-v0", 0)
    plain = CellAbstraction(dual, "all")
    first = plain.doors[0]
    opened = list(dual.start[3])
    opened[first] = opened[first] >> STATE_BITS << STATE_BITS  # state 0: open
    assert plain.score(dual.start[3]) == 0 and plain.score(tuple(opened)) == 1
    assert plain.level(tuple(opened)) == 0
    # where the doors are: every door's position, and from a position the doors one step away
    assert len(plain.door_positions) == len(plain.doors)
    dx, dy = next(iter(plain.door_positions))
    assert (dx, dy) in plain.doors_next_to(dx, dy - 1) and not plain.doors_next_to(dx, dy - 3)


def test_the_door_bonus_makes_go_explore_pass_the_doors_the_neighbour_term_alone_misses():
    """On Distractors the doors in the middle wall lead nowhere: carrt's variant without its
    door weight cannot tell their positions from walls, door_weight can (calibration instances,
    not a sweep's)."""
    plain = with_door = 0
    for instance in range(3000, 3010):
        problem = Problem.make("CARRT/DualHallwayDistractors-v0", instance)
        for weight in (0.0, 30.0):
            result = GoExplore(
                explore_steps=8,
                weights=[0.15, 0.15, 0.4, 0.1, 0.05, 0.15, 0.0],
                repeat_prob=0.0,
                low_level_weight=0.01,
                door_weight=weight,
            ).explore(problem, np.random.default_rng(instance), 20000)
            found = result.saturated_at is not None
            plain, with_door = plain + (found and not weight), with_door + (found and weight > 0)
    assert with_door > plain


@pytest.mark.parametrize("make", [Frontier, lambda: GoExplore(explore_steps=8), ca_go_explore])
def test_determinism_by_seed(dual_hallway, make):
    a = make().explore(dual_hallway, np.random.default_rng(3), 3000)
    b = make().explore(dual_hallway, np.random.default_rng(3), 3000)
    c = make().explore(dual_hallway, np.random.default_rng(4), 3000)
    assert a.discoveries == b.discoveries and a.iterations == b.iterations
    assert a.discoveries != c.discoveries


def test_frontier_never_tries_a_state_action_pair_twice(dual_hallway):
    """Untried actions first: a step from a state always gives the same state, so Frontier
    never repeats one, and its first step from the start moves the agent if it can."""
    sim = dual_hallway.sim
    tried: list = []
    original = sim.step

    def step(action: int) -> bool:
        tried.append((sim.snapshot(), action))
        return original(action)

    sim.step = step
    try:
        result = Frontier().explore(dual_hallway, np.random.default_rng(0), 20000)
    finally:
        del sim.step
    assert len(tried) == result.iterations
    assert len(set(tried)) == len(tried)
    assert result.saturated_at is not None and result.saturated_at < 2000
    x, y, d, _ = dual_hallway.start
    assert (
        tried[0][1] == FORWARD
        or sim.cells[(y + (d == 1) - (d == 3)) * sim.width + x + (d == 0) - (d == 2)] is not None
    )


class Recorder:
    """A bug monitor that keeps every state it is shown and the path to some of them."""

    def __init__(self, done_after: int | None = None) -> None:
        self.checked: list = []
        self.done_after = done_after

    def check(self, state, iteration, path) -> bool:
        if len(self.checked) % 5 == 0:
            self.checked.append((state, path()))
        else:
            self.checked.append((state, None))
        # "every planted bug found" after done_after checks
        return self.done_after is not None and len(self.checked) >= self.done_after

    @property
    def done(self) -> bool:  # (the monitor's contract: every bug found, at any time)
        return self.done_after is not None and len(self.checked) >= self.done_after

    def crashed(self, iteration, path) -> bool:  # no crash on an unbugged map
        raise AssertionError("no step crashes on an unbugged map")


@pytest.mark.parametrize("make", [Frontier, lambda: GoExplore(explore_steps=8), ca_go_explore])
def test_the_monitor_gets_every_new_state_with_its_exact_path(make):
    problem = Problem.make("CARRT/CascadingLockDoor-v0", 0)
    problem.monitor = Recorder()
    result = make().explore(problem, np.random.default_rng(0), 4000)
    checked = problem.monitor.checked
    assert len(checked) >= result.tree_size - 1
    sim = problem.sim
    replayed = 0
    for state, path in checked:
        if path is None:
            continue
        sim.restore(problem.start)
        for action in path:
            sim.step(action)
        assert sim.snapshot() == state
        replayed += 1
    assert replayed > 5


@pytest.mark.parametrize("make", [Frontier, lambda: GoExplore(explore_steps=8), ca_go_explore])
def test_a_run_with_a_monitor_stops_when_every_bug_is_found_not_at_saturation(dual_hallway, make):
    dual_hallway.monitor = Recorder(done_after=50)
    try:
        result = make().explore(dual_hallway, np.random.default_rng(0), 20000)
    finally:
        dual_hallway.monitor = None
    assert len(result.discoveries) < 213 and result.iterations < 20000
    long = Recorder(done_after=10**9)
    problem = Problem.make("CARRT/DualHallway-v0", 0)
    problem.monitor = long
    result = Frontier().explore(problem, np.random.default_rng(0), 3000)
    assert result.saturated_at is not None and result.iterations > result.saturated_at


def make_cfg(*overrides: str, return_hydra_config: bool = False):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose(
            config_name="config",
            overrides=["progress=false", f"models_dir={MODELS}", *overrides],
            return_hydra_config=return_hydra_config,
        )


def test_the_stock_figure_sweeps_every_planner_over_eight_stock_envs():
    cfg = make_cfg("+figure=stock", "scale=smoke", return_hydra_config=True)
    params = cfg.hydra.sweeper.params
    ids = params["env.id"].split(",")
    assert len(ids) == 8 and all(i.startswith("MiniGrid-") for i in ids)
    planners = set(params.planner.split(","))
    assert planners == {
        "rrt",
        "weighted_rrt",
        "ca_rrt",
        "go_explore",
        "go_explore_ref_montezuma",
        "go_explore_ref_pitfall",
        "go_explore_ref_downscaled",
        "ca_go_explore",
        "frontier",
        "ca_frontier",
        "oracle",
    }
    assert cfg.env.name == "minigrid" and cfg.demo.name == "dual_hallway"
    assert cfg.budget == 5000  # its own budget (the Makefile passes the same)
    assert cfg.hydra.sweep.dir == "outputs/experiments/smoke/stock"
    assert cfg.hydra.sweep.subdir == f"{cfg.env.id}/{cfg.planner.name}/seed={cfg.seed}"


@pytest.mark.parametrize("planner", ["frontier", "ca_frontier", "go_explore", "ca_go_explore"])
def test_the_new_planners_run_through_the_runner(tmp_path, planner):
    record = run(make_cfg(f"planner={planner}", "budget=500", "env=sideways"), tmp_path)
    assert record["planner"] == planner and record["iterations"] <= 500
    assert record["positions_found"] > 1
