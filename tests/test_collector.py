"""Every planner runs with the cyclic garbage collector paused (`collector_paused`), leaves it
as it found it, and leaves no cyclic garbage behind: what a run drops, reference counting
frees, so pausing the collector never holds memory past the run."""

from __future__ import annotations

import gc

import hydra
import numpy as np
import pytest

from carrt.bench import compose
from carrt.planners.base import collector_paused
from carrt.run import build_problem, resolved

PLANNERS = (
    "rrt",
    "weighted_rrt",
    "ca_rrt",
    "go_explore",
    "ca_go_explore",
    "frontier",
    "ca_frontier",
    "oracle",
)


def _run(planner: str, budget: int, bug: str = "all"):
    cfg = resolved(
        compose([f"planner={planner}", "env=dual_hallway", f"bug={bug}", "seed=0", "instance=0"])
    )
    explorer = hydra.utils.instantiate(cfg["planner"], _convert_="all")
    problem = build_problem(cfg)
    seen: list[bool] = []
    gc.collect()  # what composing the config left
    result = explorer.explore(
        problem,
        np.random.default_rng(0),
        budget,
        stop_at_saturation=False,
        progress=lambda done, found: seen.append(gc.isenabled()),
    )
    return problem, result, seen


@pytest.mark.parametrize("planner", PLANNERS)
def test_a_run_pauses_the_collector(planner):
    assert gc.isenabled()
    problem, result, seen = _run(planner, 3000)
    assert seen and not any(seen)  # paused throughout the run
    assert gc.isenabled()  # and resumed after it
    assert problem.sim.steps > 0


@pytest.mark.parametrize("planner", PLANNERS)
def test_a_run_leaves_no_cycles(planner):
    """Run with the collector off, before and after (a resumed collector would collect at the
    first allocation after the run, and hide the cycles from the count below)."""
    gc.disable()
    try:
        problem, result, _ = _run(planner, 3000)
        del result
        # the problem (its map, its bugs, the configs) is alive: whatever the collector finds
        # now is garbage the run made, in cycles, which only a collection would have freed
        assert gc.collect() == 0
        assert problem.sim.steps > 0
    finally:
        gc.enable()


def test_a_paused_collector_stays_paused():
    gc.disable()
    try:
        _run("frontier", 200, bug="none")
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_the_collector_resumes_when_the_run_raises():
    @collector_paused
    def explore():
        assert not gc.isenabled()
        raise RuntimeError("a bad step")

    with pytest.raises(RuntimeError, match="a bad step"):
        explore()
    assert gc.isenabled()
