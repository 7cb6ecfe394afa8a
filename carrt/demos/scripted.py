"""The scripted tester: plays a map the way a human tester would, to make the shipped demos.

A behaviour-cloning policy is later trained on its (first-person view, action) pairs, so it
plays like a person at the keyboard, not like a search: it walks to a few purposeful targets
(a room's corners, a door, a key) along shortest paths that prefer going straight (a path with
fewer turns is shorter, and among equal ones the breadth-first search tries `forward` first),
turns to face what it wants to use and uses it. Every move is planned by breadth-first search
over `Simulator` states, so the actions are valid on the instance by construction, and the
tester is deterministic: one instance, one action list.

DualHallway family (any instance, sideways or not): tour the start room round its walls, then
its inner ring; open the entry door of the hallway nearer the start; walk down that hallway
along the door's column, back up along its other column and down again; open the hallway's
exit door; tour the last room (round its walls, then its inner ring); and end by opening the
final door and stepping into it, where the authors' rules end the episode (a person playing
their env ends there), so that the demonstration is the same under both rule sets. It opens
exactly three doors: the entry and exit doors of one hallway and the final door. Both rooms'
outer and inner rings, both columns of one hallway and its two doors, and the final door: about
as many of the 213 positions as the paper's human demonstration (134); `python -m
carrt.demos.make` prints the shipped demonstration's count, tests/test_demos.py bounds it.

CascadingLockDoor (2, 3 or 4 rooms, any instance): look round the first room (once round its
walls); then at each door in turn, as long as it is locked: use the key in hand if the door
still has its lock, otherwise put the key down beside the agent and fetch the nearest key the
door needs (going back through open doors if need be), then walk through and look round the
next room. On the paper's map: tour room 0, pick up key 0, open door 0 with it, carry it
through, tour room 1, open door 1's c0 lock with it, drop it, pick up key 1, open door 1, and
step into door 1's cell.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np
from minigrid.core.world_object import Door, Key

from carrt.demos.base import Demonstration
from carrt.sim import Simulator
from carrt.state import DROP, DX, DY, FORWARD, LEFT, PICKUP, RIGHT, TOGGLE, State

Cell = tuple[int, int]
# breadth-first order: among paths of equal length, the one that goes straight first wins
MOVES = (FORWARD, LEFT, RIGHT)


class ScriptError(RuntimeError):
    """The scripted tester cannot do what it planned on this instance."""


class Tester:
    """Plays actions on a `Simulator` and keeps them; moves are planned by BFS."""

    def __init__(self, sim: Simulator, label: str):
        self.sim = sim
        self.env = sim.env
        self.label = label
        self.actions: list[int] = []

    # -- primitives ------------------------------------------------------------------------------

    def act(self, action: int) -> None:
        self.sim.step(action)
        self.actions.append(action)

    @property
    def cell(self) -> Cell:
        x, y, _, _ = self.sim.snapshot()
        return x, y

    def front(self, state: State | None = None) -> Cell:
        x, y, d, _ = state if state is not None else self.sim.snapshot()
        return x + DX[d], y + DY[d]

    def obj(self, cell: Cell):
        return self.env.grid.get(*cell)

    def plan(self, goal: Callable[[State], bool], what: str) -> list[int]:
        """Shortest list of moves (forward/left/right) to a state satisfying `goal`."""
        sim = self.sim
        start = sim.snapshot()
        parents: dict[State, tuple[State, int] | None] = {start: None}
        queue = deque([start])
        found = start if goal(start) else None
        try:
            while queue and found is None:
                state = queue.popleft()
                for action in MOVES:
                    sim.restore(state)
                    terminal = sim.step(action)
                    child = sim.snapshot()
                    if child in parents:
                        continue
                    parents[child] = (state, action)
                    if goal(child):
                        found = child
                        break
                    if not terminal:
                        queue.append(child)
        finally:
            sim.restore(start)
        if found is None:
            raise ScriptError(f"scripted tester on {self.label}: cannot {what}")
        moves = []
        while parents[found] is not None:
            found, action = parents[found]
            moves.append(action)
        return moves[::-1]

    def walk(self, goal: Callable[[State], bool], what: str) -> None:
        for action in self.plan(goal, what):
            self.act(action)

    def goto(self, cell: Cell) -> None:
        self.walk(lambda s: (s[0], s[1]) == cell, f"walk to {cell}")

    def face(self, cell: Cell) -> None:
        """Stand next to `cell`, facing it."""
        self.walk(lambda s: self.front(s) == cell, f"face {cell}")

    def region(self, cell: Cell, blocked: Cell | None = None) -> set[Cell]:
        """The cells the agent could walk to from `cell` (optionally with `blocked` taken)."""
        seen, frontier = {cell}, [cell]
        while frontier:
            x, y = frontier.pop()
            for d in range(4):
                n = (x + DX[d], y + DY[d])
                if n not in seen and n != blocked and self.free(n):
                    seen.add(n)
                    frontier.append(n)
        return seen

    def turn_around(self) -> None:
        self.act(LEFT)
        self.act(LEFT)

    def free(self, cell: Cell) -> bool:
        obj = self.obj(cell)
        return obj is None or obj.can_overlap()

    def demonstration(self, env_id: str, instance: int, env_kwargs: dict[str, Any], name: str):
        return Demonstration(
            env_id=env_id,
            instance=instance,
            actions=tuple(self.actions),
            source="scripted",
            env_kwargs=dict(env_kwargs),
            name=name,
        )


# -- DualHallway ----------------------------------------------------------------------------------


def _dist(a: Cell, b: Cell) -> int:
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def _tour(t: Tester, corners: list[Cell]) -> None:
    """Walk round a ring of corners, starting at the nearest one, in the direction that takes
    fewer actions (ties: the order given), back to the first corner."""
    free = [c for c in corners if t.free(c)]
    if not free:
        return
    lengths = [len(t.plan(lambda s, c=c: (s[0], s[1]) == c, f"walk to {c}")) for c in free]
    first = free[lengths.index(min(lengths))]
    i = corners.index(first)
    ring = corners[i:] + corners[:i]
    best = None
    start, n = t.sim.snapshot(), len(t.actions)
    for order in (ring, [ring[0], *ring[:0:-1]]):
        for c in [*order, order[0]]:
            if t.free(c):
                t.goto(c)
        cost = len(t.actions) - n
        if best is None or cost < best[0]:
            best = (cost, order)
        t.sim.restore(start)
        del t.actions[n:]
    for c in [*best[1], best[1][0]]:
        if t.free(c):
            t.goto(c)


def _dual_hallway(t: Tester) -> dict[str, Any]:
    env = t.env
    xy = env.xy  # (along, across) -> (x, y): the same script plays the sideways map
    cross, depth, length = env.cross, env.room_depth, env.length
    entry, exit_ = depth + 1, depth + env.hallway_length + 2
    last = length - 1

    def door_at(along: int) -> list[int]:
        return [a for a in range(1, cross - 1) if isinstance(env.grid.get(*xy(along, a)), Door)]

    def ring(top: int, bottom: int, low: int, high: int) -> list[Cell]:
        return [xy(top, low), xy(top, high), xy(bottom, high), xy(bottom, low)]

    mid = [cross // 2 - 1, cross // 2] if cross % 2 == 0 else [cross // 2]
    halls = [list(range(1, mid[0])), list(range(mid[-1] + 1, cross - 1))]
    entries, exits, finals = door_at(entry), door_at(exit_), door_at(last)
    if len(entries) != 2 or len(exits) != 2 or len(finals) != 1:
        raise ScriptError(f"scripted tester on {t.label}: this is not a DualHallway layout")

    # 1. the start room, once round its walls, ending where it began, then its inner ring
    _tour(t, ring(1, depth, 1, cross - 2))
    if depth >= 3 and cross >= 6:
        _tour(t, ring(2, depth - 1, 2, cross - 3))

    # 2. the entry door of the nearer hallway (by actions to face it)
    def cost(a: int) -> int:
        door = xy(entry, a)
        return len(t.plan(lambda s: t.front(s) == door, "face a hallway door"))

    ax = min(entries, key=lambda a: (cost(a), a))
    hall = next(h for h in halls if ax in h)
    (ex,) = (a for a in exits if a in hall)
    bx = next(a for a in hall if a != ax) if len(hall) > 1 else ax
    t.face(xy(entry, ax))
    t.act(TOGGLE)
    t.goto(xy(entry + 1, ax))

    # 3. down the hallway along the door's column, back up along the other one, down again,
    # and through its exit door
    t.goto(xy(exit_ - 1, ax))
    t.goto(xy(exit_ - 1, bx))
    t.goto(xy(entry + 1, bx))
    t.goto(xy(exit_ - 1, ex))
    t.face(xy(exit_, ex))
    t.act(TOGGLE)
    t.goto(xy(exit_ + 1, ex))

    # 4. the last room: round its walls, then its inner ring; last, open the final door and
    # step into it, which ends the episode under the authors' rules (so the demonstration is
    # the same under both)
    fx = finals[0]
    _tour(t, ring(exit_ + 1, last - 1, 1, cross - 2))
    if depth >= 3 and cross >= 6:
        _tour(t, ring(exit_ + 2, last - 2, 2, cross - 3))
    t.face(xy(last, fx))
    t.act(TOGGLE)
    t.act(FORWARD)  # into the final door's cell
    return {"hallway": halls.index(hall), "opened": [xy(entry, ax), xy(exit_, ex), xy(last, fx)]}


# -- CascadingLockDoor ----------------------------------------------------------------------------


def _cascading_lock_door(t: Tester) -> dict[str, Any]:
    env = t.env
    doors = list(env.doors)
    door_cells = [tuple(int(v) for v in d.cur_pos) for d in doors]
    # no key may be put down next to a door: it would stand in the way through it
    beside_doors = {(x, y + dy) for x, y in door_cells for dy in (-1, 1)}

    def carrying() -> Key | None:
        return env.carrying

    def put_down() -> None:
        def ok(s: State) -> bool:
            cell = t.front(s)
            inside = 0 <= cell[0] < env.width and 0 <= cell[1] < env.height
            if not inside or env.grid.get(*cell) is not None or cell in beside_doors:
                return False
            # and never where it would wall the agent in (or off any cell it could walk to)
            here = (s[0], s[1])
            return len(t.region(here, blocked=cell)) == len(t.region(here)) - 1

        t.walk(ok, "find a free cell to put the key down")
        t.act(DROP)

    def fetch(colours: frozenset[str] | None = None, cell: Cell | None = None) -> None:
        def ok(s: State) -> bool:
            obj = env.grid.get(*t.front(s))
            if cell is not None:
                return t.front(s) == cell
            return isinstance(obj, Key) and obj.color in colours

        t.walk(ok, f"reach a key of colour {sorted(colours or [])}")
        t.act(PICKUP)

    size = env.room_size

    def tour_room(i: int) -> None:
        """Once round room i's walls, as a tester looks round a room on entering it."""
        top = i * (size + 1) + 1
        _tour(t, [(1, top), (size, top), (size, top + size - 1), (1, top + size - 1)])

    tour_room(0)
    for i, (door, cell) in enumerate(zip(doors, door_cells, strict=True)):
        front = (cell[0], cell[1] - 1)
        while door.is_locked:
            held = carrying()
            blocker = env.grid.get(*front)
            if blocker is not None:  # a key lies where the agent must stand to use the door
                if held is not None:
                    put_down()
                fetch(cell=front)
            elif held is not None and held.color in door.locks:
                t.face(cell)
                before = door.locks
                t.act(TOGGLE)
                if door.locks == before:
                    raise ScriptError(f"scripted tester on {t.label}: door {i} did not unlock")
            else:
                if held is not None:
                    put_down()
                fetch(colours=frozenset(door.locks))
        if not door.is_open:
            t.face(cell)
            t.act(TOGGLE)
        beyond = (cell[0], cell[1] + 1)
        if i < len(doors) - 1 and env.grid.get(*beyond) is not None:
            # a key lies just past the door: free a hand, pick it up, carry it out of the way
            if carrying() is not None:
                put_down()
            fetch(cell=beyond)
            t.goto(beyond)
            put_down()
            tour_room(i + 1)
            continue
        t.goto(cell)  # into the door's cell
        if i < len(doors) - 1:
            t.goto(beyond)
            tour_room(i + 1)
    return {"doors": len(doors)}


# -- entry ----------------------------------------------------------------------------------------

SCRIPTS: dict[str, Callable[[Tester], dict[str, Any]]] = {
    "DualHallwayEnv": _dual_hallway,
    "CascadingLockDoorEnv": _cascading_lock_door,
}


def _hesitate(sim: Simulator, actions: list[int], rate: float, seed: int) -> list[int]:
    """The same play with a person's hesitations: before an action, with probability `rate`, a
    look round (a turn and a turn back); facing a wall, half the time, a step into it. Neither
    changes the state, so the trajectory's states are the clean one's."""
    rng = np.random.default_rng(seed)
    out: list[int] = []
    for action in actions:
        if rng.random() < rate:
            out += [LEFT, RIGHT] if rng.random() < 0.5 else [RIGHT, LEFT]
        x, y, d = sim.agent
        ahead = sim.env.grid.get(x + DX[d], y + DY[d])
        if ahead is not None and ahead.type == "wall" and rng.random() < 0.5:
            out.append(FORWARD)
        out.append(action)
        sim.step(action)
    return out


def scripted_demo(
    env_id: str,
    instance: int,
    env_kwargs: dict[str, Any] | None = None,
    name: str = "",
    noise: float = 0.0,
    noise_seed: int = 0,
) -> Demonstration:
    """The scripted tester's demonstration on `env_id` instance `instance`; with `noise` > 0,
    played with a person's hesitations (`_hesitate`, drawn from `noise_seed`)."""
    if not 0.0 <= noise <= 1.0:
        raise ValueError(f"noise={noise!r} is not valid: it must be in [0, 1]")
    if str(env_id).startswith("ALE/"):  # an Atari game: scripted key presses (carrt.demos.atari)
        from carrt.demos.atari import ENV_KWARGS, MONTEZUMA, montezuma_demo

        if env_id != MONTEZUMA or noise or (env_kwargs and dict(env_kwargs) != ENV_KWARGS):
            raise ValueError(
                f"the scripted tester plays {MONTEZUMA} with env kwargs {ENV_KWARGS} and no "
                f"noise, not {env_id} with {env_kwargs} and noise {noise}: record a "
                "demonstration of another game in the browser recorder"
            )
        return montezuma_demo(instance, name=name or "montezuma")
    env_kwargs = dict(env_kwargs or {})
    sim = Simulator.make(env_id, instance, **env_kwargs)
    kind = type(sim.env).__name__
    if kind not in SCRIPTS:
        raise ValueError(
            f"the scripted tester plays {sorted(SCRIPTS)} maps, not {kind} ({env_id}): record "
            "a demonstration by hand with python -m carrt.record"
        )
    t = Tester(sim, f"{env_id} instance {instance}")
    SCRIPTS[kind](t)
    if noise > 0:
        t.actions = _hesitate(
            Simulator.make(env_id, instance, **env_kwargs), t.actions, noise, noise_seed
        )
    return t.demonstration(env_id, instance, env_kwargs, name)


def demo_positions(demo: Demonstration) -> list[Cell]:
    """The distinct positions a demonstration visits, in the order it first reaches them."""
    sim = Simulator.make(demo.env_id, demo.instance, **dict(demo.env_kwargs))
    seen = {sim.snapshot()[:2]: None}
    for action in demo.actions:
        terminal = sim.step(int(action))
        seen.setdefault(sim.snapshot()[:2], None)
        if terminal:
            break
    return list(seen)


__all__ = ["ScriptError", "Tester", "demo_positions", "scripted_demo"]
