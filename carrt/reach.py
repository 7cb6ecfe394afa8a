"""Exact ground truth: the positions reachable on an env's current instance.

"Exact" means: the set of agent positions that a full breadth-first search over `Simulator`
states reaches (`reachable_positions_bruteforce`). That search is too slow for the paper's maps
(on DualHallwayDistractors, doors open or closed multiply the states), so
`reachable_positions` searches a quotient of the state space that has the same positions:

1. The agent turns for free, so its direction does not matter: an abstract state holds the
   connected region of cells it can walk to, not a cell and a direction.
2. An unlocked door can always be opened from any cell that could walk into it, and opening it
   never blocks anything (nothing can be dropped onto a door cell, open or closed). So every
   unlocked door is taken as open, and its open/closed bit is dropped from the state.
3. What remains are the moves that change the world: picking up and dropping objects, and
   toggles that unlock a door or open a box. From an abstract state (region, objects) every such
   move from every cell of the region in every direction is applied through the `Simulator`
   itself, so the semantics are exactly the simulator's.

The search ends early once it has found every cell of an upper bound (every cell not walled off
by static objects), and it takes the abstract states with the fewest remaining locks first, so
that on lock-and-key maps the bound is reached long before every place to drop a key has been
tried. Both only change the order and the stopping point, never the answer.
"""

from __future__ import annotations

import copy
import functools
import heapq
import pickle
from collections import deque

import gymnasium as gym
from minigrid.core.world_object import Door

from carrt.objects import encode_full, encode_grid_full
from carrt.sim import TERMINAL_TYPES, Simulator, unwrap_minigrid
from carrt.state import (
    DROP,
    DX,
    DY,
    N_ACTIONS,
    PICKUP,
    STATE_MASK,
    TOGGLE,
    Position,
    State,
    position,
)

_CACHE: dict[tuple, frozenset[Position]] = {}
# minigrid's door state codes (MultiLockDoor keeps the same two for an unlocked door)
_DOOR_OPEN, _DOOR_CLOSED = 0, 1


def instance_key(env: gym.Env) -> tuple:
    """Identifies an instance's current state: the grid in the full encoding (a MultiLockDoor's
    remaining locks included), the agent, what it carries and what every box hides."""
    base = unwrap_minigrid(env)
    hidden = tuple(
        (i, encode_full(o.contains))
        for i, o in enumerate(base.grid.grid)
        if o is not None and o.contains
    )
    carrying = encode_full(base.carrying) if base.carrying is not None else None
    pos = (int(base.agent_pos[0]), int(base.agent_pos[1]))
    # the classes of the objects that encode alike but behave otherwise (a planted bug's gap
    # encodes as a wall, its trap as floor: carrt.bugs), so that a bugged and a plain map of the
    # same instance never share an entry
    kinds = tuple(
        (i, type(o).__qualname__)
        for i, o in enumerate(base.grid.grid)
        if o is not None and type(o).__module__.startswith("carrt.bugs")
    )
    return (
        type(base).__name__,
        kinds,
        # the cells the env ends the episode on (`Simulator.terminal_cells`)
        tuple(sorted(getattr(base, "terminal_positions", ()))),
        encode_grid_full(base.grid).tobytes(),
        pos,
        int(base.agent_dir),
        carrying,
        hidden,
    )


def reachable_positions(env: gym.Env) -> frozenset[Position]:
    """Every position the agent can reach from the env's current state (cached per instance).

    The env is not touched: the search runs on a copy.
    """
    key = instance_key(env)
    if key not in _CACHE:
        # A copy: restoring moves objects between cells, and a Simulator already built on the env
        # holds references to them (once per instance).
        sim = Simulator(_deep_copy(unwrap_minigrid(env)))
        _CACHE[key] = frozenset(_QuotientSearch(sim).run())
    return _CACHE[key]


def _deep_copy(env: gym.Env) -> gym.Env:
    """`copy.deepcopy(env)`: through pickle, which copies the same objects and the same
    references between them in C, at a fraction of deepcopy's cost (every map of a sweep pays
    it); deepcopy itself for an env pickle cannot take (a bugged env's class, made on the fly,
    has no name to be found by)."""
    try:
        return pickle.loads(pickle.dumps(env, pickle.HIGHEST_PROTOCOL))
    except (pickle.PicklingError, TypeError, AttributeError):
        return copy.deepcopy(env)


@functools.cache
def _neighbours(width: int, height: int) -> list[list[tuple[int, int]]]:
    """Per cell of a grid, (direction, cell) of each neighbour inside it (read, never changed:
    every map of a size shares them)."""
    return [
        [
            (d, (y + DY[d]) * width + x + DX[d])
            for d in range(4)
            if 0 <= x + DX[d] < width and 0 <= y + DY[d] < height
        ]
        for y in range(height)
        for x in range(width)
    ]


class _QuotientSearch:
    def __init__(self, sim: Simulator):
        self.sim = sim
        self.width, self.height = sim.width, sim.height
        self.cells = sim.cells  # live: restoring the sim moves objects
        self.neighbours = _neighbours(self.width, self.height)
        self.doors = [i for i, o in enumerate(sim.objects) if isinstance(o, Door)]

    def _normalize(self, objs: tuple[int, ...]) -> tuple[int, ...]:
        """Reduction 2: every unlocked door open."""
        if not any(objs[i] & STATE_MASK == _DOOR_CLOSED for i in self.doors):
            return objs
        codes = list(objs)
        for i in self.doors:
            if codes[i] & STATE_MASK == _DOOR_CLOSED:
                codes[i] = codes[i] & ~STATE_MASK | _DOOR_OPEN
        return tuple(codes)

    def _locks(self) -> int:
        total = 0
        for i in self.doors:
            door = self.sim.objects[i]
            locks = getattr(door, "locks", None)
            total += len(locks) if locks is not None else int(door.is_locked)
        return total

    def _region(self, start: int) -> tuple[list[int], list[int]]:
        """Cells the agent walks to from `start` (reduction 1), and the terminal ones among them."""
        cells, neighbours = self.cells, self.neighbours
        seen = {start}
        frontier = [start]
        walkable, terminal = [], []
        ends = self.sim.terminal_cells  # the env's own (the authors' final door)
        while frontier:
            i = frontier.pop()
            obj = cells[i]
            if i != start and ((obj is not None and obj.type in TERMINAL_TYPES) or i in ends):
                terminal.append(i)  # the game ends on it: reached, never left
                continue
            walkable.append(i)
            for _, j in neighbours[i]:
                if j not in seen:
                    other = cells[j]
                    if other is None or other.can_overlap():
                        seen.add(j)
                        frontier.append(j)
        return walkable, terminal

    def upper_bound(self, start: int) -> int:
        """Cells not walled off by static (untracked, never-passable) objects."""
        slot = self.sim.slot
        seen, frontier = {start}, [start]
        while frontier:
            i = frontier.pop()
            for _, j in self.neighbours[i]:
                obj = self.cells[j]
                if j not in seen and (obj is None or slot(obj) is not None or obj.can_overlap()):
                    seen.add(j)
                    frontier.append(j)
        return len(seen)

    def _moves(self, obj, carrying: bool) -> list[int]:
        """The world-changing actions worth trying on the cell in front (reduction 3)."""
        if obj is None:
            return [DROP] if carrying else []
        moves = []
        if obj.can_pickup() and not carrying:
            moves.append(PICKUP)
        # toggles that can change the world: not those of an unlocked door (open/closed is
        # dropped from the state); a box can be both picked up and opened
        if self.sim.slot(obj) is not None and not (isinstance(obj, Door) and not obj.is_locked):
            moves.append(TOGGLE)
        return moves

    def run(self) -> set[Position]:
        sim, width = self.sim, self.width
        x0, y0, _, objs0 = sim.snapshot()
        start_cell = y0 * width + x0
        bound = self.upper_bound(start_cell)
        objs0 = self._normalize(objs0)
        sim.restore((x0, y0, 0, objs0))
        order = 0
        heap = [(self._locks(), order, start_cell, objs0)]
        expanded: set[tuple[int, tuple[int, ...]]] = set()
        found: set[int] = set()
        while heap:
            _, _, cell, objs = heapq.heappop(heap)
            sim.restore((cell % width, cell // width, 0, objs))
            walkable, terminal = self._region(cell)
            key = (min(walkable), objs)
            if key in expanded:
                continue
            expanded.add(key)
            found.update(walkable)
            found.update(terminal)
            if len(found) >= bound:
                break
            carrying = sim.env.carrying is not None
            pushed = set()
            for p in walkable:
                px, py = p % width, p // width
                for d, n in self.neighbours[p]:
                    for action in self._moves(self.cells[n], carrying):
                        sim.restore((px, py, d, objs))
                        sim.step(action)
                        new = self._normalize(sim.snapshot()[3])
                        if new != objs and (p, new) not in pushed:
                            pushed.add((p, new))
                            order += 1
                            heapq.heappush(heap, (self._locks(), order, p, new))
        return {(i % width, i // width) for i in found}


def reachable_positions_bruteforce(
    env: gym.Env, max_states: int | None = None
) -> frozenset[Position]:
    """Positions reached by a plain breadth-first search over every simulator state.

    The reference that `reachable_positions` is tested against; exponential in the number of
    doors, so meant for small instances. Raises RuntimeError past `max_states` states.
    """
    # a copy, as in reachable_positions: the env and any Simulator on it stay untouched
    sim = Simulator(copy.deepcopy(unwrap_minigrid(env)))
    start = sim.snapshot()
    try:
        seen: set[State] = {start}
        queue = deque([start])
        positions = {position(start)}
        while queue:
            state = queue.popleft()
            for action in range(N_ACTIONS - 1):  # `done` changes nothing
                sim.restore(state)
                terminal = sim.step(action)
                child = sim.snapshot()
                if child in seen:
                    continue
                seen.add(child)
                positions.add(position(child))
                if not terminal:
                    queue.append(child)
                if max_states is not None and len(seen) > max_states:
                    raise RuntimeError(f"more than max_states={max_states} states")
        return frozenset(positions)
    finally:
        sim.restore(start)


__all__ = ["instance_key", "reachable_positions", "reachable_positions_bruteforce"]
