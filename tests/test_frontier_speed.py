"""The shortcuts behind Frontier's and CA-Frontier's speed give the numbers of the long way:
a prior's weights for some actions without its whole cumulative (the smoothing's own formula,
the same to rounding), a view's signature by its pose (and from a state the Simulator is not
at), integer heap keys."""

from __future__ import annotations

import math
from pathlib import Path

import hydra
import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from hypothesis import given, settings
from hypothesis import strategies as st

from carrt.bc.inference import on_grid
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
def test_a_smoothings_action_weights_are_the_papers_formula_and_its_cumulatives_differences(
    probs, iteration, actions
):
    # on the grid, as the cloned policy's probabilities are (carrt.bc.inference.on_grid)
    cum = list(np.cumsum(on_grid([p / sum(probs) for p in probs])))
    cum[-1] = 1.0
    raw = np.diff([0.0, *cum]).tolist()
    for smoothing in (LaplaceSmoothing(0.1, 1e-5, 0.5), LaplaceSmoothing(0.1, 1e-3), NoSmoothing()):
        smoothed = smoothing.smooth(cum, iteration)
        got = smoothing.action_weights(cum, iteration, actions)
        if smoothed is None:  # past the cutoff: neither gives probabilities
            assert got is None
            continue
        want = [smoothed[a] - (smoothed[a - 1] if a > 0 else 0.0) for a in actions]
        assert got == pytest.approx(want, rel=1e-12, abs=1e-15)
        if isinstance(smoothing, LaplaceSmoothing):  # Sec. IV-B: (p(a) + alpha) / (1 + 7 alpha)
            alpha = smoothing.alpha(iteration)
            assert got == [(raw[a] + alpha) / (1 + alpha * N_ACTIONS) for a in actions]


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


def test_the_cloned_priors_action_weights_are_its_cumulatives_differences(ca_frontier):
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
            want = generic_weights(prior, None, state, iteration, actions[k % 7 :])
            assert got == pytest.approx(want, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("kind", ["ClonedPrior", "StateClonedPrior"])
def test_the_functions_a_cloned_prior_binds_give_what_its_methods_give(ca_frontier, kind):
    """`start` binds the run's `action_weights`, `draw` and `draw_cloned`; asked in the same
    order, they give exactly what the methods give, by node and by state, before and past the
    switch, and the same counts."""
    from carrt.planners import priors

    base = ca_frontier.prior
    problem = Problem.make("CARRT/DualHallway-v0", 2)
    states = tree_states(problem, 1500)
    switch = int(base.smoothing.switch_at())
    rng = np.random.default_rng(0)
    asks = [
        (node, k, iteration, float(u))
        for k in range(len(states))
        for node, iteration, u in [
            (k, 0, rng.random()),
            (None, k, rng.random()),
            (k, switch + k, rng.random()),
            (None, switch - 1, rng.random()),
        ]
    ]
    answers, counts = [], []
    cls = getattr(priors, kind)
    known = base.policy.known()
    for bound in (True, False):
        base.policy.recall(known)  # the same views new to the policy, for the same counts
        prior = cls(base.policy, base.smoothing, base.fallback.weights)
        prior.start(problem)
        got = []
        for node, k, iteration, u in asks:
            state = states[k]
            if bound:
                weights, draw, cloned = prior.action_weights, prior.draw, prior.draw_cloned
            else:  # the methods themselves, past the instance's bound functions
                weights, draw, cloned = (
                    getattr(cls, name).__get__(prior)
                    for name in ("action_weights", "draw", "draw_cloned")
                )
            got.append(
                (
                    weights(node, state, iteration, [0, 2, 5, 6]),
                    draw(node, state, iteration, u),
                    cloned(node, state, iteration, u),
                )
            )
        answers.append(got)
        counts.append((prior.hits, prior.shared_hits, prior.misses))
    assert answers[0] == answers[1]
    assert counts[0] == counts[1] and counts[0][0] > 0
    assert len({draw for _, draw, _ in answers[0]}) > 2  # drawn, not one action throughout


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


@settings(max_examples=500, deadline=None)
@given(
    p=st.floats(2.0**-40, 1.0),
    q=st.floats(2.0**-40, 1.0),
    u=st.floats(0.0, 1.0, exclude_max=True),
    v=st.floats(0.0, 1.0, exclude_max=True),
)
def test_exponential_keys_order_as_their_ratios(p, q, u, v):
    """What CA-Frontier's integer heap entries rest on (frontier.exponential_key): the keys
    order two pairs as E / p does, exactly wherever E / p is at least 2**-12."""
    from carrt.planners.frontier import U_FLOOR, exponential_key

    e, f = -math.log(max(u, U_FLOOR)), -math.log(max(v, U_FLOOR))
    a, b = exponential_key(p, e), exponential_key(q, f)
    if min(e / p, f / q) >= 2.0**-12:
        assert (a < b) == (e / p < f / q) and (a == b) == (e / p == f / q)
    else:  # below, a grid of 2**-64: never out of order
        assert not (e / p < f / q and a > b)


def test_an_action_without_weight_comes_after_every_other():
    from carrt.planners.frontier import LAST, U_FLOOR, exponential_key

    largest = exponential_key(2.0**-899, -math.log(U_FLOOR))
    assert exponential_key(0.0, 1.0) == exponential_key(1e-300, 1.0) == LAST > largest


def test_the_smallest_exponential_key_is_a_draw_in_proportion_to_the_weights():
    """Each pair first in proportion to its probability (the module's docstring): the smallest
    of E_a / p_a over the actions a is a, with probability p_a / sum p."""
    from carrt.planners.frontier import exponential_key

    weights = [0.5, 0.3, 0.15, 0.05]
    rng = np.random.default_rng(0)
    n = 40_000
    firsts = np.zeros(len(weights))
    for row in -np.log(rng.random((n, len(weights)))):
        keys = [exponential_key(p, e) for p, e in zip(weights, row.tolist(), strict=True)]
        firsts[int(np.argmin(keys))] += 1
    # four standard errors of a share of n draws at most
    assert np.allclose(firsts / n, weights, atol=4 * np.sqrt(0.25 / n))
