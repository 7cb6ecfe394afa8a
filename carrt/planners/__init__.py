"""Planners: the shared RRT loop and what configures it, Go-Explore, Frontier, and the oracle."""

from carrt.planners.base import ExplorationResult, Planner, Problem
from carrt.planners.ca_rrt import ca_rrt, ca_rrt_prior_only, ca_rrt_seed_only
from carrt.planners.frontier import Frontier, RolloutNodes, ca_frontier
from carrt.planners.go_explore import GoExplore, ca_go_explore
from carrt.planners.oracle import Oracle
from carrt.planners.priors import (
    ClonedPrior,
    FixedPrior,
    LaplaceSmoothing,
    NoSmoothing,
    PolicyPrior,
    Prior,
)
from carrt.planners.rrt import RRT
from carrt.planners.samplers import BoxSampler, Sampler
from carrt.planners.seeders import DemonstrationSeeder, RolloutSeeder, RootSeeder, Seeder
from carrt.planners.tree import NearestNeighbors, PositionIndex

__all__ = [
    "RRT",
    "BoxSampler",
    "ClonedPrior",
    "DemonstrationSeeder",
    "ExplorationResult",
    "FixedPrior",
    "Frontier",
    "GoExplore",
    "LaplaceSmoothing",
    "NearestNeighbors",
    "NoSmoothing",
    "Oracle",
    "Planner",
    "PolicyPrior",
    "PositionIndex",
    "Prior",
    "Problem",
    "RolloutNodes",
    "RolloutSeeder",
    "RootSeeder",
    "Sampler",
    "Seeder",
    "ca_frontier",
    "ca_go_explore",
    "ca_rrt",
    "ca_rrt_prior_only",
    "ca_rrt_seed_only",
]
