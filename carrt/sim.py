"""Fast snapshot / restore / step over any `MiniGridEnv`.

A planner restores a tree node, steps once and snapshots the result, tens of thousands of times
per run. minigrid's own `step` builds an observation the planner never reads, and
`copy.deepcopy` of an env copies every object of the grid (`make bench` measures both against
this). The `Simulator` instead applies minigrid's transition (the body of `MiniGridEnv.step`,
through the objects' own `can_overlap`, `can_pickup` and `toggle`, so custom objects keep their
semantics) and keeps the env's attributes (`agent_pos`, `agent_dir`, `carrying`, `grid`) in
sync, so that rendering the env shows the simulator's state.

A state is the small immutable tuple of `carrt.state`: ``(x, y, direction, objects)``, one code
per mutable object. Identical movable objects (same type, colour and contents) are
interchangeable, so their codes are kept sorted: equal game states give equal snapshots.
(Boxes that hide something and the objects they hide keep their own slots: two look-alike boxes
swapped then give two snapshots of one game state, which costs a few duplicate tree nodes,
never a wrong one.) What else reads the map (the first-person view, the ground truth, the
planners) reads it through the read-only views `agent`, `codes`, `cells`, `objects` and `slot`.

What is not modelled: transitions that an env adds by overriding ``step`` (moving obstacles, say)
and episode ends that such an override adds (a mission's success), unless the env declares them
(below). Stepping onto goal or lava ends the game as in minigrid, and `step` reports it, so that
planners do not expand such states.

Episode ends an env declares (carrt's envs under the authors' rules, `carrt.envs.base`), read at
each scan by attribute, so that this module needs no env's code: `done_ends_episode` (a bool:
the `done` action ends the episode) and `terminal_positions` (the cells on which any action
ends it: the agent stepped onto one).
"""

from __future__ import annotations

import difflib
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from minigrid.core.world_object import Door, Wall, WorldObj
from minigrid.minigrid_env import MiniGridEnv

from carrt.objects import encode_full
from carrt.state import (
    DONE,
    DROP,
    DX,
    DY,
    FORWARD,
    LEFT,
    LOC_CARRIED,
    LOC_GONE,
    LOC_GRID,
    N_ACTIONS,
    PICKUP,
    RIGHT,
    STATE_BITS,
    STATE_MASK,
    TOGGLE,
    State,
    pack,
)
from carrt.view import FirstPersonView

# the cell types that end the game when the agent steps on them, as in minigrid
TERMINAL_TYPES = frozenset({"goal", "lava"})
_OUTSIDE = Wall()


class GameCrash(RuntimeError):
    """The game itself raised on this step: a planted crash bug (`carrt.bugs`, kind `crash`)
    fired. The Simulator and the bugged env's own minigrid `step` both raise it, before the
    step changes anything, so that a planner can record it, restore a state and go on, and a
    replay through minigrid sees the same crash."""


def _is_mutable(obj: WorldObj) -> bool:
    return obj.can_pickup() or type(obj).toggle is not WorldObj.toggle


def _state_code(obj: WorldObj) -> int:
    return int(encode_full(obj)[2])


PLANS_KEPT = 1 << 16  # the most `_transition`s a Simulator keeps


def _transition(codes: list[int], objs: tuple[int, ...]) -> tuple:
    """What restoring `objs` over `codes` does: the slots whose state changes, with their new
    state codes; the slots that move, with their old and new locations; whether what is carried
    changes. An object whose code changed has moved, changed state, or both."""
    states, moved, carrying = [], [], False
    for i, (a, b) in enumerate(zip(codes, objs, strict=True)):
        if a == b:
            continue
        old, new = a >> STATE_BITS, b >> STATE_BITS
        if old != new:
            moved.append((i, old, new))
            carrying = carrying or old == LOC_CARRIED or new == LOC_CARRIED
        if (a ^ b) & STATE_MASK:
            states.append((i, b & STATE_MASK))
    return tuple(states), tuple(moved), carrying


def _set_state_code(obj: WorldObj, code: int) -> None:
    setter = getattr(obj, "set_state_code", None)
    if setter is not None:
        setter(code)
    elif isinstance(obj, Door):
        # minigrid's door encoding: 0 open, 1 closed, 2 locked
        obj.is_open, obj.is_locked = code == 0, code == 2
    elif code != 0:
        raise ValueError(f"cannot restore state {code} of a {type(obj).__name__}")


def _signature(obj: WorldObj | None) -> Any:
    """What makes two movable objects interchangeable."""
    if obj is None:
        return None
    return (type(obj).__name__, obj.color, _signature(obj.contains))


def unwrap_minigrid(env: gym.Env) -> MiniGridEnv:
    base = getattr(env, "unwrapped", env)
    if not isinstance(base, MiniGridEnv):
        raise TypeError(f"the Simulator needs a minigrid MiniGridEnv, got {type(base).__name__}")
    return base


def _why(error: Exception) -> str:
    """An error's message; for a bare assertion, the assertion that failed and where."""
    if str(error):
        return str(error)
    frame = traceback.extract_tb(error.__traceback__)[-1]
    return f"`{frame.line}` failed ({Path(frame.filename).name}, line {frame.lineno})"


class Simulator:
    """Snapshot, restore and step a `MiniGridEnv` without building observations.

    The env must have been reset; after any other reset of the env, call `Simulator.reset`
    (minigrid builds a new grid on reset).
    """

    # Its attributes in slots: `step`, `restore` and `snapshot` read and write them tens of
    # thousands of times a run, and a slot is reached without a look-up in the instance's dict
    # (which it keeps, for what a caller adds)
    __slots__ = (
        "env",
        "steps",
        "width",
        "height",
        "mutable_objects",
        "_crash",
        "_cells",
        "_x",
        "_y",
        "_d",
        "_objs",
        "_slot",
        "_codes",
        "_group",
        "_objs_t",
        "_done_ends",
        "_terminal_cells",
        "_ends",
        "_fpv",
        "_plans",
        "__dict__",
    )

    def __init__(self, env: gym.Env):
        self.env = unwrap_minigrid(env)
        if self.env.agent_pos is None or self.env.agent_dir is None:
            raise ValueError("reset the env before building a Simulator on it")
        # every call of `step`, so that a run's honest cost (seeding included) is on record
        self.steps = 0
        self._scan()

    @classmethod
    def make(cls, env_id: str, seed: int, **kwargs: Any) -> Simulator:
        """Build the env `env_id` (any gymnasium id of a MiniGridEnv) on instance `seed`.

        Bad input (an id gymnasium does not know, an env that is not a MiniGridEnv, arguments
        the env refuses) is a ValueError that names it, so that a runner can report it in one
        line (its message says it all: it is raised from None)."""
        made = f"{env_id!r} with kwargs {kwargs}" if kwargs else repr(env_id)
        if env_id not in gym.registry:  # an unknown id, namespace or version
            games = sorted(k for k in gym.registry if k.startswith(("MiniGrid", "CARRT/")))
            near = difflib.get_close_matches(str(env_id), games, n=3, cutoff=0.6)
            hint = f"did you mean {', '.join(near)}? " if near else ""
            raise ValueError(
                f"env id {env_id!r} is not a registered env: {hint}choose a minigrid game: the "
                f"paper's ({', '.join(k for k in games if k.startswith('CARRT/'))}) or any of "
                f"minigrid's MiniGrid-* ids (every registered id: gymnasium.pprint_registry())"
            ) from None
        try:
            env = gym.make(env_id, **kwargs)
            env.reset(seed=seed)
        except gym.error.Error as e:
            raise ValueError(f"env id {env_id!r} is not valid: {e}") from None
        except (TypeError, ValueError, AssertionError) as e:  # minigrid asserts its arguments
            raise ValueError(f"cannot build env {made}: {_why(e)}") from None
        try:
            return cls(env)
        except TypeError as e:
            raise ValueError(f"env {made} is not valid: {e}") from None

    def reset(self, seed: int | None = None) -> State:
        self.env.reset(seed=seed)
        self._scan()
        return self.snapshot()

    # -- setup -----------------------------------------------------------------------------------

    def _scan(self) -> None:
        env = self.env
        grid = env.grid
        self.width, self.height = grid.width, grid.height
        self._cells = grid.grid
        self._x, self._y = int(env.agent_pos[0]), int(env.agent_pos[1])
        self._d = int(env.agent_dir)
        env.agent_pos = (self._x, self._y)
        # A crash bug's trigger, (x, y, direction) where a pickup that picks nothing up raises
        # (`carrt.bugs`; a bugged env's reset plants it again); None on every env without one.
        self._crash = getattr(env, "crash_at", None)

        objs: list[WorldObj] = []
        locs: list[int] = []

        def track(obj: WorldObj | None, loc: int) -> None:
            if obj is None:
                return
            if _is_mutable(obj):
                objs.append(obj)
                locs.append(loc)
            track(obj.contains, LOC_GONE)  # hidden until its box is opened

        for index, obj in enumerate(self._cells):
            if obj is not None:
                track(obj, LOC_GRID + index)
        track(env.carrying, LOC_CARRIED)

        self._objs = objs
        self._slot = {id(o): i for i, o in enumerate(objs)}
        self._codes = [pack(loc, _state_code(o)) for o, loc in zip(objs, locs, strict=True)]
        groups: dict[Any, list[int]] = {}
        hidden = {id(o.contains) for o in objs if o.contains is not None}
        for i, o in enumerate(objs):
            # A box and what it hides are bound to each other by reference, so neither is
            # interchangeable with a look-alike: they keep their own slots.
            if o.can_pickup() and o.contains is None and id(o) not in hidden:
                groups.setdefault(_signature(o), []).append(i)
        # slot -> the group of interchangeable slots it belongs to (only groups of two or more)
        self._group = {i: g for g in groups.values() if len(g) > 1 for i in g}
        self._canonicalize(self._group.values())
        self._objs_t = tuple(self._codes)
        self.mutable_objects = len(objs)
        # the episode ends the env declares (module docstring)
        self._done_ends = bool(getattr(env, "done_ends_episode", False))
        self._terminal_cells = frozenset(
            int(y) * self.width + int(x) for x, y in getattr(env, "terminal_positions", ())
        )
        self._ends = bool(self._terminal_cells)
        self._fpv = None  # the first-person view, built on first use from this scan
        # (codes before, codes after) -> what `_restore_objects` does between them
        self._plans: dict[tuple, tuple] = {}

    def _canonicalize(self, groups) -> None:
        for group in {id(g): g for g in groups}.values():
            pairs = sorted((self._codes[i], id(self._objs[i]), self._objs[i]) for i in group)
            for slot, (code, _, obj) in zip(group, pairs, strict=True):
                self._codes[slot] = code
                self._objs[slot] = obj
                self._slot[id(obj)] = slot

    def _update(self, obj: WorldObj, loc: int) -> None:
        slot = self._slot[id(obj)]
        self._codes[slot] = loc << STATE_BITS | (self._codes[slot] & STATE_MASK)
        if slot in self._group:
            self._canonicalize([self._group[slot]])
        self._objs_t = tuple(self._codes)

    # -- the three primitives --------------------------------------------------------------------

    def snapshot(self) -> State:
        return (self._x, self._y, self._d, self._objs_t)

    def restore(self, state: State) -> None:
        x, y, d, objs = state
        env = self.env
        if x != self._x or y != self._y:
            self._x, self._y = x, y
            env.agent_pos = (x, y)
        self._d = env.agent_dir = d
        if objs is not self._objs_t and objs != self._objs_t:
            self._restore_objects(objs)

    def _restore_objects(self, objs: tuple[int, ...]) -> None:
        # What changes from these codes to those is the same every time (`_transition`): a
        # search that goes back and forth between a few contexts looks it up
        key = (self._objs_t, objs)
        plan = self._plans.get(key)
        if plan is None:
            if len(self._plans) >= PLANS_KEPT:  # (movable objects make pairs without end)
                self._plans.clear()
            plan = self._plans[key] = _transition(self._codes, objs)
        states, moved, carrying = plan
        cells, slots = self._cells, self._objs
        # Every object that moves is lifted out first, so that swaps of places do not clobber
        # each other; only a move touches the grid (a door opened stays where it is).
        for i, old, _ in moved:
            if old >= LOC_GRID and cells[old - LOC_GRID] is slots[i]:
                cells[old - LOC_GRID] = None
        for i, code in states:
            obj = slots[i]
            if type(obj) is Door:  # `_set_state_code`, inline for minigrid's own door
                obj.is_open, obj.is_locked = code == 0, code == 2
            else:
                _set_state_code(obj, code)
        if moved:
            width = self.width
            for i, _, new in moved:
                if new >= LOC_GRID:
                    obj = cells[new - LOC_GRID] = slots[i]
                    obj.cur_pos = divmod(new - LOC_GRID, width)[::-1]
        if carrying:  # only a move into or out of the hands changes what is carried
            env = self.env
            env.carrying = None
            for i, code in enumerate(objs):
                if code >> STATE_BITS == LOC_CARRIED:
                    env.carrying = slots[i]
        self._codes = list(objs)
        self._objs_t = objs

    def step(self, action: int) -> bool:
        """Apply one action; return True when it ends the game (goal or lava, as in minigrid, or
        an end the env declares: `done`, the agent on a terminal cell)."""
        env = self.env
        self.steps += 1
        # `ends`: whether the agent now stands on a terminal cell the env declares (false at once
        # when it declares none)
        if action == LEFT:
            self._d = env.agent_dir = (self._d - 1) & 3
            return self._ends and self._y * self.width + self._x in self._terminal_cells
        if action == RIGHT:
            self._d = env.agent_dir = (self._d + 1) & 3
            return self._ends and self._y * self.width + self._x in self._terminal_cells
        if action == DONE:
            return self._done_ends or (
                self._ends and self._y * self.width + self._x in self._terminal_cells
            )
        fx, fy = self._x + DX[self._d], self._y + DY[self._d]
        inside = 0 <= fx < self.width and 0 <= fy < self.height
        index = fy * self.width + fx
        cell = self._cells[index] if inside else _OUTSIDE  # outside the grid is wall
        if action == FORWARD:
            if cell is None or cell.can_overlap():
                self._x, self._y = fx, fy
                env.agent_pos = (fx, fy)
            return (cell is not None and cell.type in TERMINAL_TYPES) or (
                self._ends and self._y * self.width + self._x in self._terminal_cells
            )
        if action == PICKUP:
            if cell is not None and env.carrying is None and cell.can_pickup():
                env.carrying = cell
                cell.cur_pos = np.array([-1, -1])
                self._cells[index] = None
                self._update(cell, LOC_CARRIED)
            elif self._crash is not None and (self._x, self._y, self._d) == self._crash:
                raise GameCrash(f"the game crashed: pickup at {self._crash}")
            return self._ends and self._y * self.width + self._x in self._terminal_cells
        if action == DROP:
            carried = env.carrying
            if cell is None and inside and carried is not None:
                self._cells[index] = carried
                carried.cur_pos = (fx, fy)
                env.carrying = None
                self._update(carried, LOC_GRID + index)
            return self._ends and self._y * self.width + self._x in self._terminal_cells
        if action == TOGGLE:
            slot = self._slot.get(id(cell)) if cell is not None else None
            if slot is not None:
                cell.toggle(env, (fx, fy))
                self._after_toggle(cell, slot, index)
            return self._ends and self._y * self.width + self._x in self._terminal_cells
        raise ValueError(f"unknown action {action!r}: valid actions are 0..{N_ACTIONS - 1}")

    def _after_toggle(self, obj: WorldObj, slot: int, index: int) -> None:
        now = self._cells[index]
        if now is obj:
            code = (self._codes[slot] & ~STATE_MASK) | _state_code(obj)
            if code != self._codes[slot]:
                self._codes[slot] = code
                self._objs_t = tuple(self._codes)
            return
        # the object replaced itself (a box opening onto its contents)
        self._update(obj, LOC_GONE)
        if now is not None:
            self._update(now, LOC_GRID + index)

    # -- read-only views of the current state ------------------------------------------------------
    # What the view, the ground truth and the planners read. `cells` and `objects` are the
    # Simulator's own lists, live (restoring moves objects between cells): read them, never
    # write them.

    @property
    def agent(self) -> tuple[int, int, int]:
        """Where the agent stands and the way it faces: (x, y, direction)."""
        return self._x, self._y, self._d

    @property
    def terminal_cells(self) -> frozenset[int]:
        """The cells (index y * width + x) on which the episode ends besides goal and lava: the
        env's `terminal_positions` (module docstring)."""
        return self._terminal_cells

    @property
    def codes(self) -> tuple[int, ...]:
        """One code per mutable object, by slot (`carrt.state`): the state's last field."""
        return self._objs_t

    @property
    def cells(self) -> Sequence[WorldObj | None]:
        """The grid's cells, row by row (index y * width + x): the object on each, or None."""
        return self._cells

    @property
    def objects(self) -> Sequence[WorldObj]:
        """The mutable objects, by slot: `objects[i]` is the object whose code is `codes[i]`."""
        return self._objs

    def slot(self, obj: WorldObj) -> int | None:
        """The object's slot in `codes`; None for an object the state does not track (a static
        one: a wall, a goal, anything that can be neither picked up nor toggled)."""
        return self._slot.get(id(obj))

    @property
    def fpv(self) -> FirstPersonView:
        if self._fpv is None:
            self._fpv = FirstPersonView(self)
        return self._fpv

    def first_person_view(self, tile_size: int = 8) -> np.ndarray:
        """The agent's point-of-view RGB image of the current state (56x56x3 at tile size 8),
        pixel for pixel minigrid's `get_pov_render`, drawn from the state (carrt/view.py)."""
        return self.fpv.image(tile_size)

    def view_signature(self) -> bytes:
        """What determines `first_person_view` exactly: the kind of tile each cell of the view
        shows (an object seen, an occluded cell, the agent over what it carries), as bytes.
        Equal signatures give equal images on any instance, so a cache keyed by it is shared
        across maps."""
        return self.fpv.signature()

    def view(self, state: State, tile_size: int = 8) -> np.ndarray:
        self.restore(state)
        return self.first_person_view(tile_size)
