"""Planners: the shared RRT loop and what configures it, Go-Explore, and the oracle."""

from carrt.planners.base import ExplorationResult, Planner, Problem
from carrt.planners.ca_rrt import ca_rrt
from carrt.planners.go_explore import GoExplore
from carrt.planners.oracle import Oracle
from carrt.planners.priors import ClonedPrior, FixedPrior, LaplaceSmoothing, NoSmoothing
from carrt.planners.rrt import RRT, RootSeeder
from carrt.planners.seeders import DemonstrationSeeder, RolloutSeeder

__all__ = [
    "RRT",
    "ClonedPrior",
    "LaplaceSmoothing",
    "NoSmoothing",
    "RolloutSeeder",
    "ca_rrt",
    "DemonstrationSeeder",
    "ExplorationResult",
    "FixedPrior",
    "GoExplore",
    "Oracle",
    "Planner",
    "Problem",
    "RootSeeder",
]
