"""What every planner is given and what it returns.

A planner never knows about Hydra, files or plots: it gets a `Problem` (a game on one instance,
behind the game contract of `carrt.games.contract`, and the ground truth only to know when it has
saturated), a random generator and a budget, and returns an `ExplorationResult`.
"""

from __future__ import annotations

import functools
import gc
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from carrt.checks import integer
from carrt.games.minigrid import MinigridGame
from carrt.reach import reachable_positions
from carrt.sim import Simulator
from carrt.state import Position, State, position

# called as progress(iterations_done, positions_found)
Progress = Callable[[int, int], None]
# an env at its start -> the positions reachable on it
GroundTruth = Callable[[gym.Env], frozenset[Position]]


@dataclass
class Problem:
    """One exploration problem: a game instance at its start state.

    `sim` is the game (`carrt.games.contract.Game`: on minigrid the Simulator); `cell` its
    coverage unit, what the discoveries count (minigrid: the position)."""

    sim: Simulator
    env_id: str
    instance: int
    # The ground truth is used only to stop at saturation and to report it, never to steer.
    reachable: frozenset[Position] | None = None
    # the start state, taken when the problem is made
    start: State | None = None
    # The planted bugs' detector (`carrt.bugs.Monitor`), None when the game has no bugs (then
    # detection costs nothing). The contract every planner keeps (docs/ARCHITECTURE.md):
    # `monitor.check(state, iteration, path)` on every new state it keeps, `monitor.crashed(
    # iteration, path)` when a step raises `carrt.sim.GameCrash`; `path` is a callable giving
    # the actions from `start` to that state. Both return True once every bug is found.
    monitor: Any = None
    # the coverage unit of a state (the contract's `cell`): the agent's position on minigrid
    cell: Callable[[Any], Hashable] = position

    def __post_init__(self) -> None:
        if self.start is None:
            self.start = self.sim.snapshot()

    def discoveries(self) -> Discoveries:
        """What a planner records its finds in: new positions against the ground truth."""
        return Discoveries(self.reachable)

    # -- a run's save (carrt.checkpoint) ----------------------------------------------------------

    def run_state(self) -> dict[str, Any]:
        """What the problem holds of a run, beside the planner's own (none on minigrid)."""
        return {}

    def resume(self, state: dict[str, Any]) -> None:
        """Put back a saved `run_state()`."""

    def externals(self) -> dict[str, Any]:
        """What the run's structures share with the problem's set-up, by name: not saved, the
        rerun's own put in its place."""
        return {}

    @classmethod
    def make(
        cls,
        env_id: str,
        instance: int,
        *,
        ground_truth: GroundTruth | None = reachable_positions,
        **kwargs: Any,
    ) -> Problem:
        """The problem of the env `env_id` (any gymnasium id of a MiniGridEnv, made with
        `kwargs`) on instance `instance` (minigrid's seed of the map), with its ground truth
        (`ground_truth(env)`: by default the exact search of `carrt.reach`; None for none).
        """
        sim = MinigridGame.make(env_id, instance, **kwargs)
        reachable = ground_truth(sim.env) if ground_truth is not None else None
        return cls(sim=sim, env_id=env_id, instance=instance, reachable=reachable)


@dataclass
class ExplorationResult:
    # (iteration, x, y) for every position the first time it is reached; seeding counts as
    # iteration 0 (the paper's convention: seeding steps are not iterations)
    discoveries: list[tuple[int, int, int]]
    iterations: int
    env_steps: int
    positions_seeded: int
    saturated_at: int | None
    tree_size: int
    extras: dict[str, Any] = field(default_factory=dict)

    @property
    def positions_found(self) -> int:
        return len(self.discoveries)


class Planner(Protocol):
    name: str

    def explore(
        self,
        problem: Problem,
        rng: np.random.Generator,
        budget: int,
        stop_at_saturation: bool = True,
        progress: Progress | None = None,
    ) -> ExplorationResult: ...


class Discoveries:
    """Newly reached positions with the iteration that reached them, and saturation."""

    def __init__(self, reachable: frozenset[Position] | None):
        self.total = len(reachable) if reachable is not None else None
        self.seen: set[Position] = set()
        self.rows: list[tuple[int, int, int]] = []
        self.saturated_at: int | None = None

    def record(self, position: Position, iteration: int) -> bool:
        """Record a visit; True when it saturates the map."""
        if position in self.seen:
            return False
        self.seen.add(position)
        self.rows.append((iteration, position[0], position[1]))
        if self.total is not None and len(self.seen) >= self.total and self.saturated_at is None:
            self.saturated_at = iteration
            return True
        return False

    @property
    def saturated(self) -> bool:
        return self.saturated_at is not None

    def __len__(self) -> int:
        return len(self.seen)


class CellDiscoveries(Discoveries):
    """Newly reached cells of a game without ground truth (an Atari game's, carrt.games.cells),
    each with the iteration that reached it: rows (iteration, cell). Never saturated: a run
    reports its coverage at the budget."""

    def __init__(self) -> None:
        super().__init__(None)

    def record(self, cell: Hashable, iteration: int) -> bool:
        if cell not in self.seen:
            self.seen.add(cell)
            self.rows.append((iteration, cell))
        return False


def collector_paused(explore: Callable) -> Callable:
    """An `explore` that runs with Python's cyclic garbage collector paused, as every planner's
    does.

    A run allocates containers at every iteration (states, nodes, heap entries) and keeps most
    of them to its end. The collector walks the young containers every few hundred allocations,
    and the older ones from time to time, looking for reference cycles, and a run's structures
    hold none: what a run drops, reference counting frees at once. So the walk is pure cost
    (`python -m carrt.bench --only collector` measures it). The collector resumes as it was
    when the run ends; the run has left it nothing to collect (tests/test_collector.py checks
    that, planner by planner, bugs planted), so pausing it holds no memory past the run.
    """

    @functools.wraps(explore)
    def paused(*args: Any, **kwargs: Any) -> ExplorationResult:
        if not gc.isenabled():
            return explore(*args, **kwargs)
        gc.disable()
        try:
            return explore(*args, **kwargs)
        finally:
            gc.enable()

    return paused


def check_budget(budget: int) -> int:
    return integer("budget", budget, minimum=0)
