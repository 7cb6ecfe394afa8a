"""The kinds of planted bug: the world objects that make them, where each one goes on a map,
and how each one shows.

Every bug is made of the game's own mechanics, so that carrt's `Simulator` (which steps through
the objects' own `can_overlap`, `can_pickup` and `toggle`) and minigrid's own `env.step` play it
identically, and `carrt.reach`, which searches through the Simulator, stays exact:

- `wall_gap`: one cell of the outer wall can be walked into (`GapWall`). The region behind it is
  out of the map's bounds, sealed by its edge: the agent stands inside the wall, where the
  designer never meant anyone to be. The grid reads its outside as wall (`BoundedGrid`), so the
  agent cannot leave the map further. Found when the agent stands in the gap.
- `softlock`: an invisible trap cell: the agent can walk onto it, and never off it (its open
  neighbours become invisible `Guard` tiles that refuse an agent standing on the trap). Placed
  only where the map's other cells stay connected around it, so that it changes no other
  cell's reachability. Found when a node stands on it.
- `key_skip`: a locked door that opens without its key when toggled from one side, facing one
  heading (`KeySkipDoor`): it swings open with its lock(s) still locked, which no legal move
  does. A map's locked door (a minigrid `Door` or carrt's `MultiLockDoor`) if it has one; on a
  map without one, one of its doors becomes a locked door whose key was never placed. Found
  when the door stands open while still locked: opened with no key for it.
- `crash`: a pickup that picks nothing up, at one cell facing one heading, raises
  `carrt.sim.GameCrash` (the Simulator's step and the bugged env's own minigrid `step`). Found
  when the step raises.

Placement draws from the run's seed (its own stream), among the cells the kind fits on this
instance, so 100 instances give 100 placements.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from minigrid.core.world_object import Door, Key, Wall, WorldObj

from carrt.objects import MultiLockDoor
from carrt.reach import reachable_positions
from carrt.sim import TERMINAL_TYPES, GameCrash
from carrt.state import DX, DY, PICKUP, STATE_MASK, Position, State

KINDS = ("wall_gap", "softlock", "key_skip", "crash")
HEADINGS = ("east", "south", "west", "north")  # minigrid's directions 0..3


class BugPlacementError(ValueError):
    """A bug kind that has no place on a map (no wall to open, no door to break)."""


# -- the objects -------------------------------------------------------------------------------


class GapWall(Wall):
    """A wall cell the agent walks into: looks and encodes as a wall, but does not block."""

    def can_overlap(self) -> bool:
        return True


class _Invisible(WorldObj):
    """A tile that looks, encodes and renders as an empty cell (minigrid's `empty`, colour 0,
    state 0: what `Grid.encode` writes for no object), so the player sees nothing."""

    def __init__(self) -> None:
        super().__init__("empty", "red")

    def render(self, img: np.ndarray) -> None:
        pass


class Trap(_Invisible):
    """The softlock cell: walked onto like a floor."""

    def can_overlap(self) -> bool:
        return True


class Guard(_Invisible):
    """An open neighbour of a softlock cell: passable, except to an agent standing on the trap.

    It reads the agent's position from the env, which both the Simulator and minigrid's `step`
    keep current when they ask whether the cell in front can be entered. (A deep copy of the env
    copies its guards with it, each then reading the copy.)"""

    def __init__(self, env: Any, trap: Position) -> None:
        super().__init__()
        self.env, self.trap = env, trap

    def can_overlap(self) -> bool:
        x, y = self.env.agent_pos
        return (int(x), int(y)) != self.trap


class KeySkipDoor(MultiLockDoor):
    """A locked door with the glitch: toggled facing `heading` by an agent carrying no key for
    it, it swings open with its locks still locked. Otherwise a MultiLockDoor (one lock of its
    own colour when it was a minigrid Door): a key of a locked colour opens that lock; an open
    door closes on a toggle."""

    def __init__(self, color: str, locks, heading: int):
        super().__init__(color, locks)
        self.heading = heading

    def toggle(self, env, pos) -> bool:
        if self.is_open:
            self.is_open = False
            return True
        if self.locks and int(env.agent_dir) == self.heading:
            key = env.carrying
            if not (isinstance(key, Key) and key.color in self.locks):
                self.is_open = True  # the glitch: open, still locked
                return True
        return super().toggle(env, pos)


def glitched(code: int) -> bool:
    """A KeySkipDoor's state code (MultiLockDoor's: closed bit, locks << 1): open and locked."""
    state = code & STATE_MASK
    return not state & 1 and state >> 1 != 0


# -- the bugs --------------------------------------------------------------------------------


@dataclass
class Bug:
    """One planted bug: what it is, where, and how it shows (on a Simulator state and on a
    minigrid env, the replay's)."""

    kind: str
    name: str
    description: str
    cells: list[Position]
    heading: int | None = None
    region: frozenset[Position] = field(default_factory=frozenset)
    slot: int | None = None  # a key_skip door's slot in the Simulator's codes (bound later)

    @property
    def tag(self) -> str:
        where = ",".join(f"{x}:{y}" for x, y in self.cells)
        return f"{self.kind}@{where}" + (f">{self.heading}" if self.heading is not None else "")

    def bind(self, sim: Any) -> None:
        """Bind to the Simulator whose states `shows` reads."""
        if self.kind == "key_skip":
            x, y = self.cells[0]
            self.slot = sim.slot(sim.cells[y * sim.width + x])

    def shows(self, state: State) -> bool:
        """Whether the bug shows in a Simulator state (crashes show by raising, not in a state)."""
        if self.kind == "key_skip":
            return glitched(state[3][self.slot])
        if self.kind == "crash":
            return False
        return (state[0], state[1]) in self.region

    def shows_env(self, env: Any) -> bool:
        """The same, read from a minigrid env (its unwrapped MiniGridEnv)."""
        if self.kind == "key_skip":
            door = env.grid.get(*self.cells[0])
            return isinstance(door, KeySkipDoor) and door.is_open and bool(door.locks)
        if self.kind == "crash":
            return False
        return (int(env.agent_pos[0]), int(env.agent_pos[1])) in self.region

    def entry(self) -> dict[str, Any]:
        """What the run record says of it (found_at and actions come from the monitor)."""
        out: dict[str, Any] = {
            "name": self.name,
            "kind": self.kind,
            "description": self.description,
            "cells": [list(c) for c in self.cells],
        }
        if self.heading is not None:
            out["heading"] = HEADINGS[self.heading]
        return out


# -- placement ---------------------------------------------------------------------------------


def _neighbours(env, x: int, y: int):
    for d in range(4):
        nx, ny = x + DX[d], y + DY[d]
        if 0 <= nx < env.grid.width and 0 <= ny < env.grid.height:
            yield d, nx, ny


def _where(env_name: str, kind: str, why: str) -> BugPlacementError:
    return BugPlacementError(
        f"bug {kind!r} cannot be placed on {env_name}: {why}; choose another bug for this map "
        f"(bug=none or one of {', '.join(KINDS)})"
    )


def place_wall_gap(env, rng, reachable, env_name: str) -> Bug:
    grid = env.grid
    w, h = grid.width, grid.height
    candidates = []
    for y in range(h):
        for x in range(w):
            edge = x in (0, w - 1) or y in (0, h - 1)
            corner = x in (0, w - 1) and y in (0, h - 1)
            if not edge or corner or type(grid.get(x, y)) is not Wall:
                continue
            if any((nx, ny) in reachable for _, nx, ny in _neighbours(env, x, y)):
                candidates.append((x, y))
    if not candidates:
        raise _where(env_name, "wall_gap", "no outer wall cell borders a reachable cell")
    x, y = candidates[int(rng.integers(len(candidates)))]
    grid.set(x, y, GapWall())
    return Bug(
        "wall_gap",
        "wall_gap",
        f"a gap in the outer wall at ({x}, {y}): the agent walks into the wall, out of the "
        "map's bounds",
        [(x, y)],
        region=frozenset({(x, y)}),
    )


# the 8 neighbours in order around the cell, the 4 sides at even places
_RING = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))


def _ring_connected(grid, x: int, y: int) -> bool:
    """Whether the empty 4-neighbours of (x, y) stay connected through the empty cells of its
    8-neighbourhood when (x, y) itself is taken away: then no route needs the cell."""
    ring = [(x + dx, y + dy) for dx, dy in _RING]
    inside = [0 <= i < grid.width and 0 <= j < grid.height for i, j in ring]
    free = [ok and grid.get(i, j) is None for ok, (i, j) in zip(inside, ring, strict=True)]
    side = [k for k in (0, 2, 4, 6) if free[k]]
    if not side:
        return False
    # walk the ring from the first open side both ways through free cells
    reached = {side[0]}
    for step in (1, -1):
        k = side[0]
        while True:
            k = (k + step) % 8
            if not free[k] or k in reached:
                break
            reached.add(k)
    return all(k in reached for k in side)


def place_softlock(env, rng, reachable, env_name: str) -> Bug:
    grid = env.grid
    start = (int(env.agent_pos[0]), int(env.agent_pos[1]))
    candidates = []
    for x, y in sorted(reachable):
        if (x, y) == start or grid.get(x, y) is not None:
            continue
        around = [grid.get(nx, ny) for _, nx, ny in _neighbours(env, x, y)]
        if len(around) < 4 or not all(o is None or type(o) is Wall for o in around):
            continue
        if _ring_connected(grid, x, y):
            candidates.append((x, y))
    if not candidates:
        raise _where(
            env_name,
            "softlock",
            "no reachable empty cell with only floor and walls around it that the map can do "
            "without",
        )
    x, y = candidates[int(rng.integers(len(candidates)))]
    grid.set(x, y, Trap())
    for _, nx, ny in _neighbours(env, x, y):
        if grid.get(nx, ny) is None:
            grid.set(nx, ny, Guard(env, (x, y)))
    return Bug(
        "softlock",
        "softlock",
        f"a softlock at ({x}, {y}): the agent can walk onto this cell and never off it",
        [(x, y)],
        region=frozenset({(x, y)}),
    )


def _door_candidates(env, reachable) -> tuple[list, list]:
    grid = env.grid
    locked, other = [], []
    for y in range(1, grid.height - 1):
        for x in range(1, grid.width - 1):
            door = grid.get(x, y)
            if not isinstance(door, Door):
                continue
            for d in range(4):
                ax, ay = x - DX[d], y - DY[d]  # where the agent stands, facing d, to toggle it
                if (ax, ay) in reachable:
                    (locked if door.is_locked else other).append((x, y, d))
    return locked, other


def _reachable_without(env, x: int, y: int) -> frozenset[Position]:
    """The positions reachable with the door at (x, y) walled up: where the agent can get to
    stand before the glitch opens it. (`carrt.reach` searches a copy, and its cache is keyed by
    the map's contents, which then hold the wall.)"""
    door = env.grid.get(x, y)
    env.grid.set(x, y, Wall())
    try:
        return reachable_positions(env)
    finally:
        env.grid.set(x, y, door)


def place_key_skip(env, rng, reachable, env_name: str) -> Bug:
    """A locked door if the map has one; else a door that the bug locks (its key was never
    placed), on a side the agent can get to without passing that door."""
    grid = env.grid
    locked, other = _door_candidates(env, reachable)
    if not locked and not other:
        raise _where(env_name, "key_skip", "it has no door inside its outer wall to break")
    pool = locked or other
    without: dict[tuple[int, int], frozenset[Position]] = {}
    for index in rng.permutation(len(pool)).tolist():
        x, y, d = pool[index]
        # the glitch's side must be reachable without passing this door (opened with its key,
        # the door has no lock left to skip)
        if (x, y) not in without:
            without[x, y] = _reachable_without(env, x, y)
        if (x - DX[d], y - DY[d]) in without[x, y]:
            door = grid.get(x, y)
            locks = door.locks if isinstance(door, MultiLockDoor) else frozenset({door.color})
            bugged = KeySkipDoor(door.color, locks, d)
            bugged.init_pos = bugged.cur_pos = (x, y)
            grid.set(x, y, bugged)
            return Bug(
                "key_skip",
                "key_skip",
                f"the {door.color} door at ({x}, {y}), locked ({', '.join(sorted(locks))}), "
                f"opens without its key when toggled facing {HEADINGS[d]}",
                [(x, y)],
                heading=d,
            )
    raise _where(env_name, "key_skip", "no door's glitch side is reachable without the door")


def place_crash(env, rng, reachable, env_name: str) -> Bug:
    grid = env.grid
    cells = [
        (x, y)
        for x, y in sorted(reachable)
        if grid.get(x, y) is None or grid.get(x, y).type not in TERMINAL_TYPES
    ]
    if not cells:
        raise _where(env_name, "crash", "no cell to stand on")
    x, y = cells[int(rng.integers(len(cells)))]
    d = int(rng.integers(4))
    env.crash_at = (x, y, d)
    return Bug(
        "crash",
        "crash",
        f"a pickup that picks nothing up at ({x}, {y}) facing {HEADINGS[d]} crashes the game",
        [(x, y)],
        heading=d,
    )


PLACE = {
    "wall_gap": place_wall_gap,
    "softlock": place_softlock,
    "key_skip": place_key_skip,
    "crash": place_crash,
}


class BuggedResetError(ValueError):
    """A reset of a bugged env onto another instance than the one its bugs were planted on."""


def bugged_class(
    plain: type,
    bugs: list[Bug],
    instance: int | None = None,
    replant: Callable[[Any], list[Bug]] | None = None,
) -> type:
    """The class of a bugged env: `plain` whose own `step` raises the crash bug's GameCrash as
    the Simulator does, named after the bugs' placements, so that `carrt.reach`'s cache (keyed
    by the env's class name and grid) tells a bugged instance from the plain one.

    Its `reset` rebuilds the instance the bugs were planted on, bugs and all: `replant` places
    them again on the fresh map (from `_gen_grid`, so that the first observation and a human
    render show them), and must place the same bugs. `reset()` and `reset(seed=instance)` do
    that; a reset onto any other instance is refused (`BuggedResetError`): a bug's placement is
    drawn from a run's seed on the run's instance (both in its record, and apart: HS-RRT runs
    many seeds on one instance), so another instance has no placement of these bugs to take,
    and `bugs`, the class name and a Monitor bound to them would silently stop meaning the map.
    Without an `instance` (planted on an env whose instance nobody named) every reset is
    refused."""
    tags = [b.tag for b in bugs]
    name = f"{plain.__name__}[{';'.join(tags)}]"

    def step(self, action):
        crash = self.crash_at
        if crash is not None and action == PICKUP:
            x, y = int(self.agent_pos[0]), int(self.agent_pos[1])
            if (x, y, int(self.agent_dir)) == crash:
                front = self.grid.get(*self.front_pos)
                if not (front and front.can_pickup() and self.carrying is None):
                    raise GameCrash(f"the game crashed: pickup at {crash}")
        return plain.step(self, action)

    def reset(self, *, seed=None, options=None):
        if instance is None or replant is None:
            raise BuggedResetError(
                f"{name} cannot be reset: its bugs were planted without naming the instance it "
                "was reset on; plant with carrt.bugs.plant(env, kinds, seed, instance=...) or "
                "build it with carrt.bugs.make_env(config)"
            )
        if seed is not None and int(seed) != instance:
            raise BuggedResetError(
                f"reset(seed={seed}) of a bugged env refused: its bugs ({', '.join(tags)}) are "
                f"planted on instance {instance}; reset() or reset(seed={instance}) rebuilds "
                f"that instance with them; for instance {seed}'s, build another env: "
                f"carrt.bugs.make_env(config) with instance={seed} (and its seed)"
            )
        return plain.reset(self, seed=instance, options=options)

    def _gen_grid(self, width, height):
        plain._gen_grid(self, width, height)
        # What the first planting saw: the fresh map, empty hands, no crash yet, and the plain
        # class. `carrt.reach` keys its cache by the class name and the grid's encoding, in
        # which a bug's objects look like the plain ones (a gap like a wall, a trap like floor):
        # under the bugged name, this plain map would find the bugged map's positions.
        bugged = type(self)
        self.carrying = None
        self.crash_at = None
        self.__class__ = plain
        try:
            again = replant(self)
        finally:
            self.__class__ = bugged
        if [b.tag for b in again] != tags:
            raise RuntimeError(
                f"{name}: the reset placed {[b.tag for b in again]}, not its bugs: their "
                "placement must depend on the instance and the seed alone"
            )

    attrs = {
        "step": step,
        "reset": reset,
        "_gen_grid": _gen_grid,
        "crash_at": None,
        "bugs": (),
        "bug_instance": instance,
        "plain_class": plain,
    }
    return type(name, (plain,), {"__module__": plain.__module__, **attrs})


__all__ = [
    "HEADINGS",
    "KINDS",
    "PLACE",
    "Bug",
    "BugPlacementError",
    "BuggedResetError",
    "GapWall",
    "Guard",
    "KeySkipDoor",
    "Trap",
    "bugged_class",
    "glitched",
]
