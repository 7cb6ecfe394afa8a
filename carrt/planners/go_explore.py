"""Go-Explore (Ecoffet et al., "First return, then explore", Nature 2021), the exploration
phase with a restorable simulator, as game reachability testing runs it (Lu et al. 2022).

The algorithm, step by step as the paper's Methods give it, with the kinds of rule of the
reference code for domain-knowledge cells (uber-research/go-explore, `robustified/goexplore_py`).
The defaults are carrt's variant (`planner=go_explore`, ours); the options after the list make
the reference's own rules, which the presets of its scripts set (`conf/planner/go_explore_ref_*`):

- **Cells.** A cell is a domain-knowledge abstraction of the game state: the agent's position
  and what it carries, plus (`doors`) no door's state, the states of the doors `adjacent` to
  the position, or `all` of them (open, closed, locked, the locks left on a MultiLockDoor).
  Montezuma's cells hold the level, the room, the position and the keys collected, not the
  pose; here neither the agent's direction nor where a dropped key lies is in a cell.
- **Score and level.** These games have no score; a state's score is its progress over the
  start (one point per door open, per lock opened, and for an object carried), a property of
  the state (ours). Its level is the part no action undoes, the locks opened, as a level of
  Montezuma's is.
- **The archive** keeps one state per cell and replaces it by a better one: a higher score, or
  as high and a shorter trajectory (the reference code's `should_accept_cell`). With
  `reset_on_update` a replaced cell's counts start again (`--reset_cell_on_update`): a door
  opened in a cell makes a better state of that cell, worth choosing again.
- **Selection.** A cell is chosen with probability proportional to its weight: the sum over its
  counts (times seen, times chosen, times chosen since it last led to a new cell) of
  w / (count + 1)^p, plus `neighbour_weight` for each of its four neighbouring positions that
  has no cell of the same context in the archive (the reference selector's `horiz_weight` and
  `vert_weight`), plus `door_weight` for each door next to its position that no state has stood
  in yet (ours: a wall next to a position is a missing neighbour too, so the neighbour term
  cannot tell a door from a wall), all times `low_level_weight` per level its state lies below
  the best in the archive (the reference selector's `low_level_weight`).
- **Return** by restoring the cell's state: free, no iterations.
- **Explore** from it for `explore_steps` steps (fewer if the game ends), each step repeating
  the previous action with probability `repeat_prob` and otherwise drawing a new one from the
  prior (uniform, or the hand weights).

Every step counts as one iteration, so Go-Explore is compared on the same axis as the RRTs.

The reference's rules, as options (each default is carrt's):

- `counting="reference"`: the bookkeeping of the reference's `run_cycle` (goexplore.py): the
  chosen cell counts as seen, each distinct cell once per exploration, a new cell from 1, and
  any cell added or improved restarts the chosen cell's chosen-since-new; with it,
  `reset_on_update` resets every cell a batch added or improved once the batch is processed.
  carrt's counts every step in a known cell, a new cell from 0, restarts chosen-since-new on a
  new cell only, and resets an improved cell at once.
- `vertical_weight`: the missing neighbours above and below weigh this, those left and right
  `neighbour_weight` (the reference's `vert_weight` and `horiz_weight`).
- `high_score_weight`, `low_score_weight`: the reference selector's score terms, for a cell that
  no cell of its position (and level) holds more objects than, or fewer.
- `score="reward"`: a state's score is the reward accumulated along its path, the reference's.
  minigrid's own reward pays only on the step that ends the episode, which Montezuma's does
  not: its keys and doors pay as they are taken and opened. So the reward here pays what carrt's
  progress counts, as Montezuma's would: 1 for each door a path opened and each object it
  picked up, once each (a key or a door of Montezuma's pays once: it is gone), and 1 per lock
  opened; closing the door or dropping the object takes nothing back (`CellAbstraction.reward`).
- `batch`: cells drawn per selection from one set of weights, each explored from the state it
  had when drawn (the reference draws 100).
- `level_in_cell`: the level is part of the cell, as it is of Montezuma's.
- `cell="frame"`: the cell is every object's code and the position, the whole frame but the
  agent's facing (the downscaled preset's).
- `done_cell`: every state that ends the game is one DONE cell, never chosen (its position
  still counts as found).

The seeder's states (CA-Go-Explore) are counted as carrt counts, whatever `counting` says.

**On a game beyond minigrid** (an Atari game, `env=atari`) the same rules run over the game's
own cells (`GoExplore._explore_game`): the archive is keyed by the game's cell (`cell=`) and
keeps one state per cell, the score is the reward accumulated along the path (ALE's, whatever
`score` says: a game has no other), a terminal state (a lost life, the game's end) ends the
exploration, and the selection's neighbour, score and level terms read the cell's fields
through the game's `cell_parts` (none for a downscaled frame). `cell` says which kind of cell a
planner takes (`domain`, or `frame`: `check_game` refuses the other kind); `doors`,
`door_weight` and `level_in_cell` are minigrid's. The fixed weights are over the game's
actions (`weights=atari`; uniform weights of minigrid's 7 stand for uniform over the game's).

CA-Go-Explore (`ca_go_explore`) adds CA-RRT's two ideas, as CA-Frontier adds them to Frontier:

- **Rollouts as the first cells.** Before the first iteration, CA-RRT's K rollouts of N steps of
  the cloned policy from the start state (`carrt.planners.frontier.RolloutNodes`: pi_BC itself,
  the paper's Algorithm 1, line 4, or the smoothed prior); every state they visit is offered to
  the archive as an explored state is (a new cell joins, a known cell's state is replaced by a
  better one, its times seen counted). Their steps count in env_steps, not iterations, and what
  they find counts at iteration 0. Each rollout step is a trace node, so that the path to any
  state they reach (a bug's report) is the rollout's actions from the start.
- **The smoothed cloned prior in the exploration phase.** Every new action of an exploration is
  drawn from the prior at the state the simulator stands at (the cell's state before the first
  step, then the last step's); with `ClonedPrior` that is the policy's smoothed probabilities
  for that state's view, the hand weights once the smoothing reaches its cutoff.

On a game beyond minigrid (`_explore_game`) CA-Go-Explore runs the same two ideas over the
game's cells. The loop snapshots only the states it keeps, and a restored state's screen is
stale (the ALE restores the machine, not its screen), so the prior is handed the view of the
state the game stands at (`ClonedPrior.draw_view`): read from the screen after a step, and for a
restored cell's state the view the archive kept beside it, read when it was snapshotted. The
rollouts (`RolloutNodes.seed_game`) draw the same way; each state they reach is offered as an
explored state is, its trace the rollout's actions from the start, so that its cell's path
replays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from minigrid.core.world_object import Door

from carrt.checkpoint import Checkpoint
from carrt.checks import integer
from carrt.games.contract import ATARI, MINIGRID, kind_of
from carrt.games.weights import GameWeights
from carrt.objects import MultiLockDoor
from carrt.planners.base import (
    Discoveries,
    ExplorationResult,
    Problem,
    Progress,
    check_budget,
    collector_paused,
)
from carrt.planners.frontier import RolloutNodes
from carrt.planners.priors import ClonedPrior, FixedPrior, Prior, StateClonedPrior
from carrt.planners.rrt import fit_prior
from carrt.planners.trace import GameCrash, Trace
from carrt.state import LOC_CARRIED, LOC_GRID, N_ACTIONS, STATE_BITS, STATE_MASK, position


def _nonnegative(name: str, value: float) -> float:
    value = float(value)
    if not value >= 0.0 or value == float("inf"):
        raise ValueError(f"{name}={value!r} is not valid: it must be a finite number >= 0")
    return value


DOOR_MODES = ("none", "adjacent", "all")
CELL_MODES = ("domain", "frame")
COUNTINGS = ("carrt", "reference")
SCORES = ("progress", "reward")


def _choice(name: str, value: str, valid: tuple[str, ...]) -> str:
    if value not in valid:
        raise ValueError(f"{name}={value!r} is not valid: valid values are {list(valid)}")
    return value


class CellAbstraction:
    """A state's cell: (x, y, context), the context being the slot of the carried object (-1 for
    none) and the codes of the doors the cell holds: none, those `adjacent` to the position (the
    doors one step away, whose state decides whether that step passes), or `all` of them.
    Contexts are cached by position and codes (one dict lookup a step once a map's combinations
    are known).

    A state's *score* stands in for the game score these games lack (ours: the reference's is the
    reward accumulated along the path; its `convert_score` only orders a cell's objects for the
    selector's score term, which `objects` counts here): the progress over the start, one point
    per door open, per lock opened, and for an object carried, whatever the cell holds. Its
    *level* is the part of that progress no action undoes, as a level of Montezuma's is: the
    locks opened (a MultiLockDoor's, or a locked door's). `cell="frame"` makes the context every
    object's code; `level` appends the level to it.
    """

    def __init__(
        self, problem: Problem, doors: str = "all", cell: str = "domain", level: bool = False
    ):
        _choice("doors", doors, DOOR_MODES)
        _choice("cell", cell, CELL_MODES)
        sim = problem.sim
        codes = problem.start[3]
        width = sim.env.width
        every_door = tuple(i for i, obj in enumerate(sim.objects) if isinstance(obj, Door))
        # per door: its slot, whether it has locks of its own (a MultiLockDoor), its start locks
        self._doors = {
            i: (isinstance(sim.objects[i], MultiLockDoor), _locks(codes[i])) for i in every_door
        }
        self.mode = doors
        self.frame = cell == "frame"  # the context is every object's code (`GoExplore.cell`)
        self.with_level = bool(level)  # the context ends with the level (`level_in_cell`)
        self._every = every_door if doors == "all" or self.frame else ()
        self._known: dict[tuple, tuple] = {}  # per (x, y, codes): the context
        self._scores: dict[tuple[int, ...], tuple[int, int]] = {}  # per codes: (score, level)
        self._events: dict[tuple[int, ...], int] = {}  # per codes: `events`
        self._start = codes
        # where the doors stand (they never move), and per position the doors next to it: their
        # slots (what `adjacent` cells hold) and their positions
        self.door_positions: set[tuple[int, int]] = set()
        self._adjacent: dict[tuple[int, int], tuple[int, ...]] = {}
        self._doors_next_to: dict[tuple[int, int], tuple[tuple[int, int], ...]] = {}
        for i in every_door:
            cell = (codes[i] >> STATE_BITS) - LOC_GRID
            door = (cell % width, cell // width)
            self.door_positions.add(door)
            for near in _neighbours(*door):
                self._doors_next_to[near] = self._doors_next_to.get(near, ()) + (door,)
                if doors == "adjacent":
                    self._adjacent[near] = self._adjacent.get(near, ()) + (i,)

    @property
    def doors(self) -> tuple[int, ...]:
        """The slots of the doors every cell holds (`all`), else ()."""
        return self._every

    def context(self, codes: tuple[int, ...], x: int = -1, y: int = -1) -> tuple:
        """The context of a state of these codes on (x, y) (the position matters only to
        `adjacent`)."""
        key = (x, y, codes)
        known = self._known.get(key)
        if known is None:
            carried = -1
            for i, code in enumerate(codes):
                if code >> STATE_BITS == LOC_CARRIED:
                    carried = i
            if self.frame:
                known = (codes, carried)
            else:
                held = self._every if self.mode == "all" else self._adjacent.get((x, y), ())
                known = (tuple(codes[i] for i in held), carried)
            if self.with_level:
                known = known + (self._score_level(codes)[1],)
            self._known[key] = known
        return known

    def objects(self, codes: tuple[int, ...], x: int = -1, y: int = -1) -> int:
        """How many objects the context of a state of these codes on (x, y) holds, the order of
        the reference selector's score term (`randselectors.py` `convert_score`, the number of
        keys a Montezuma cell holds): 1 for an object carried, and per door the cell holds 1 if
        open and 1 per lock opened."""
        count = int(any(code >> STATE_BITS == LOC_CARRIED for code in codes))
        held = self._every if self._every else self._adjacent.get((x, y), ())
        for i in held:
            multilock, start_locks = self._doors[i]
            code = codes[i]
            state = code & STATE_MASK
            if multilock:
                count += start_locks - _locks(code) + (not state & 1)
            else:
                count += int(state == 0) + int(self._start[i] & STATE_MASK == 2 and state != 2)
        return count

    def events(self, codes: tuple[int, ...]) -> int:
        """What a state of these codes has done that pays a reward (`score="reward"`), as bits:
        each door open that was not at the start, each object carried."""
        known = self._events.get(codes)
        if known is None:
            known = 0
            for i, code in enumerate(codes):
                if i in self._doors:
                    multilock = self._doors[i][0]
                    opened = not code & 1 if multilock else code & STATE_MASK == 0
                    was = not self._start[i] & 1 if multilock else self._start[i] & STATE_MASK == 0
                    if opened and not was:
                        known |= 1 << i
                elif code >> STATE_BITS == LOC_CARRIED:
                    known |= 1 << i
            self._events[codes] = known
        return known

    def reward(self, events: int, codes: tuple[int, ...]) -> int:
        """The reward accumulated along a path whose states did `events` (`events`' bits, or'ed
        along it) and that ends in a state of these codes: 1 for each door it opened and each
        object it picked up, once, as a key or a door of Montezuma's pays once, and 1 per lock
        opened (which no action undoes, so the last state's are all the path's)."""
        return bin(events).count("1") + self._score_level(codes)[1]

    def own_reward(self, codes: tuple[int, ...]) -> int:
        """`reward` of a path whose only state is one of these codes."""
        return self.reward(self.events(codes), codes)

    def doors_next_to(self, x: int, y: int) -> tuple[tuple[int, int], ...]:
        """The positions of the doors one step from (x, y)."""
        return self._doors_next_to.get((x, y), ())

    def score(self, codes: tuple[int, ...]) -> int:
        """The score of a state of these codes, every door counted, whatever its cell holds."""
        return self._score_level(codes)[0]

    def level(self, codes: tuple[int, ...]) -> int:
        """The level of a state of these codes: the locks opened since the start."""
        return self._score_level(codes)[1]

    def _score_level(self, codes: tuple[int, ...]) -> tuple[int, int]:
        known = self._scores.get(codes)
        if known is None:
            score = int(any(code >> STATE_BITS == LOC_CARRIED for code in codes))
            level = 0
            for i, (multilock, start_locks) in self._doors.items():
                state = codes[i] & STATE_MASK
                if multilock:  # MultiLockDoor.state_code: bit 0 closed, bits 1-6 the locks left
                    opened = start_locks - _locks(codes[i])
                    score += opened + (not state & 1)
                else:  # minigrid's Door: 0 open, 1 closed, 2 locked
                    opened = int(self._start[i] & STATE_MASK == 2 and state != 2)
                    score += state == 0
                level += opened
            known = (score, level)
            self._scores[codes] = known
        return known


def _neighbours(x: int, y: int) -> tuple[tuple[int, int], ...]:
    return ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1))


def _locks(code: int) -> int:
    """The locks left on a MultiLockDoor of this code (0 for minigrid's doors' codes too)."""
    return bin((code & STATE_MASK & ~MultiLockDoor.STAYS_OPEN) >> 1).count("1")


def better(score: int, length: int, known_score: int, known_length: int) -> bool:
    """Whether a state of `score` reached in `length` steps replaces a cell's state of
    `known_score` reached in `known_length`: a higher score, or as high and shorter (the
    reference code's `should_accept_cell`, optimising the score)."""
    return score > known_score or (score == known_score and length < known_length)


class ArchiveWeights:
    """The selection weights of the archive's entries, `GoExplore.weights` of their counts, kept
    entry by entry as the counts change, and their cumulative sum, which the selection inverts.

    `GoExplore.weights` over the whole archive at every episode costs a dozen array operations;
    here an episode recomputes only the entries whose terms changed (the one chosen, those its
    steps saw again, their neighbours), then takes one product and one cumulative sum. The
    numbers are `weights`' own, bit for bit (tests/test_explorers.py compares them along whole
    runs): each count term w / (count + 1)^p, and each level's factor, comes from a table that
    numpy computes with the operations `weights` applies, and the terms are added in its order,
    in float64 as numpy adds them.
    """

    def __init__(self, planner: GoExplore):
        (self._ws, self._ps), (self._wc, self._pc), (self._wn, self._pn) = planner.counts
        self._nw, self._dw = planner.neighbour_weight, planner.door_weight
        self._vw = planner.vertical_weight  # None: the vertical neighbours weigh _nw too
        self._hs, self._ls = planner.high_score_weight, planner.low_score_weight
        self._lw = planner.low_level_weight
        # per entry: its counts, its neighbours missing (of them, the vertical ones), its doors
        # not passed, whether no cell of its position holds more (fewer) objects, its level
        self.seen: list[int] = []
        self.chosen: list[int] = []
        self.since_new: list[int] = []
        self.missing: list[int] = []
        self.missing_vertical: list[int] = []
        self.doors: list[int] = []
        self.no_higher: list[int] = []
        self.no_lower: list[int] = []
        self.level: list[int] = []
        self.best = 0  # the best level in the archive
        # per count k: w / (k + 1)^p of each count term; per level below the best: lw^k
        self._tables: list[list[float]] = [[], [], [], []]
        self._base = np.zeros(256)  # weights before the level factor
        self._factor = np.ones(256)
        self._live = np.zeros(256)  # 0 for a state that ended the game: never chosen
        self._dirty: set[int] = set()

    def _table(self, which: int, k: int) -> float:
        table = self._tables[which]
        if k >= len(table):  # extended by numpy, on as many values again
            ks = np.arange(len(table), 2 * k + 2, dtype=np.float64)
            if which == 3:
                more = self._lw**ks
            else:
                w, p = ((self._ws, self._ps), (self._wc, self._pc), (self._wn, self._pn))[which]
                more = w / (ks + 1.0) ** p
            table.extend(more.tolist())
        return table[k]

    def add(self, level: int, terminal: bool) -> int:
        """A new entry, its counts at 0 (its neighbours and doors are set apart)."""
        entry = len(self.seen)
        if entry == len(self._base):  # twice the room
            self._base, self._factor, self._live = (
                np.concatenate([a, np.zeros_like(a)])
                for a in (self._base, self._factor, self._live)
            )
        for counts in (
            self.seen,
            self.chosen,
            self.since_new,
            self.missing,
            self.missing_vertical,
            self.doors,
            self.no_higher,
            self.no_lower,
        ):
            counts.append(0)
        self.level.append(level)
        self._live[entry] = 0.0 if terminal else 1.0
        self._dirty.add(entry)
        self.relevel(entry, level)
        return entry

    def relevel(self, entry: int, level: int) -> None:
        """The entry's state is now one of this level (a new entry's, or a better state's)."""
        was, self.level[entry] = self.level[entry], level
        if self._lw == 1.0:
            return
        best = self.best
        if level > best:
            best = level
        elif was == best and level < was:  # the best may have been this entry's alone
            best = max(self.level)
        if best != self.best:  # every entry's distance to the best changed
            self.best = best
            for e, own in enumerate(self.level):
                self._factor[e] = self._table(3, best - own)
        else:
            self._factor[entry] = self._table(3, best - level)

    def touch(self, entry: int) -> None:
        """The entry's counts, neighbours or doors were changed in place."""
        self._dirty.add(entry)

    def cumulative(self) -> np.ndarray:
        """The cumulative weights of every entry, in entry order (0 for those never chosen)."""
        seen, chosen, since_new, missing, doors = (
            self.seen,
            self.chosen,
            self.since_new,
            self.missing,
            self.doors,
        )
        nw, dw, table, base = self._nw, self._dw, self._table, self._base
        vw, vertical = self._vw, self.missing_vertical
        hs, ls, no_higher, no_lower = self._hs, self._ls, self.no_higher, self.no_lower
        scored = hs != 0.0 or ls != 0.0
        for e in self._dirty:
            # `GoExplore.weights`' sum, in its order
            if vw is None:
                neighbours = nw * missing[e]
            else:
                neighbours = nw * (missing[e] - vertical[e]) + vw * vertical[e]
            w = table(0, seen[e]) + table(1, chosen[e]) + table(2, since_new[e]) + neighbours
            w = w + dw * doors[e]
            if scored:
                w = w + hs * no_higher[e] + ls * no_lower[e]
            base[e] = w
        self._dirty.clear()
        n = len(seen)
        weights = base[:n] if self._lw == 1.0 else base[:n] * self._factor[:n]
        return np.cumsum(weights * self._live[:n])


class GoExplore:
    """Go-Explore's exploration phase (see the module's docstring for each step).

    `doors` says which doors' states the cells hold ("none", "adjacent", "all"). `weights` are
    the prior's action weights (None: uniform over minigrid's seven actions); `seen`, `chosen`
    and `chosen_since_new` are (weight, power) pairs of the selection's count terms. `prior`
    (a `Prior`) replaces `weights` where a planner brings its own (a cloned policy's, say);
    it is asked at the state the simulator stands at. `seeder` (optional, CA-Go-Explore: a
    `RolloutNodes`) offers states to the archive before the first iteration.
    """

    def __init__(
        self,
        explore_steps: int = 16,
        repeat_prob: float = 0.5,
        weights: Sequence[float] | None = None,
        seen: Sequence[float] = (0.1, 0.5),
        chosen: Sequence[float] = (1.0, 0.5),
        chosen_since_new: Sequence[float] = (1.0, 0.5),
        neighbour_weight: float = 1.0,
        reset_on_update: bool = False,
        low_level_weight: float = 1.0,
        door_weight: float = 0.0,
        doors: str = "none",
        name: str = "go_explore",
        vertical_weight: float | None = None,
        high_score_weight: float = 0.0,
        low_score_weight: float = 0.0,
        counting: str = "carrt",
        score: str = "progress",
        batch: int = 1,
        level_in_cell: bool = False,
        cell: str = "domain",
        done_cell: bool = False,
        *,
        prior: Prior | None = None,
        seeder: Any = None,
    ):
        integer("explore_steps", explore_steps, minimum=1)
        if not 0.0 <= repeat_prob < 1.0:
            raise ValueError(f"repeat_prob={repeat_prob!r} is not valid: it must be in [0, 1)")
        self.explore_steps = explore_steps
        self.repeat_prob = float(repeat_prob)
        if prior is None and weights is not None and len(weights) != N_ACTIONS:
            prior = GameWeights(weights)  # a game's actions' (weights=atari: the ALE's 18)
        if prior is None:
            prior = FixedPrior(weights) if weights is not None else FixedPrior.uniform()
        self.prior = prior
        self.counts = []
        for term, pair in (
            ("seen", seen),
            ("chosen", chosen),
            ("chosen_since_new", chosen_since_new),
        ):
            if len(pair) != 2:
                raise ValueError(f"{term}={list(pair)} is not valid: it must be [weight, power]")
            self.counts.append(
                (_nonnegative(f"{term}[0]", pair[0]), _nonnegative(f"{term}[1]", pair[1]))
            )
        self.neighbour_weight = _nonnegative("neighbour_weight", neighbour_weight)
        self.reset_on_update = bool(reset_on_update)
        self.low_level_weight = _nonnegative("low_level_weight", low_level_weight)
        self.door_weight = _nonnegative("door_weight", door_weight)
        self.doors = _choice("doors", doors, DOOR_MODES)
        self.vertical_weight = (
            None if vertical_weight is None else _nonnegative("vertical_weight", vertical_weight)
        )
        self.high_score_weight = _nonnegative("high_score_weight", high_score_weight)
        self.low_score_weight = _nonnegative("low_score_weight", low_score_weight)
        self.counting = _choice("counting", counting, COUNTINGS)
        self.score = _choice("score", score, SCORES)
        self.batch = integer("batch", batch, minimum=1)
        self.level_in_cell = bool(level_in_cell)
        self.cell = _choice("cell", cell, CELL_MODES)
        self.done_cell = bool(done_cell)
        self.name = name
        self.seeder = seeder

    def weights(
        self,
        seen: np.ndarray,
        chosen: np.ndarray,
        since_new: np.ndarray,
        missing: np.ndarray,
        level: np.ndarray | None = None,
        doors: np.ndarray | float = 0.0,
        vertical: np.ndarray | float = 0.0,
        no_higher: np.ndarray | float = 0.0,
        no_lower: np.ndarray | float = 0.0,
    ):
        """The cells' selection weights from their counts, their missing neighbours (`missing`,
        of which `vertical` are above or below), the doors next to them not yet passed
        (`doors`) and whether no cell of their position holds more objects (`no_higher`, 0 or
        1) or fewer (`no_lower`), times `low_level_weight` per level their state lies below the
        best."""
        (ws, ps), (wc, pc), (wn, pn) = self.counts
        if self.vertical_weight is None:
            neighbours = self.neighbour_weight * missing
        else:
            neighbours = (
                self.neighbour_weight * (missing - vertical) + self.vertical_weight * vertical
            )
        weights = (
            ws / (seen + 1.0) ** ps + wc / (chosen + 1.0) ** pc + wn / (since_new + 1.0) ** pn
        ) + neighbours
        weights = weights + self.door_weight * doors
        if self.high_score_weight != 0.0 or self.low_score_weight != 0.0:
            weights = (
                weights + self.high_score_weight * no_higher + self.low_score_weight * no_lower
            )
        if level is not None and self.low_level_weight != 1.0:
            weights = weights * self.low_level_weight ** (level.max() - level)
        return weights

    def resumable(self, problem: Problem) -> bool:
        """Whether a run on `problem` can save and resume its search (carrt.checkpoint): on a
        game beyond minigrid, whose runs are the long ones (minigrid's loop, with its doors,
        rewards and planted bugs, runs in seconds and saves nothing)."""
        return kind_of(problem.sim) != MINIGRID and problem.monitor is None

    def games(self) -> tuple[str, ...]:
        """The game kinds it runs on (carrt.games.contract): every game with fixed weights or a
        cloned policy's prior (which the game loop hands the views, `_explore_game`), and no
        seeder or the rollouts of that prior (CA-Go-Explore: `RolloutNodes.seed_game`);
        minigrid only with any other prior or seeder."""
        prior, seeder = self.prior, self.seeder
        cloned = isinstance(prior, ClonedPrior)
        known = type(prior) in (FixedPrior, GameWeights) or cloned
        rollouts = seeder is None or (
            cloned and type(seeder) is RolloutNodes and seeder.prior is prior
        )
        return (MINIGRID, ATARI) if known and rollouts else (MINIGRID,)

    def check_game(self, game: Any) -> None:
        """One line when the game's cell is not of the kind this planner takes: `cell="domain"`
        (carrt's variant, the Montezuma and Pitfall presets) a domain-knowledge cell, whose
        fields the selector reads (`cell_parts`); `cell="frame"` (the downscaled preset) a
        frame."""
        prior = self.prior
        if kind_of(game) == MINIGRID:
            if type(prior) is GameWeights:  # weights of another game's actions
                raise ValueError(
                    f"planner {self.name}'s weights give {len(prior.weights)} actions, and "
                    f"minigrid has {N_ACTIONS}: choose weights with one per action (weights=ours)"
                )
            return
        if type(prior) in (FixedPrior, GameWeights):  # its weights, one per action of the game
            GameWeights(prior.weights).fit(game.n_actions, self.name)
        parts = getattr(game, "cell_parts", None)
        spec = getattr(game, "cell_spec", None)
        cell = getattr(spec, "name", "?")
        if self.cell == "frame" and parts is not None:
            raise ValueError(
                f"cell={cell} is not valid under planner {self.name}, which takes a frame cell "
                "(Go-Explore's downscaled frame, the reference's generic Atari cell): choose "
                "cell=downscaled, or a domain-knowledge planner (go_explore, "
                "go_explore_ref_montezuma) for this cell"
            )
        if self.cell == "domain" and parts is None:
            raise ValueError(
                f"cell={cell} is not valid under planner {self.name}, which takes a "
                "domain-knowledge cell (level, room, objects, x and y bins, whose fields its "
                "selector reads): choose cell=montezuma (MontezumaRevenge) or cell=room "
                "(Venture, PrivateEye), or planner=go_explore_ref_downscaled for a frame cell"
            )

    @collector_paused
    def explore(
        self,
        problem: Problem,
        rng: np.random.Generator,
        budget: int,
        stop_at_saturation: bool = True,
        progress: Progress | None = None,
        checkpoint: Checkpoint | None = None,
    ) -> ExplorationResult:
        budget = check_budget(budget)
        if kind_of(problem.sim) != MINIGRID:
            return self._explore_game(problem, rng, budget, progress, checkpoint)
        if checkpoint is not None:
            raise ValueError(f"planner {self.name} saves no search on minigrid (`resumable`)")
        sim = problem.sim
        steps_before = sim.steps
        found = Discoveries(problem.reachable)
        monitor = problem.monitor
        cells = CellAbstraction(problem, self.doors, self.cell, self.level_in_cell)
        context, level_of = cells.context, cells.level
        # the score: the state's progress, or the reward along the path (`events` or'ed along
        # it, per entry in `path_events`); the seeder's states are scored by their own events
        path_reward = self.score == "reward"
        events_of, reward_of = cells.events, cells.reward
        score_of = cells.own_reward if path_reward else cells.score
        path_events: list[int] = []
        reference = self.counting == "reference"
        reset_now = self.reset_on_update and not reference  # carrt's: at the replacement
        trace = Trace()  # every archived state's parent and the actions from it

        root = problem.start
        sim.restore(root)
        found.record(position(root), 0)
        prior = self.prior
        prior.start(problem)
        draw = prior.draw

        # the archive: cell -> its entry; per entry its state, the state's score, its trace
        # node and trajectory length; what its selection weight is made of (its counts, its
        # neighbours missing, its level, the doors next to it that no state has stood in yet)
        # and the weights themselves, kept up to date by `ArchiveWeights`
        archive: dict[tuple, int] = {}
        states: list = []
        state_scores: list[int] = []
        nodes: list[int] = []
        lengths: list[int] = []
        selection = ArchiveWeights(self)
        seen, chosen, since_new = selection.seen, selection.chosen, selection.since_new
        missing, doors_ahead, touch = selection.missing, selection.doors, selection.touch
        missing_vertical = selection.missing_vertical
        # the score term's: per position (and level, where the cell holds it), its entries and
        # the objects each one's cell holds
        scored = self.high_score_weight != 0.0 or self.low_score_weight != 0.0
        no_higher, no_lower = selection.no_higher, selection.no_lower
        by_position: dict[tuple, list[tuple[int, int]]] = {}
        added_codes: list[tuple[int, ...]] = []  # per entry, the codes its neighbours were met by
        on_position: dict[tuple[int, int], list[int]] = {}  # per position its entries
        visited = found.seen

        def add(
            cell: tuple, state, node: int, length: int, terminal: bool = False, events: int = -1
        ) -> None:
            entry = selection.add(level_of(state[3]), terminal)
            archive[cell] = entry
            states.append(state)
            if events < 0:
                events = events_of(state[3])
            path_events.append(events)
            state_scores.append(reward_of(events, state[3]) if path_reward else score_of(state[3]))
            nodes.append(node)
            lengths.append(length)
            x, y, ctx = cell
            codes = state[3]
            added_codes.append(codes)
            absent = absent_vertical = 0
            # a neighbour is the cell the same codes make on the next position (with `adjacent`
            # its context holds that position's own doors); the last two are above and below
            for k, (nx, ny) in enumerate(_neighbours(x, y)):
                neighbour = archive.get((nx, ny, context(codes, nx, ny)))
                if neighbour is None:
                    absent += 1
                    absent_vertical += k >= 2
                elif context(added_codes[neighbour], x, y) == ctx:
                    missing[neighbour] -= 1  # the cell it counted as missing, now found
                    missing_vertical[neighbour] -= k >= 2
                    touch(neighbour)
            missing[entry] = absent
            missing_vertical[entry] = absent_vertical
            if scored:
                # the reference's score term (randselectors.py, get_pos_weight): whether no
                # cell of the same position (and level) holds more objects, or fewer
                key = (x, y, ctx[-1]) if self.level_in_cell else (x, y)
                group = by_position.setdefault(key, [])
                group.append((entry, cells.objects(codes, x, y)))
                for e, count in group:
                    higher = int(not any(other > count for _, other in group))
                    lower = int(not any(other < count for _, other in group))
                    if higher != no_higher[e] or lower != no_lower[e] or e == entry:
                        no_higher[e], no_lower[e] = higher, lower
                        touch(e)
            doors_ahead[entry] = sum(door not in visited for door in cells.doors_next_to(x, y))
            on_position.setdefault((x, y), []).append(entry)

        def passed(door: tuple[int, int]) -> None:
            """A state stood in this door for the first time."""
            for near in _neighbours(*door):
                for other in on_position.get(near, ()):
                    doors_ahead[other] -= 1
                    touch(other)

        def replace(known: int, state, score: int, node: int, length: int, events: int) -> None:
            """A better state of the archive's entry `known` (`better`) takes its place; with
            `reset_on_update` its counts start again."""
            states[known] = state
            state_scores[known] = score
            path_events[known] = events
            selection.relevel(known, level_of(state[3]))
            nodes[known] = node
            lengths[known] = length
            if reset_now:
                seen[known] = chosen[known] = since_new[known] = 0
                touch(known)

        add((root[0], root[1], context(root[3], root[0], root[1])), root, 0, 0)

        # Planted bugs (Problem.monitor): every stepped state is checked (a door opened in place
        # makes no new cell); with them a run stops once every bug is found, not at saturation.
        if monitor is not None:
            monitor.check(root, 0, list)
        extras: dict[str, Any] = {}
        if self.seeder is not None:
            # the seeder's states, offered to the archive as the loop offers its own (the same
            # rules, at iteration 0; the loop keeps them inline, where a call a step would
            # cost): one trace node per distinct state, reached by the rollout's actions
            node_of = {root: 0}
            depths = [0]  # per trace node made here, its steps from the start

            def offer(state, parent: int, action: int, terminal: bool, iteration: int):
                node = node_of.get(state)
                new = node is None
                if new:
                    node = node_of[state] = trace.add(parent, (action,))
                    depths.append(depths[parent] + 1)
                length = depths[node]
                cell = (state[0], state[1], context(state[3], state[0], state[1]))
                known = archive.get(cell)
                if known is None:
                    add(cell, state, node, length, terminal)
                    where = (state[0], state[1])
                    if where not in visited and where in cells.door_positions:
                        passed(where)
                    found.record(where, iteration)
                else:
                    seen[known] += 1
                    touch(known)
                    score = score_of(state[3])
                    if not terminal and better(score, length, state_scores[known], lengths[known]):
                        replace(known, state, score, node, length, events_of(state[3]))
                if monitor is not None:
                    monitor.check(state, iteration, lambda n=node: trace.path(n))
                return node if new else None

            extras = self.seeder.seed_nodes(problem, rng, found, offer, node_of, trace.path)
        positions_seeded = len(found)

        stop_saturated = stop_at_saturation and monitor is None
        iteration, episodes, new_cells = 0, 0, 0
        repeat_prob, explore_steps = self.repeat_prob, self.explore_steps
        if monitor is None:
            done = stop_at_saturation and found.saturated
        else:  # (a crash while seeding may have been the last bug: the monitor knows)
            done = stop_at_saturation and monitor.done
        batch, done_cell, draws = self.batch, self.done_cell, 1 + 2 * explore_steps
        # the DONE cell's (done_cell): the best score and length a state that ended the game
        # was reached with (never chosen: it only decides whether an end counts as improved)
        done_score, done_length = -1, budget + 1
        while not done and iteration < budget:
            # select `batch` cells, each with probability proportional to its weight (the
            # weights of the archive as the batch starts, as the reference's choose_cell draws
            # them), and take their states as they are now: each is explored from that state
            n = len(states)
            cum = selection.cumulative()
            us = rng.random(batch * draws).tolist()
            picks = []
            for b in range(batch):
                entry = min(int(np.searchsorted(cum, us[b * draws] * cum[-1], "right")), n - 1)
                picks.append(
                    (
                        entry,
                        states[entry],
                        nodes[entry],
                        lengths[entry],
                        path_events[entry],
                        b * draws,
                    )
                )
            to_reset: set[int] = set()  # the reference's cells_to_reset (reset_on_update)
            for entry, start_state, start_node, start_length, events, at in picks:
                if done or iteration >= budget:
                    break
                chosen[entry] += 1
                since_new[entry] += 1
                touch(entry)
                episodes += 1
                seen_now = {entry}  # the reference's: the cells this exploration has seen
                if reference:
                    seen[entry] += 1
                # return: restore its state (free)
                sim.restore(start_state)
                # explore from it
                actions: list[int] = []
                action = -1
                found_new = False
                state = start_state  # where the sim stands: the prior is asked there
                for k in range(explore_steps):
                    if iteration >= budget:
                        break
                    iteration += 1
                    if action < 0 or us[at + 1 + 2 * k] >= repeat_prob:
                        action = draw(None, state, iteration, us[at + 2 + 2 * k])
                    actions.append(action)
                    try:
                        terminal = sim.step(action)
                    except GameCrash:  # a planted crash: record it, end the episode
                        if monitor is None:
                            raise
                        crash = lambda n=start_node, a=tuple(actions): trace.path_to(n, a)  # noqa: E731
                        if monitor.crashed(iteration, crash) and stop_at_saturation:
                            done = True
                        break
                    state = sim.snapshot()
                    length = start_length + k + 1
                    if path_reward:  # the reward along the path so far
                        events |= events_of(state[3])
                        score = reward_of(events, state[3])
                    if terminal and done_cell:
                        # every end is the one DONE cell (the reference's), never chosen
                        if not path_reward:
                            score = score_of(state[3])
                        if better(score, length, done_score, done_length):
                            done_score, done_length = score, length
                            if reference:
                                since_new[entry] = 0
                        where = (state[0], state[1])
                        if where not in visited and where in cells.door_positions:
                            passed(where)
                        if found.record(where, iteration) and stop_saturated:
                            done = True
                            break
                    else:
                        cell = (state[0], state[1], context(state[3], state[0], state[1]))
                        known = archive.get(cell)
                        if known is None:  # a new cell joins the archive
                            node = trace.add(start_node, tuple(actions))
                            add(cell, state, node, length, terminal, events)
                            found_new = True
                            new_cells += 1
                            if reference:  # seen once, now; its counts reset after the batch
                                known = archive[cell]
                                seen[known] = 1
                                seen_now.add(known)
                                to_reset.add(known)
                                since_new[entry] = 0
                            where = (state[0], state[1])
                            if where not in visited and where in cells.door_positions:
                                passed(where)
                            if found.record(where, iteration) and stop_saturated:
                                done = True
                                break
                        else:
                            if not reference:
                                seen[known] += 1
                                touch(known)
                            elif known not in seen_now:  # once per exploration
                                seen_now.add(known)
                                seen[known] += 1
                                touch(known)
                            if not path_reward:
                                score = score_of(state[3])
                            if not terminal and better(
                                score, length, state_scores[known], lengths[known]
                            ):
                                # a better trajectory to a known cell replaces its state
                                node = trace.add(start_node, tuple(actions))
                                replace(known, state, score, node, length, events)
                                if reference:
                                    to_reset.add(known)
                                    since_new[entry] = 0
                    if monitor is not None:
                        now = lambda n=start_node, a=tuple(actions): trace.path_to(n, a)  # noqa: E731
                        if monitor.check(state, iteration, now) and stop_at_saturation:
                            done = True
                            break
                    if terminal:
                        break
                if found_new:
                    since_new[entry] = 0  # (touched already, when it was chosen)
                if progress is not None and episodes % 256 == 0:
                    progress(iteration, len(found))
            if reference and self.reset_on_update:
                # the reference's --reset_cell_on_update: every cell a batch added or improved
                # starts its counts again once the batch is processed (goexplore.py)
                for known in to_reset:
                    seen[known] = chosen[known] = since_new[known] = 0
                    touch(known)
        if progress is not None:
            progress(iteration, len(found))
        # the nested functions' shared closure, a cycle once compiled: as Frontier.explore does
        add = passed = replace = None
        return ExplorationResult(
            discoveries=found.rows,
            iterations=iteration,
            env_steps=sim.steps - steps_before,
            positions_seeded=positions_seeded,
            saturated_at=found.saturated_at,
            tree_size=len(states),
            extras={
                **extras,
                "archive_cells": len(states),
                "episodes": episodes,
                "best_score": max(state_scores),
                "best_level": max(selection.level),
                **prior.stats(),
            },
        )

    def _explore_game(
        self,
        problem: Problem,
        rng: np.random.Generator,
        budget: int,
        progress: Progress | None,
        checkpoint: Checkpoint | None = None,
    ) -> ExplorationResult:
        """Go-Explore on a game of the contract beyond minigrid (an Atari game), the reference's
        loop (goexplore.py `run_cycle`) over the game's own cells.

        - The archive is keyed by the game's cell (`cell=`) and keeps one state per cell: the
          only states snapshotted (cloned) are those it keeps; every other step asks the game
          its current cell and score (`current_cell`, `current_score`).
        - The score is the reward accumulated along the path (the ALE's), and a cell's state is
          replaced by one of a higher score, or as high and a shorter trajectory (`better`,
          the reference's `should_accept_cell`); the level is part of the cell (Montezuma's),
          so it never trades against the score.
        - An exploration ends at a terminal state (a lost life under `env.life_loss=ends`, the
          reference's end at a death, or the game's end). With `done_cell` every such state is
          the one DONE cell (never chosen; an improvement of it counts as the reference counts
          it); without, a terminal state never joins the archive. Either way its cell counts
          as found, reached, and every step it cost counts.
        - The selection's terms read the cell's parts (`game.cell_parts`): its missing
          neighbours (the reference's, across rooms past the archive's range of bins), the
          score term over the cells of its place (the keys held), its level; a frame cell has
          none of them. `door_weight` and `doors` are minigrid's and count nothing here.
        - A prior that reads the state's first-person view (a `ClonedPrior`: CA-Go-Explore) is
          handed it (`draw_view`): after a step the game's screen is the state's own, so its
          view is read there; a state the loop restores (a cell's, to explore from it) has a
          stale screen, and its parent was seldom snapshotted, so the archive keeps each kept
          state's view beside it, read when the state is snapshotted (only while a draw may
          read one: until `views_until`, the prior's switch to the hand weights). A prior of
          fixed weights reads no view, and the archive keeps none.
        - A seeder (CA-Go-Explore's rollouts, `RolloutNodes.seed_game`) offers each state it
          reaches before the first iteration as an exploration's step offers its own (a new
          cell joins, a known cell's state is replaced by a better one), counted as carrt
          counts; its steps count in env_steps, what it finds at iteration 0, each kept state's
          trace being the rollout's actions from the start.
        """
        sim = problem.sim
        steps_before = sim.steps
        parts = sim.cell_parts
        trace = Trace()  # each kept state's parent and the actions from it: the found paths
        found = problem.traced_discoveries(trace.path)
        prior = self.prior
        if type(prior) in (FixedPrior, GameWeights):  # over the game's actions (`fit`)
            prior = GameWeights(prior.weights)
        prior = fit_prior(prior, sim.n_actions, self.name)
        prior.start(problem)
        draw = prior.draw
        # a prior that reads views is handed them (the docstring): the archive keeps a state's
        # view if a draw after its iteration may read it, before `view_until`
        viewing = isinstance(prior, ClonedPrior)
        draw_view = prior.draw_view if viewing else None
        view_until = prior.views_until if viewing else 0
        view_of = sim.first_person_view
        step, restore, snapshot = sim.step, sim.restore, sim.snapshot
        current_cell, current_score = sim.current_cell, sim.current_score
        reference = self.counting == "reference"
        reset_now = self.reset_on_update and not reference  # carrt's: at the replacement
        done_cell = self.done_cell
        repeat_prob, explore_steps = self.repeat_prob, self.explore_steps

        # the archive: cell -> its entry; per entry its state, score, trace node, trajectory
        # length and cell; its selection weight's terms in `selection`
        archive: dict[Any, int] = {}
        states: list = []
        state_scores: list[float] = []
        nodes: list[int] = []
        lengths: list[int] = []
        cells_of: list = []
        views: list = []  # per entry its state's view (bytes), with a prior that reads views
        selection = ArchiveWeights(self)
        scored = parts is not None and (self.high_score_weight or self.low_score_weight)
        by_place: dict[Any, list[tuple[int, int]]] = {}
        # per missing neighbour (a cell not in the archive), the entries that count it, and
        # whether it is their vertical one; the archive's range of x and y bins
        waiting: dict[Any, list[tuple[int, bool]]] = {}
        bounds: list[tuple[int, int]] = []
        iteration = episodes = ended = 0
        # the DONE cell's best score and length (the reference's Cell(): -inf, inf)
        done_score, done_length = -math.inf, math.inf
        extras: dict[str, Any] = {}  # the seeder's
        positions_seeded = 1
        # what a save does not hold: the rerun's own set-up (carrt.checkpoint)
        externals = {"game": sim, "problem": problem, "planner": self, **problem.externals()}
        saved = checkpoint.load(externals) if checkpoint is not None else None
        if saved is not None:  # resumed at the batch boundary it was saved at
            (
                trace,
                found,
                archive,
                states,
                state_scores,
                nodes,
                lengths,
                cells_of,
                views,
                selection,
                by_place,
                waiting,
                bounds,
            ) = saved["archive"]
            iteration, episodes, ended, done_score, done_length, steps_before = saved["counts"]
            extras, positions_seeded = saved["seeded"]
            rng.bit_generator.state = saved["rng"]
            problem.resume(saved["problem"])
            prior.resume(saved["prior"])
            sim.resume(saved["game"])
        discovered = found.seen
        seen, chosen, since_new = selection.seen, selection.chosen, selection.since_new
        missing, missing_vertical, touch = (
            selection.missing,
            selection.missing_vertical,
            selection.touch,
        )
        no_higher, no_lower = selection.no_higher, selection.no_lower
        offsets = ((1, 0), (-1, 0), (0, 1), (0, -1))  # the last two vertical

        def count_neighbours(entry: int) -> None:
            cell = cells_of[entry]
            xs, ys = bounds
            absent = vertical = 0
            for k, (dx, dy) in enumerate(offsets):
                neighbour = parts.neighbour(cell, dx, dy, xs, ys)
                if neighbour is None or neighbour not in archive:
                    absent += 1
                    vertical += k >= 2
                    if neighbour is not None:
                        waiting.setdefault(neighbour, []).append((entry, k >= 2))
            missing[entry], missing_vertical[entry] = absent, vertical
            touch(entry)

        def add(
            cell: Any, state: Any, node: int, length: int, score: float, view: Any = None
        ) -> int:
            entry = selection.add(parts.level(cell) if parts is not None else 0, False)
            archive[cell] = entry
            states.append(state)
            state_scores.append(score)
            nodes.append(node)
            lengths.append(length)
            cells_of.append(cell)
            if viewing:
                views.append(view)
            if parts is None:
                return entry
            x, y = parts.xy(cell)
            if not bounds:
                bounds[:] = [(x, x), (y, y)]
            (x0, x1), (y0, y1) = bounds
            if x0 <= x <= x1 and y0 <= y <= y1:
                for e, vertical in waiting.pop(cell, ()):
                    missing[e] -= 1
                    missing_vertical[e] -= vertical
                    touch(e)
                count_neighbours(entry)
            else:  # the range grew: every neighbour past its edge moved (the reference's
                # update_all)
                bounds[:] = [(min(x0, x), max(x1, x)), (min(y0, y), max(y1, y))]
                waiting.clear()
                for e in range(len(cells_of)):
                    count_neighbours(e)
            if scored:
                # the reference's score term (randselectors.py get_pos_weight): whether no cell
                # of the same place (level, room, x, y) holds more objects, or fewer
                group = by_place.setdefault(parts.place(cell), [])
                group.append((entry, parts.objects(cell)))
                for e, count in group:
                    higher = int(not any(other > count for _, other in group))
                    lower = int(not any(other < count for _, other in group))
                    if higher != no_higher[e] or lower != no_lower[e] or e == entry:
                        no_higher[e], no_lower[e] = higher, lower
                        touch(e)
            return entry

        def replace(
            known: int, state: Any, score: float, node: int, length: int, view: Any = None
        ) -> None:
            states[known] = state
            state_scores[known] = score
            nodes[known] = node
            lengths[known] = length
            if viewing:
                views[known] = view
            if reset_now:
                seen[known] = chosen[known] = since_new[known] = 0
                touch(known)

        def offer(actions: list[int], terminal: bool, view: Any) -> None:
            """A seeder's state, the game standing at it, `actions` from the start (a rollout's
            steps so far): as an exploration's step, at iteration 0, counted as carrt counts."""
            nonlocal done_score, done_length
            if len(actions) == 1:  # a rollout's first step: its trace starts at the start
                chain[:] = [0, 0]
            cell, score, length = current_cell(), current_score(), len(actions)

            def node() -> int:  # the trace to here: the rollout's actions since its last node
                chain[0] = trace.add(chain[0], tuple(actions[chain[1] :]))
                chain[1] = length
                return chain[0]

            if terminal:
                if cell not in discovered:
                    found.record(cell, 0, node())
                if done_cell and better(score, length, done_score, done_length):
                    done_score, done_length = score, length
                return
            if 0 >= view_until:  # no draw reads it
                view = None
            known = archive.get(cell)
            if known is None:
                here = node()
                add(cell, snapshot(), here, length, score, view)
                if cell not in discovered:
                    found.record(cell, 0, here)
                return
            seen[known] += 1
            touch(known)
            if better(score, length, state_scores[known], lengths[known]):
                replace(known, snapshot(), score, node(), length, view)

        chain = [0, 0]  # the trace node a rollout's kept states chain from, and its length
        root = problem.start
        if saved is None:
            restore(root)
            root_cell = sim.cell(root)
            found.record(root_cell, 0, 0)
            root_view = view_of().tobytes() if viewing else None
            add(root_cell, root, 0, 0, current_score(), root_view if 0 < view_until else None)
            if self.seeder is not None:
                extras = self.seeder.seed_game(problem, rng, found, root_view, offer)
                positions_seeded = len(found)

        draws = 1 + 2 * explore_steps
        while iteration < budget:
            # select `batch` cells from one set of weights (the reference's choose_cell), each
            # explored from the state it has now
            n = len(states)
            cum = selection.cumulative()
            us = rng.random(self.batch * draws).tolist()
            picks = []
            for b in range(self.batch):
                entry = min(int(np.searchsorted(cum, us[b * draws] * cum[-1], "right")), n - 1)
                view = views[entry] if viewing else None  # its state's, as drawn
                picks.append((entry, states[entry], nodes[entry], lengths[entry], b * draws, view))
            to_reset: set[int] = set()  # the reference's cells_to_reset
            for entry, start_state, start_node, start_length, at, view in picks:
                if iteration >= budget:
                    break
                chosen[entry] += 1
                since_new[entry] += 1
                touch(entry)
                episodes += 1
                seen_now = {entry}  # the cells this exploration has seen (the reference's)
                if reference:
                    seen[entry] += 1
                # return: restore its state (free)
                restore(start_state)
                # explore from it: each step repeats the last action with `repeat_prob`
                actions: list[int] = []
                action = -1
                found_new = False
                for k in range(explore_steps):
                    if iteration >= budget:
                        break
                    iteration += 1
                    if action < 0 or us[at + 1 + 2 * k] >= repeat_prob:
                        if viewing:  # the view of where the game stands (its cell's at k = 0)
                            if k and iteration < view_until:
                                view = view_of().tobytes()
                            action = draw_view(view, iteration, us[at + 2 + 2 * k])
                        else:
                            action = draw(None, None, iteration, us[at + 2 + 2 * k])
                    actions.append(action)
                    terminal = step(action)
                    cell = current_cell()
                    score = current_score()
                    length = start_length + k + 1
                    if terminal:  # reached, found, never explored from: the exploration ends
                        ended += 1
                        if cell not in discovered:
                            found.record(cell, iteration, trace.add(start_node, tuple(actions)))
                        if done_cell and better(score, length, done_score, done_length):
                            done_score, done_length = score, length
                            if reference:
                                since_new[entry] = 0
                        break
                    known = archive.get(cell)
                    if known is None:  # a new cell joins the archive
                        node = trace.add(start_node, tuple(actions))
                        here = view_of().tobytes() if iteration < view_until else None
                        new = add(cell, snapshot(), node, length, score, here)
                        if cell not in discovered:
                            found.record(cell, iteration, node)
                        found_new = True
                        if reference:  # seen once, now; its counts reset after the batch
                            seen[new] = 1
                            seen_now.add(new)
                            to_reset.add(new)
                            since_new[entry] = 0
                        continue
                    if not reference:
                        seen[known] += 1
                        touch(known)
                    elif known not in seen_now:  # once per exploration
                        seen_now.add(known)
                        seen[known] += 1
                        touch(known)
                    if better(score, length, state_scores[known], lengths[known]):
                        # a better trajectory to a known cell replaces its state
                        node = trace.add(start_node, tuple(actions))
                        here = view_of().tobytes() if iteration < view_until else None
                        replace(known, snapshot(), score, node, length, here)
                        if reference:
                            to_reset.add(known)
                            since_new[entry] = 0
                if found_new:
                    since_new[entry] = 0
                if progress is not None and episodes % 256 == 0:
                    progress(iteration, len(found))
            if reference and self.reset_on_update:
                # --reset_cell_on_update: every cell the batch added or improved starts again
                for known in to_reset:
                    seen[known] = chosen[known] = since_new[known] = 0
                    touch(known)
            if checkpoint is not None and iteration < budget and checkpoint.due():
                search = {
                    # the states' parents first (carrt.checkpoint.lineage)
                    "lineage": sim.lineage(states),
                    "archive": (
                        trace,
                        found,
                        archive,
                        states,
                        state_scores,
                        nodes,
                        lengths,
                        cells_of,
                        views,
                        selection,
                        by_place,
                        waiting,
                        bounds,
                    ),
                    "counts": (iteration, episodes, ended, done_score, done_length, steps_before),
                    "seeded": (extras, positions_seeded),
                    "rng": rng.bit_generator.state,
                    "problem": problem.run_state(),
                    "prior": prior.run_state(),
                    "game": sim.run_state(),
                }
                checkpoint.save(iteration, search, externals)
        if progress is not None:
            progress(iteration, len(found))
        sim.restore(root)
        # the nested functions' shared closure, a cycle once compiled
        add = replace = count_neighbours = offer = None  # noqa: F811, F841
        return ExplorationResult(
            discoveries=found.rows,
            iterations=iteration,
            env_steps=sim.steps - steps_before,
            positions_seeded=positions_seeded,
            saturated_at=None,
            tree_size=len(states),
            extras={
                **extras,
                "archive_cells": len(states),
                "episodes": episodes,
                "explorations_ended": ended,
                "best_score": max(state_scores),
                "best_level": max(selection.level),
                **prior.stats(),
            },
        )


def ca_go_explore(
    policy,
    smoothing,
    fallback: Sequence[float],
    rollouts: int,
    rollout_steps: int,
    rollout_prior: str = "cloned",
    name: str = "ca_go_explore",
    **go_explore: Any,
) -> GoExplore:
    """CA-RRT's two ideas on Go-Explore, as `ca_frontier` puts them on Frontier: the cloned
    policy's rollouts as the archive's first cells, and its smoothed probabilities (the hand
    weights `fallback` past the cutoff) as the exploration's prior. `go_explore` holds
    GoExplore's other settings (explore_steps, doors, ...); the prior replaces its weights."""
    if "weights" in go_explore:
        raise ValueError(
            "ca_go_explore draws from the cloned prior, not from weights: its hand weights are "
            "`fallback`, drawn from once the smoothing reaches its cutoff"
        )
    prior = StateClonedPrior(policy, smoothing, fallback)
    seeder = RolloutNodes(prior, rollouts, rollout_steps, rollout_prior)
    return GoExplore(name=name, prior=prior, seeder=seeder, **go_explore)
