"""The minigrid game: carrt's Simulator (carrt/sim.py), unchanged, with the contract's verbs it
lacked (`carrt.games.contract`).

The Simulator already snapshots, restores and steps, and its state `(x, y, direction, codes)`
already starts with its position; its sampling box is the grid (`width`, `height`). What this
adds is named, not computed anew: its actions are minigrid's 7, its cell is the agent's
position, a step is one frame, and its ground truth is `carrt.reach`'s exact search. Planners
keep calling the Simulator's own methods, so every minigrid record is what it was.
"""

from __future__ import annotations

from carrt.games.contract import MINIGRID
from carrt.reach import reachable_positions
from carrt.sim import Simulator
from carrt.state import ACTION_NAMES, N_ACTIONS, Position, State, position


class MinigridGame(Simulator):
    """A Simulator that answers the game contract."""

    kind = MINIGRID
    n_actions = N_ACTIONS
    action_names = ACTION_NAMES

    @property
    def frames(self) -> int:
        return self.steps

    @staticmethod
    def cell(state: State) -> Position:
        """minigrid's coverage unit: the agent's cell."""
        return position(state)

    def ground_truth(self) -> frozenset[Position]:
        return reachable_positions(self.env)

    # -- a run's save (carrt.checkpoint) ----------------------------------------------------------

    def run_state(self) -> dict:
        """What the game holds of a run beside its states: its step count and where it stands."""
        return {"steps": self.steps, "state": self.snapshot()}

    def resume(self, saved: dict) -> None:
        self.restore(saved["state"])
        self.steps = saved["steps"]

    @staticmethod
    def lineage(states: list) -> list:
        """A minigrid state holds no parent: nothing to order (carrt.checkpoint.lineage)."""
        return []
