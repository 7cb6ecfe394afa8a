"""CA-RRT (the paper, Sec. III): the shared RRT loop, seeded by rollouts of a policy cloned from
a first-person demonstration and guided by its smoothed action probabilities."""

from __future__ import annotations

from collections.abc import Sequence

from carrt.planners.priors import ClonedPrior
from carrt.planners.rrt import RRT
from carrt.planners.seeders import RolloutSeeder


def ca_rrt(
    policy,
    smoothing,
    fallback: Sequence[float],
    rollouts: int,
    rollout_steps: int,
    name: str = "ca_rrt",
) -> RRT:
    prior = ClonedPrior(policy, smoothing, fallback)
    return RRT(prior=prior, seeder=RolloutSeeder(prior, rollouts, rollout_steps), name=name)
