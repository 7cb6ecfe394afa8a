"""Samplers: the random points an RRT grows towards (OMPL's `StateSampler`).

The RRT draws its uniform numbers in blocks (one numpy call per block, not one per number) and
hands a sampler the pairs meant for it; the sampler turns them into points of the map, all of
a block at once. Numbers in, points out, so that a run depends on its seed alone, whichever
sampler it uses.
"""

from __future__ import annotations

import numpy as np

from carrt.planners.base import Problem


class Sampler:
    """Turns pairs of uniform numbers into points (qx, qy) of the map's plane."""

    def start(self, problem: Problem) -> None:
        """Called once a run, before the first `sample`."""

    def sample(self, u: np.ndarray) -> np.ndarray:
        """One point (qx, qy) per row of `u`, an (n, 2) array of uniform numbers in [0, 1)."""
        raise NotImplementedError(f"{type(self).__name__} must define sample()")


class BoxSampler(Sampler):
    """Points uniform over the map's bounding box [0, width) x [0, height): Zhan et al.'s RRT
    and the paper's. Each cell's square gets the same share of the points."""

    def start(self, problem: Problem) -> None:
        self._scale = np.array((problem.sim.width, problem.sim.height), dtype=float)

    def sample(self, u: np.ndarray) -> np.ndarray:
        return u * self._scale
