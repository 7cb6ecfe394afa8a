"""Fixed action weights over any game's actions (weighted RRT's prior beyond minigrid).

`carrt.planners.FixedPrior` validates minigrid's 7 actions. On a game with other actions (the
ALE's 18), a planner config's `FixedPrior` is built as `GameWeights` (carrt.run): the same fixed
weights at every node, one per action of the game; uniform weights of another count (vanilla
RRT's 7 ones, conf/planner/rrt.yaml) stand for uniform over the game's actions (`fit`).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from itertools import accumulate

from carrt.planners.priors import Prior


class GameWeights(Prior):
    """The same weights at every node, one per action of the game."""

    def __init__(self, weights: Sequence[float]):
        weights = [float(w) for w in weights]
        if not weights or any(not (0.0 <= w < math.inf) for w in weights) or sum(weights) <= 0:
            raise ValueError(f"weights={weights} must be finite, non-negative and not all zero")
        self.weights = weights
        self._cum = list(accumulate(weights))
        self._total = self._cum[-1]

    def fit(self, n_actions: int, planner: str) -> GameWeights:
        """These weights over a game of `n_actions` actions (module docstring)."""
        if len(self.weights) == n_actions:
            return self
        if len(set(self.weights)) == 1:
            return GameWeights([1.0] * n_actions)
        raise ValueError(
            f"planner {planner}'s weights give {len(self.weights)} actions, and the game has "
            f"{n_actions}: choose weights with one per action (on Atari: weights=atari, "
            "conf/weights/atari.yaml)"
        )

    def cumulative(self, node=None, state=None, iteration: int = 0) -> list[float]:
        return self._cum

    def draw(self, node, state, iteration: int, u: float) -> int:
        return bisect_right(self._cum, u * self._total)
