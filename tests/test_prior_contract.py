"""The prior's contract (carrt/planners/priors.py, docs/ARCHITECTURE.md): cloned draws are a
capability a prior's class declares (`PolicyPrior`), asked with isinstance before a run, never
probed on an instance."""

from __future__ import annotations

import numpy as np
import pytest

from carrt.planners import (
    ClonedPrior,
    FixedPrior,
    LaplaceSmoothing,
    PolicyPrior,
    Prior,
    Problem,
    RolloutNodes,
    RolloutSeeder,
)
from carrt.planners.base import Discoveries
from carrt.planners.priors import StateClonedPrior
from carrt.planners.tree import Tree
from carrt.state import FORWARD, LEFT

OURS = [1.0] * 7


class Sure:
    """A policy sure of one action, as carrt.bc.policy answers (cumulative cache by view)."""

    meta = {"checkpoint": "sure"}

    def __init__(self, action: int):
        self.cache: dict = {}
        self.probs = np.eye(7)[action].astype(np.float32)

    def of_signature(self, signature):
        return self.probs


class Lookalike(Prior):
    """Has a `draw_cloned`, but does not declare the capability."""

    def cumulative(self, node, state, iteration):
        return [1, 2, 3, 4, 5, 6, 7]

    def draw_cloned(self, node, state, iteration, u):
        return LEFT


@pytest.mark.parametrize("make", [RolloutSeeder, RolloutNodes])
@pytest.mark.parametrize("prior", [FixedPrior(OURS), Lookalike()])
def test_cloned_draws_from_a_prior_that_declares_none_are_refused(make, prior):
    with pytest.raises(ValueError) as refused:
        make(prior, 2, 3, draw="cloned")
    message = str(refused.value)
    name = type(prior).__name__
    assert f"not {name}" in message and "PolicyPrior" in message and "ClonedPrior" in message
    assert "rollout_prior=smoothed" in message  # the valid choice for this prior
    make(prior, 2, 3, draw="smoothed")  # its own draw: fine


def test_the_cloned_priors_declare_it_and_the_fixed_one_does_not():
    assert issubclass(ClonedPrior, PolicyPrior) and issubclass(StateClonedPrior, PolicyPrior)
    assert not issubclass(FixedPrior, PolicyPrior)
    assert issubclass(PolicyPrior, Prior)


def test_a_policy_prior_must_define_draw_cloned():
    with pytest.raises(TypeError, match="Half is a PolicyPrior: it must define draw_cloned"):

        class Half(PolicyPrior):
            def cumulative(self, node, state, iteration):
                return [1, 2, 3, 4, 5, 6, 7]


def test_a_prior_of_ones_own_that_declares_it_is_rolled_out_from_its_draw_cloned():
    calls = []

    class Forward(PolicyPrior):
        def cumulative(self, node, state, iteration):
            return [1, 2, 3, 4, 5, 6, 7]

        def draw_cloned(self, node, state, iteration, u):
            calls.append(node)
            return FORWARD

    problem = Problem.make("CARRT/DualHallway-v0", 1)
    tree = Tree()
    tree.add(problem.start, -1)
    RolloutSeeder(Forward(), 1, 4).seed(
        tree, problem, np.random.default_rng(0), Discoveries(problem.reachable)
    )
    assert len(calls) == 4


def test_start_binds_draw_cloned_and_the_seeder_takes_it_after_start():
    """`ClonedPrior.start` binds the run's `draw_cloned` on the instance (a closure over the
    run's tables); the class still says what the prior is, and the rollouts draw the bound one."""
    prior = ClonedPrior(Sure(LEFT), LaplaceSmoothing(), OURS)
    seeder = RolloutSeeder(prior, 2, 5)
    problem = Problem.make("CARRT/DualHallway-v0", 1)
    tree = Tree()
    tree.add(problem.start, -1)
    found = Discoveries(problem.reachable)
    seeder.seed(tree, problem, np.random.default_rng(0), found)
    assert "draw_cloned" in vars(prior) and isinstance(prior, PolicyPrior)
    # sure of "left", pi_BC's rollouts only turn on the spot: four headings, one position
    assert len(tree) == 4 and len(found) == 1
