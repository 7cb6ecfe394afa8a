"""The shortcuts behind Frontier's and CA-Frontier's speed give the numbers of the long way:
a prior's weights for some actions without its whole cumulative, a view's signature from the
per-codes table of its objects (and from a state the Simulator is not at), integer heap keys."""

from __future__ import annotations

from pathlib import Path

import hydra
import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from hypothesis import given, settings
from hypothesis import strategies as st

from carrt.planners import FixedPrior, Frontier, LaplaceSmoothing, NoSmoothing, Prior, Problem
from carrt.state import N_ACTIONS
from carrt.view import FirstPersonView

CONF = Path(__file__).resolve().parents[1] / "conf"
HAND = [0.15, 0.15, 0.40, 0.10, 0.05, 0.15, 0.0]


def generic_weights(prior: Prior, node, state, iteration: int, actions) -> list[float]:
    """The long way: `Prior.action_weights`, from the whole cumulative."""
    return Prior.action_weights(prior, node, state, iteration, actions)


@settings(max_examples=200, deadline=None)
@given(
    probs=st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7).filter(lambda p: sum(p) > 0.01),
    iteration=st.integers(0, 60_000),
    actions=st.lists(st.integers(0, N_ACTIONS - 1), max_size=N_ACTIONS, unique=True),
)
def test_a_smoothings_action_weights_are_differences_of_its_cumulative_bit_for_bit(
    probs, iteration, actions
):
    total = sum(probs)
    cum = list(np.cumsum([p / total for p in probs]))
    cum[-1] = 1.0
    for smoothing in (LaplaceSmoothing(0.1, 1e-5, 0.5), LaplaceSmoothing(0.1, 1e-3), NoSmoothing()):
        smoothed = smoothing.smooth(cum, iteration)
        got = smoothing.action_weights(cum, iteration, actions)
        if smoothed is None:  # past the cutoff: neither gives probabilities
            assert got is None
            continue
        want = [smoothed[a] - (smoothed[a - 1] if a > 0 else 0.0) for a in actions]
        assert got == want  # exactly: Frontier's Gumbel keys, and so its order, rest on them


def test_a_fixed_priors_action_weights_are_its_hand_weights():
    prior = FixedPrior(HAND)
    got = prior.action_weights(None, None, 0, [2, 0, 6])
    assert got == pytest.approx([0.40, 0.15, 0.0])
    assert got == generic_weights(prior, None, None, 0, [2, 0, 6])


@pytest.fixture(scope="module")
def ca_frontier():
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["planner=ca_frontier", "env=dual_hallway"])
    return hydra.utils.instantiate(cfg.planner, _convert_="all")


def tree_states(problem: Problem, budget: int) -> list:
    """The states of a Frontier run, in the order it met them."""
    sim, states, seen = problem.sim, [], set()
    snapshot = sim.snapshot

    def record():
        state = snapshot()
        if state not in seen:
            seen.add(state)
            states.append(state)
        return state

    sim.snapshot = record
    try:
        Frontier().explore(problem, np.random.default_rng(0), budget, stop_at_saturation=False)
    finally:
        del sim.snapshot
    return states


def test_the_cloned_priors_action_weights_are_the_cumulatives_differences(ca_frontier):
    prior = ca_frontier.prior
    problem = Problem.make("CARRT/DualHallway-v0", 0)
    states = tree_states(problem, 1500)
    prior.start(problem)
    switch = prior.smoothing.switch_at()
    actions = [0, 1, 2, 3, 4, 5, 6]
    for k, state in enumerate(states):
        problem.sim.restore(state)
        # before the switch (the network's probabilities, smoothed) and past it (the hand's)
        for iteration in (0, k, int(switch) - 1, int(switch), int(switch) + 10 * k):
            got = prior.action_weights(None, state, iteration, actions[k % 7 :])
            assert got == generic_weights(prior, None, state, iteration, actions[k % 7 :])


def test_a_views_signature_does_not_depend_on_what_the_view_met_before():
    problem = Problem.make("CARRT/DualHallway-v0", 1)
    states = tree_states(problem, 3000)
    assert len({s[3] for s in states}) > 1  # states whose objects differ
    sim = problem.sim
    warm = FirstPersonView(sim)
    order = np.random.default_rng(0).permutation(len(states))
    for index in order:
        sim.restore(states[index])
        warm.signature()
    for index in order[::-1]:
        sim.restore(states[index])
        assert warm.signature() == FirstPersonView(sim).signature()
    # a state's signature given the state, wherever the Simulator stands
    sim.restore(problem.start)
    for index in order[:500]:
        state = states[index]
        got = warm.signature(state)
        sim.restore(state)
        assert got == FirstPersonView(sim).signature()
        sim.restore(states[order[0]])


def test_numpys_uniform_draws_are_multiples_of_two_to_the_minus_53():
    """What Frontier's integer heap entries rest on (carrt.planners.frontier.TWO_53): u * 2**53
    is an integer, so that the integers order the pairs as the draws do."""
    from carrt.planners.frontier import TWO_53

    for seed in range(5):
        for u in np.random.default_rng(seed).random(10_000).tolist():
            scaled = u * TWO_53
            assert scaled == int(scaled) and 0 <= int(scaled) < 1 << 53


@settings(max_examples=300, deadline=None)
@given(
    a=st.floats(allow_nan=False),
    b=st.floats(allow_nan=False),
)
def test_ordered_integers_order_as_their_floats(a, b):
    """What Frontier's integer heap entries with a prior rest on (frontier.ordered)."""
    from carrt.planners.frontier import ordered

    assert (ordered(a) < ordered(b)) == (a < b)
    assert (ordered(a) == ordered(b)) == (a == b)


def test_ordered_integers_on_the_edges():
    from carrt.planners.frontier import ordered

    edges = [-np.inf, -1e300, -2.0, -1.0, -5e-324, -0.0, 0.0, 5e-324, 1e-300, 1.0, 2.0, np.inf]
    got = [ordered(x) for x in edges]
    assert got == sorted(got)
    assert ordered(-0.0) == ordered(0.0)
    assert len(set(got)) == len(edges) - 1  # every float apart, but the two zeros
