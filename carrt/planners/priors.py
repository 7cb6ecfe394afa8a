"""Action priors: the distribution an RRT expansion draws its action from.

A prior gives cumulative weights over minigrid's seven actions for the node being expanded
(left, right, forward, pickup, drop, toggle, done); the loop draws one action from them.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import accumulate

from carrt.sim import N_ACTIONS, State

ACTION_NAMES = ("left", "right", "forward", "pickup", "drop", "toggle", "done")


def cumulative(weights: Sequence[float], name: str = "weights") -> list[float]:
    """Cumulative weights, validated: seven finite non-negative numbers, not all zero."""
    weights = [float(w) for w in weights]
    if len(weights) != N_ACTIONS:
        raise ValueError(
            f"{name} has {len(weights)} entries: it needs one per action {list(ACTION_NAMES)}"
        )
    bad = [w for w in weights if not (w >= 0.0 and w < float("inf"))]
    if bad or sum(weights) <= 0.0:
        raise ValueError(f"{name}={weights} must be finite, non-negative and not all zero")
    return list(accumulate(weights))


class FixedPrior:
    """The same weights at every node: uniform (vanilla RRT) or hand-crafted (weighted RRT)."""

    def __init__(self, weights: Sequence[float]):
        self.weights = [float(w) for w in weights]
        self._cum = cumulative(weights)

    def cumulative(self, node: int, state: State, iteration: int) -> list[float]:
        return self._cum

    @classmethod
    def uniform(cls) -> FixedPrior:
        return cls([1.0] * N_ACTIONS)
