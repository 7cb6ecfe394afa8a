"""What a planner asks of a game: a few verbs (ALE's `ALEInterface`, OMPL's `StateSpace`).

A planner knows no more of minigrid or Atari than OMPL's RRT knows of a robot arm. It is handed
a `Problem` (carrt.planners.base) whose `sim` is a `Game`, and it asks that game for:

- **actions**: `n_actions`, the actions being the ints 0..n_actions-1 (`action_names` names
  them);
- **snapshot / restore**: `snapshot()` gives the current state, `restore(state)` makes it
  current again, exactly (the whole game: a restored state steps as the original did);
- **step**: `step(action) -> bool`, one action (an iteration's expansion), True when the state
  it reaches is terminal (the game is over, or a life was lost where the game ends an attempt
  there): a planner never expands a terminal state. `steps` counts every step ever taken, and
  `frames` the emulator frames they cost (a minigrid step is one frame);
- **position**: a state is a tuple whose first two fields are its position `(x, y)` in the
  sampling box `[0, width) x [0, height)`, RRT's sampler's plane (minigrid: the agent's cell;
  Montezuma: the player's pixel in the level's pyramid of rooms);
- **cell**: `cell(state)`, the coverage unit, hashable: what "found" counts (minigrid: the
  position; Atari: a Go-Explore cell, `carrt.games.cells`);
- **view**: `first_person_view()`, the image a cloned policy reads of the current state
  (minigrid: the agent's 56x56 point of view; Montezuma: the frame's 56x56 window around the
  player, found from RAM; a game without one raises `NoView`);
- **ground truth** (optional): `ground_truth()`, every reachable cell, or None when the game
  cannot say (then a run has no saturation: it reports its coverage at the budget, and its
  curve);
- **kind**: `kind`, the game family ("minigrid", "atari") a planner states its support for.

Go-Explore on a game beyond minigrid asks three more (`carrt.games.atari.AtariGame` gives them):

- **the current cell and score**: `current_cell()` and `current_score()`, the cell of the state
  the game stands at and the reward accumulated along the path to it, without the cost of a
  snapshot (an exploration asks them at every step and snapshots only the states it keeps);
- **the cell's parts**: `cell_parts`, what the selector reads of a cell, as Go-Explore's reads
  a domain-knowledge cell's fields (its level, the objects it holds, its place, its x and y
  bins, its neighbours: `carrt.games.cells.CellParts`), or None for a cell with no fields (a
  downscaled frame).

Two implementations: `carrt.games.minigrid.MinigridGame` (the Simulator, unchanged, with the
verbs it lacked) and `carrt.games.atari.AtariGame`. A new game is one file that answers these
verbs.

A planner that cannot run on a game says so in one line (`check_supports`): its `games`
attribute lists the kinds it runs on (a planner without one runs on minigrid only; its
`minigrid_only` says why, where it has a reason to give), `needs_ground_truth` marks one that
needs the ground truth (the oracle), and its `check_game(game)`, where it has one, refuses a
game it cannot take for another reason (Go-Explore: a cell of the wrong kind).
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any, Protocol, runtime_checkable

import numpy as np

MINIGRID, ATARI = "minigrid", "atari"
KINDS = (MINIGRID, ATARI)


class NoView(ValueError):
    """The game has no first-person view for a cloned policy."""


@runtime_checkable
class Game(Protocol):
    """The verbs above. `width`, `height` bound the positions; `steps`, `frames` count."""

    kind: str
    n_actions: int
    action_names: tuple[str, ...]
    steps: int
    width: float
    height: float

    @property
    def frames(self) -> int: ...

    def snapshot(self) -> Any: ...

    def restore(self, state: Any) -> None: ...

    def step(self, action: int) -> bool: ...

    def cell(self, state: Any) -> Hashable: ...

    def first_person_view(self) -> np.ndarray: ...

    def ground_truth(self) -> frozenset | None: ...


def kind_of(game: Any) -> str:
    """The game's family; a bare Simulator (built before the contract) is minigrid."""
    return getattr(game, "kind", MINIGRID)


def supported_games(planner: Any) -> tuple[str, ...]:
    games = getattr(planner, "games", (MINIGRID,))
    return tuple(games() if callable(games) else games)


def check_supports(planner: Any, game: Any, has_ground_truth: bool) -> None:
    """One ValueError line when `planner` cannot run on `game`: naming the planner, the game and
    the games it supports."""
    name = getattr(planner, "name", type(planner).__name__)
    kind = kind_of(game)
    games = supported_games(planner)
    if getattr(planner, "needs_ground_truth", False) and not has_ground_truth:
        raise ValueError(
            f"planner {name} needs the game's ground truth (every reachable cell), which "
            f"{getattr(game, 'env_id', kind)} does not have: it runs on minigrid games (whose "
            "ground truth carrt.reach searches)"
        )
    if kind not in games:
        why = getattr(planner, "minigrid_only", "")
        raise ValueError(
            f"planner {name} does not run on {kind} games (env {getattr(game, 'env_id', kind)}):"
            f" it supports {', '.join(games)}" + (f" ({why})" if why else "")
        )
    check = getattr(planner, "check_game", None)
    if check is not None:
        check(game)
