"""Planners: the shared RRT loop and what configures it, Go-Explore, and the oracle."""

from carrt.planners.base import ExplorationResult, Planner, Problem
from carrt.planners.go_explore import GoExplore
from carrt.planners.oracle import Oracle
from carrt.planners.priors import FixedPrior
from carrt.planners.rrt import RRT, RootSeeder
from carrt.planners.seeders import DemonstrationSeeder

__all__ = [
    "RRT",
    "DemonstrationSeeder",
    "ExplorationResult",
    "FixedPrior",
    "GoExplore",
    "Oracle",
    "Planner",
    "Problem",
    "RootSeeder",
]
