"""CA-RRT (the paper, Sec. III): the shared RRT loop, seeded by rollouts of a policy cloned from
a first-person demonstration and guided by its smoothed action probabilities; and its two
halves as ablations, each a configuration of the same loop.

- `ca_rrt`: rollouts, then the cloned prior (the paper's Algorithm 1).
- `ca_rrt_seed_only`: rollouts, then the hand weights: what the seeding alone buys.
- `ca_rrt_prior_only`: the start state alone, then the cloned prior: what the prior alone buys.
"""

from __future__ import annotations

from collections.abc import Sequence

from carrt.games.weights import GameWeights
from carrt.planners.priors import ClonedPrior, FixedPrior
from carrt.planners.rrt import RRT
from carrt.planners.seeders import RolloutSeeder
from carrt.state import N_ACTIONS


def ca_rrt(
    policy,
    smoothing,
    fallback: Sequence[float],
    rollouts: int,
    rollout_steps: int,
    rollout_prior: str = "cloned",
    dedupe: bool = True,
    name: str = "ca_rrt",
) -> RRT:
    prior = ClonedPrior(policy, smoothing, fallback)
    seeder = RolloutSeeder(prior, rollouts, rollout_steps, draw=rollout_prior)
    return RRT(prior=prior, seeder=seeder, name=name, dedupe=dedupe)


def ca_rrt_seed_only(
    policy,
    smoothing,
    fallback: Sequence[float],
    rollouts: int,
    rollout_steps: int,
    rollout_prior: str = "cloned",
    dedupe: bool = True,
    name: str = "ca_rrt_seed_only",
) -> RRT:
    """CA-RRT's rollouts, then weighted RRT's loop (the hand weights from the first iteration)."""
    seeder = RolloutSeeder(
        ClonedPrior(policy, smoothing, fallback), rollouts, rollout_steps, draw=rollout_prior
    )
    # minigrid's 7 hand weights, or a game's (fitted to it by the loop, `rrt.fit_prior`)
    fixed = FixedPrior(fallback) if len(fallback) == N_ACTIONS else GameWeights(fallback)
    return RRT(prior=fixed, seeder=seeder, name=name, dedupe=dedupe)


def ca_rrt_prior_only(
    policy,
    smoothing,
    fallback: Sequence[float],
    dedupe: bool = True,
    name: str = "ca_rrt_prior_only",
) -> RRT:
    """CA-RRT's loop (the smoothed cloned prior, then the hand weights) from the start state
    alone: no rollouts."""
    return RRT(prior=ClonedPrior(policy, smoothing, fallback), name=name, dedupe=dedupe)
