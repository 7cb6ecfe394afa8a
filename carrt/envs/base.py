"""Shared ground of the paper's environments: exploration semantics on top of `MiniGridEnv`."""

from __future__ import annotations

from minigrid.core.mission import MissionSpace
from minigrid.minigrid_env import MiniGridEnv

from carrt.checks import integer
from carrt.objects import BoundedGrid

# The planner's budget ends an exploration, never the environment: minigrid truncates at
# max_steps, so it is set far beyond any budget.
EXPLORATION_MAX_STEPS = 10**9


def _mission() -> str:
    # in minigrid's vocabulary, so that DictObservationSpaceWrapper can encode it
    return "traverse the maze"


class ExplorationEnv(MiniGridEnv):
    """A `MiniGridEnv` for state-space exploration.

    No episode ends on reaching a door or a room, rewards are always 0 and the outside of the
    grid reads as wall. Subclasses build their map in `_gen_grid` with
    `self._new_grid(width, height)` in place of `Grid(width, height)`: a `BoundedGrid`, which
    also draws carrt's objects by their full state (a MultiLockDoor's remaining locks).
    """

    def __init__(self, width: int, height: int, max_steps: int = EXPLORATION_MAX_STEPS, **kwargs):
        super().__init__(
            mission_space=MissionSpace(mission_func=_mission),
            width=width,
            height=height,
            max_steps=max_steps,
            **kwargs,
        )

    def _new_grid(self, width: int, height: int) -> BoundedGrid:
        self.grid = BoundedGrid(width, height)
        self.mission = _mission()
        return self.grid


def check_range(name: str, value: int, low: int, high: int | None = None) -> int:
    """Validate an integer parameter, naming it and its valid range when it is out of range."""
    integer(name, value)
    if value < low or (high is not None and value > high):
        valid = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise ValueError(f"{name}={value} is out of range: valid values are {valid}")
    return value
