"""Frontier: our strongest planner without a demonstration or the map.

A best-first search over (node, action) pairs, each node a full game state as in the RRTs'
trees, that tries each node's untried actions before repeating any (it never repeats one: an
action from a state always gives the same state), cheapest route to an unknown position first.
What it knows is what a tester knows of a game, not its map: the game's state (where the agent
stands and faces, the mutable objects' codes: where keys and doors are, whether a door is open,
what is carried) and its rules (forward moves one cell unless something blocks it, turns turn,
pickup needs a pickable object ahead and empty hands, drop a free cell ahead and something
carried, toggle an object ahead, done does nothing). Walls it learns by bumping into them.

Each pending (node, action) has a class, smallest first:

0. forward onto a position never visited, not known to be a wall;
1. a turn that faces such a position (2: the second turn towards the one behind);
2. toggling a closed door ahead, picking up an object ahead;
3. a step onto a position not yet visited in this context, what is carried and the doors'
   states (a key in hand, a lock opened: the places they may now lead to; a key dropped
   somewhere is no new context), or dropping what is carried onto a free cell;
4. any other action that may change the state.

Actions that the rules say change nothing (pickup with nothing pickable ahead, drop with empty
hands, forward into a known wall or a closed door, done) are never tried, unless the run hunts
bugs (`noops`): a bug may live in what the rules call a no-op (a pickup that crashes the game),
so then each pose (position and heading) has each of them tried once, after classes 0-2 and
before 3. Classes are
re-evaluated when a pair is taken (they only grow as the map becomes known), so the search is
exact best-first on current knowledge. Ties are broken by random keys drawn from the run's
seed, or, given a prior (CA-Frontier), by exponential-race keys on the prior's probabilities
(Gumbel keys, exponentiated), so that among equally promising pairs the prior's favourites come
first, each with its probability.

Not a configuration of the RRT loop: a node's choice depends on what earlier steps taught (a
forward that did not move marks a wall), which the loop's sampler, index and prior never see.
One iteration = one step, like the RRTs'.

On a game beyond minigrid (an Atari game), whose rules say nothing of an action before it is
stepped, the same search runs over cells, each action held until the cell changes, its classes
read from the joystick's direction and the cell's place: carrt.planners.game_frontier.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from minigrid.core.world_object import Door

from carrt.checkpoint import Checkpoint
from carrt.games.contract import ATARI, MINIGRID, kind_of
from carrt.planners.base import (
    Discoveries,
    ExplorationResult,
    Problem,
    Progress,
    check_budget,
    collector_paused,
)
from carrt.planners.game_frontier import explore_game
from carrt.planners.priors import ClonedPrior, Prior
from carrt.planners.seeders import RolloutSeeder
from carrt.planners.trace import GameCrash
from carrt.state import (
    DONE,
    DROP,
    DX,
    DY,
    FORWARD,
    LEFT,
    LOC_CARRIED,
    LOC_GRID,
    PICKUP,
    RIGHT,
    STATE_BITS,
    STATE_MASK,
    TOGGLE,
    position,
)

# the actions that may change a state, in the order they are pushed
ACTIONS = (FORWARD, LEFT, RIGHT, TOGGLE, PICKUP, DROP)
SKIP = 99  # a class for pairs that can no longer change anything
N_CLASSES = 6  # the classes 0-4 of the module's docstring, and PROBE
PROBE = 5  # a no-op tried once at a pose, when hunting bugs
ORDER = (0, 1, 2, PROBE, 3, 4)  # the order the classes are served in
NOOPS = (PICKUP, DROP, TOGGLE, DONE)  # the actions a probe tries where the rules say no-op
NOOP_MODES = ("auto", "never", "probe")
# Without a prior, a pair's key is its uniform number u, which numpy draws as a multiple of
# 2**-53: the heap holds u * 2**53 and the pair in one integer, compared faster than the tuple
# (u, pair) and in the same order
TWO_53 = float(1 << 53)
PAIR_BITS = 40  # node * 8 + action below 2**40: the nodes of any budget
PAIR_MASK = (1 << PAIR_BITS) - 1
# With a prior, a pair's key is E / p, E = -log u an exponential draw and p the prior's
# probability of its action: the smallest of such keys is a draw in proportion to p (an
# exponential race, the Gumbel-max trick exponentiated: log(E / p) is the Gumbel key -(log p + G),
# one log a draw instead of one a draw and one a pair). The heap holds it as the integer
# E / p * 2**64 (exact for keys from 2**-12 up, a 2**-64 grid below), with the pair, in one
# integer too
TWO_64 = float(1 << 64)
# A weight of at most TINY counts as none (E / p * 2**64 stays finite above it), and an action
# the prior gives none comes after every other of its class: LAST is above every key
TINY = 2.0**-900
LAST = 1 << 1000
U_FLOOR = 1e-300  # u = 0 (numpy draws it once in 2**53) as this: E finite


def exponential_key(p: float, e: float) -> int:
    """The heap key of an action of weight p given the exponential draw e (0 < e <= -log
    U_FLOOR)."""
    return int(e / p * TWO_64) if p > TINY else LAST


class _Objects:
    """What the object codes say about a cell: per codes tuple, the cell index -> (slot, code)
    of each object on the grid, and the carried slot. Cached by the codes tuple."""

    def __init__(self, problem: Problem):
        sim = problem.sim
        self.door = [isinstance(obj, Door) for obj in sim.objects]
        self.pickable = [obj.can_pickup() for obj in sim.objects]
        self._cache: dict[tuple[int, ...], tuple[dict[int, tuple[int, int]], int]] = {}
        self._context: dict[tuple[int, ...], tuple] = {}
        self._info: dict[tuple[int, ...], tuple] = {}
        self._numbers: dict[tuple, int] = {}  # context -> its number

    def info(self, codes: tuple[int, ...]) -> tuple:
        """`of`, the number of `context`, a dict for the caller's use with these codes (the
        search keeps the cells around each position there) and the number of the codes, in
        one look-up: what the search asks of every new state (numbers hash faster than the
        tuples they stand for)."""
        known = self._info.get(codes)
        if known is None:
            context = self.context(codes)
            number = self._numbers.setdefault(context, len(self._numbers))
            known = self._info[codes] = (*self.of(codes), number, {}, len(self._info))
        return known

    def context(self, codes: tuple[int, ...]) -> tuple:
        """What is carried and the doors' codes: the state beyond where the agent stands that
        makes a position worth visiting again."""
        ctx = self._context.get(codes)
        if ctx is None:
            ctx = self._context[codes] = (
                self.of(codes)[1],
                tuple(code for code, is_door in zip(codes, self.door, strict=True) if is_door),
            )
        return ctx

    def of(self, codes: tuple[int, ...]) -> tuple[dict[int, tuple[int, int]], int]:
        known = self._cache.get(codes)
        if known is None:
            on, carried = {}, -1
            for slot, code in enumerate(codes):
                loc = code >> STATE_BITS
                if loc >= LOC_GRID:
                    on[loc - LOC_GRID] = (slot, code & STATE_MASK)
                elif loc == LOC_CARRIED:
                    carried = slot
            known = self._cache[codes] = (on, carried)
        return known


class RolloutNodes:
    """CA-Frontier's seeding, CA-RRT's (the paper's Algorithm 1, lines 3-8): K rollouts of N
    steps of the cloned policy from the start state, actions drawn as CA-RRT's rollouts draw
    them (`draw`: "cloned", pi_BC itself, the paper's; or "smoothed", the smoothed prior at
    iteration 0; see `carrt.planners.seeders.RolloutSeeder`); every state visited joins as a
    node (`seed_nodes`, recording its cell, `Problem.cell`), or on a game beyond minigrid is
    offered to Go-Explore's archive (`seed_game`). Rollout steps are counted in env_steps, not
    in iterations."""

    def __init__(self, prior: Prior, rollouts: int, steps: int, draw: str = "cloned"):
        self.prior = prior
        self.rollouts, self.steps, self.draw = RolloutSeeder.settings(rollouts, steps, draw, prior)

    def seed_nodes(
        self, problem: Problem, rng: np.random.Generator, found: Discoveries, add, node_of, path
    ):
        sim = problem.sim
        draw = self.prior.draw_cloned if self.draw == "cloned" else self.prior.draw
        root = problem.start
        cell = problem.cell  # minigrid's: the position
        for _ in range(self.rollouts):
            sim.restore(root)
            node, state = 0, root
            for u in rng.random(self.steps).tolist():
                action = draw(node, state, 0, u)
                try:
                    terminal = sim.step(action)
                except GameCrash:  # a planted crash while seeding: found at iteration 0
                    if problem.monitor is None:
                        raise
                    problem.monitor.crashed(0, lambda n=node, a=action: path(n) + [a])
                    sim.restore(state)  # and the rollout goes on from where it was
                    continue
                state = sim.snapshot()
                new = add(state, node, action, terminal, 0)
                found.record(cell(state), 0)
                node = node_of[state] if new is None else new
                if terminal:
                    break
        return self._extras(found)

    def seed_game(self, problem: Problem, rng: np.random.Generator, found, root_view, offer):
        """The same rollouts on a game beyond minigrid (Go-Explore's game loop), from the same
        stream: each draw is the prior's at the view of the state the game stands at (the
        start's is `root_view`, kept by the loop: a restored state's screen is stale), read
        after each step while the screen is the state's own; `offer(actions, terminal, view)`
        hands the loop each state reached, the game standing at it, by the actions from the
        start (their trace: no node is shared by states the game tells apart only by a
        snapshot's key), and its view (None at a terminal state). No state is snapshotted here:
        the loop clones those it keeps. The prior must draw by view (a `ClonedPrior`)."""
        sim = problem.sim
        prior = self.prior
        draw = prior.draw_cloned_view if self.draw == "cloned" else prior.draw_view
        view_of, step = sim.first_person_view, sim.step
        root = problem.start
        for _ in range(self.rollouts):
            sim.restore(root)
            actions: list[int] = []
            here = root_view
            for u in rng.random(self.steps).tolist():
                action = draw(here, 0, u)
                actions.append(action)
                terminal = step(action)
                here = None if terminal else view_of().tobytes()
                offer(actions, terminal, here)
                if terminal:
                    break
        return self._extras(found)

    def _extras(self, found) -> dict[str, Any]:
        return {
            "rollout_positions": len(found),
            "rollouts": self.rollouts,
            "rollout_steps": self.steps,
            "rollout_prior": self.draw,
        }


class Frontier:
    """See the module's docstring. `prior` (optional) orders pairs within a class; `seeder`
    (optional, CA-Frontier) adds states before the first iteration."""

    # On a game beyond minigrid (an Atari game) its search is carrt.planners.game_frontier's:
    # the classes read the joystick's direction and the cell's place, since the game gives no
    # rules to predict a step by
    games = (MINIGRID, ATARI)

    def __init__(
        self,
        name: str = "frontier",
        noops: str = "auto",
        *,
        prior: Prior | None = None,
        seeder: Any = None,
        hold: int | None = None,
    ):
        if noops not in NOOP_MODES:
            raise ValueError(f"noops={noops!r} is not valid: valid values are {list(NOOP_MODES)}")
        if hold is not None and (isinstance(hold, bool) or not isinstance(hold, int) or hold < 1):
            raise ValueError(f"planner.hold={hold!r} is not valid: it must be an integer >= 1")
        self.name = name
        self.noops = noops  # auto: probe them when the run hunts bugs (a Problem.monitor)
        self.prior = prior
        self.seeder = seeder
        self.hold = hold  # on a game beyond minigrid: the steps an action is held at most

    def resumable(self, problem: Problem) -> bool:
        """Whether `explore` saves and resumes on this problem: on a game beyond minigrid (its
        runs last hours); a minigrid run lasts seconds."""
        return kind_of(problem.sim) != MINIGRID and problem.monitor is None

    def check_game(self, game: Any) -> None:
        if kind_of(game) != MINIGRID and self.hold is None:
            raise ValueError(
                f"planner {self.name} needs planner.hold on {getattr(game, 'env_id', 'a game')}: "
                "the most steps an action is held (conf/planner/frontier.yaml)"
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
            return explore_game(self, problem, rng, budget, progress, checkpoint)
        sim = problem.sim
        steps_before = sim.steps
        width, height = sim.width, sim.height
        found = Discoveries(problem.reachable)
        monitor = problem.monitor
        objects = _Objects(problem)
        of, info, door, pickable = objects.of, objects.info, objects.door, objects.pickable
        info_of = objects._info.get
        prior = self.prior
        if prior is not None:
            prior.start(problem)
        probing = self.noops == "probe" or (self.noops == "auto" and monitor is not None)
        probes: set[int] = set()  # pose * 8 + action of every no-op probe pushed
        # randoms drawn ahead: one per action pushed, the probes' too
        reserve = len(ACTIONS) + (len(NOOPS) if probing else 0)

        states: list = []
        parents: list[int] = []
        moves: list[int] = []
        node_of: dict = {}
        # every node's state as a number, ((codes' number * height + y) * width + x) * 4 + d:
        # what the turns ask of node_of, faster; and per node what its classes are made of
        # (the cells around it, its context's number, the carried slot, its number less d, d)
        numbers: set[int] = set()
        facts: list[tuple] = []
        visited: set[tuple[int, int]] = found.seen
        wall: set[int] = set()  # cells that forward never entered with nothing on them
        # (x, y, context) visited, the context being what is carried and the doors' states (by
        # its number, `_Objects.info`): a position is new again with a key in hand or a lock
        # opened, not with a key dropped. Each as the number y * width + x + context * n_cells.
        seen_carried: set[int] = set()
        n_cells = width * height
        # One heap per class: the smallest class's smallest pair is the same pair as the
        # smallest (class, key, node, action) of one heap, found with fewer comparisons. A pair
        # is (its key, node * 8 + action), the same order as (key, node, action), as one
        # integer (TWO_53, `exponential_key`).
        heaps: list[list] = [[] for _ in range(N_CLASSES)]
        randoms: list[float] = []  # uniform draws, or given a prior their E = -log u
        # what `add` calls at every node, bound once (the prior's after its start, which may
        # bind the run's own: `ClonedPrior.start`)
        pop, push = randoms.pop, heapq.heappush
        weigh = prior.action_weights if prior is not None else None
        bugs_found: list[int] = []  # the iteration at which every planted bug was found
        # per cell index, the cell ahead in each direction: ((x, y), index), None outside the
        # grid (the position made once, for the look-ups in `visited`)
        ahead_of = [
            [
                ((x + DX[d], y + DY[d]), (y + DY[d]) * width + x + DX[d])
                if 0 <= x + DX[d] < width and 0 <= y + DY[d] < height
                else None
                for d in range(4)
            ]
            for y in range(height)
            for x in range(width)
        ]

        def path(node: int) -> list[int]:
            actions = []
            while node > 0:
                actions.append(moves[node])
                node = parents[node]
            return actions[::-1]

        def around(x: int, y: int, on, known: dict) -> tuple:
            """The four cells around (x, y), by direction, with these codes (`known`, from
            `info`, keeps them): ((x, y), index, the object on it or None) each, None outside."""
            index = y * width + x
            cells = known.get(index)
            if cells is None:
                found = []
                for c in ahead_of[index]:  # (a loop: a comprehension would capture `on`)
                    found.append(None if c is None else (c[0], c[1], on.get(c[1])))
                # a tuple, as is each node's record of it: the collector can leave both be
                cells = known[index] = tuple(found)
            return cells

        def ahead_class(cell, ctx: int) -> int:
            """The class of stepping forward onto `cell` (from `around`) in context `ctx`."""
            if cell is None:
                return SKIP
            at, index, obj = cell
            if index in wall:
                return SKIP
            if obj is not None and not (door[obj[0]] and obj[1] == 0):
                return SKIP  # a closed door or an object: forward cannot enter
            if at not in visited:
                return 0
            if index + ctx * n_cells not in seen_carried:
                return 3
            return 4

        def interact_class(action: int, cell, carried: int) -> int:
            """The class of toggle, pickup or drop onto `cell` (from `around`)."""
            if cell is None:
                return SKIP
            obj = cell[2]
            if action == TOGGLE:
                if obj is None:
                    return SKIP
                return 2 if door[obj[0]] and obj[1] != 0 else 4
            if action == PICKUP:
                return 2 if obj is not None and carried < 0 and pickable[obj[0]] else SKIP
            # DROP
            return SKIP if carried < 0 or obj is not None or cell[1] in wall else 3

        def face_class(cell, ctx: int, carried: int) -> int:
            """The best class of what can be done facing `cell` (from `around`): the least of
            `ahead_class` and `interact_class`'s toggle, pickup and drop, in one pass (it runs
            for both turns of every node)."""
            if cell is None:
                return SKIP
            at, index, obj = cell
            if obj is None:  # forward, or a drop
                if index in wall:
                    return SKIP
                if at not in visited:
                    return 0
                if carried >= 0 or index + ctx * n_cells not in seen_carried:
                    return 3
                return 4
            slot, code = obj
            if door[slot]:
                if code != 0:  # a closed door: toggle it
                    return 2
                if index in wall:  # (toggling an open door: class 4)
                    return 4
                if at not in visited:  # forward through it
                    return 0
                return 3 if index + ctx * n_cells not in seen_carried else 4
            return 2 if carried < 0 and pickable[slot] else 4  # pick it up, or toggle it

        def turn_class(action: int, d: int, base: int, carried: int, ctx: int, cells) -> int:
            """The class of a turn from the state numbered base + d."""
            turned = (d - 1) & 3 if action == LEFT else (d + 1) & 3
            if base + turned in numbers:  # the state it leads to is known
                return SKIP
            c = face_class(cells[turned], ctx, carried)
            if c == 0:
                return 1
            if action == LEFT and face_class(cells[(d + 2) & 3], ctx, carried) == 0:
                return 2
            return c if c >= 2 else 2  # face_class gives 0, 2, 3, 4 or SKIP: never 1

        def classify(node: int, action: int) -> int:
            cells, ctx, carried, base, d = facts[node]
            if action == LEFT or action == RIGHT:
                return turn_class(action, d, base, carried, ctx, cells)
            cell = cells[d]
            if action == FORWARD:
                return ahead_class(cell, ctx)
            if action == DONE:
                return PROBE
            c = interact_class(action, cell, carried)
            return PROBE if c == SKIP and probing else c

        log = math.log

        def add(state, parent: int, action: int, terminal: bool, iteration: int) -> int | None:
            """A new state joins (the sim stands at it); its pairs are pushed."""
            node = len(states)
            if node_of.setdefault(state, node) != node:  # known (one hash, not two)
                return None
            states.append(state)
            parents.append(parent)
            moves.append(action)
            x, y, d, codes = state
            # `info` and `around`, their look-ups inline (the calls only to fill them)
            facts_of = info_of(codes)
            on, carried, ctx, known, number = info(codes) if facts_of is None else facts_of
            base = ((number * height + y) * width + x) * 4
            numbers.add(base + d)
            cells = known.get(y * width + x)
            if cells is None:
                cells = around(x, y, on, known)
            facts.append((cells, ctx, carried, base, d))
            seen_carried.add(y * width + x + ctx * n_cells)
            # (node bound as a default: captured, it would be a cell made at every call)
            if monitor is not None and monitor.check(state, iteration, lambda n=node: path(n)):
                bugs_found.append(iteration)  # every planted bug found
            if terminal:
                return node
            # every action's class, the four cells around looked at once; the pairs to push,
            # in ACTIONS' order, then the probes (lists, not pairs of tuples: at every node)
            ahead = cells[d]
            actions: list[int] = []
            classes: list[int] = []
            c = ahead_class(ahead, ctx)
            if c != SKIP:
                actions.append(FORWARD)
                classes.append(c)
            # the two turns: `turn_class`, inline
            if base + ((d - 1) & 3) not in numbers:
                c = face_class(cells[(d - 1) & 3], ctx, carried)
                if c == 0:
                    c = 1
                elif face_class(cells[(d + 2) & 3], ctx, carried) == 0:
                    c = 2
                if c != SKIP:
                    actions.append(LEFT)
                    classes.append(c)
            if base + ((d + 1) & 3) not in numbers:
                c = face_class(cells[(d + 1) & 3], ctx, carried)
                if c != SKIP:
                    actions.append(RIGHT)
                    classes.append(1 if c == 0 else c)
            if ahead is not None and (ahead[2] is not None or carried >= 0):
                for a in (TOGGLE, PICKUP, DROP):
                    c = interact_class(a, ahead, carried)
                    if c != SKIP:
                        actions.append(a)
                        classes.append(c)
            if probing and ahead is not None:  # each no-op once per pose, on its first node
                pose = (y * width + x) * 4 + d
                for a in NOOPS:
                    key = pose * 8 + a
                    if key not in probes and a not in actions:  # a no-op here too
                        probes.add(key)
                        actions.append(a)
                        classes.append(PROBE)
            if len(randoms) < reserve:
                drawn = rng.random(4096).tolist()
                if prior is None:
                    randoms.extend(drawn)
                else:  # each draw's E = -log u, for its exponential key
                    randoms.extend([-log(u if u > 0.0 else U_FLOOR) for u in drawn])
            if not actions:  # nothing to push (and the prior is not asked)
                return node
            pair = node << 3
            k = 0  # (loops, not comprehensions or zip: each of those costs a call)
            if prior is None:
                for a in actions:
                    # u is a multiple of 2**-53 (numpy's doubles): u * 2**53 exact
                    push(heaps[classes[k]], int(pop() * TWO_53) << PAIR_BITS | pair | a)
                    k += 1
                return node
            weights = weigh(node, state, iteration, actions)
            for a in actions:
                p = weights[k]
                # `exponential_key`, inline: the smallest E / p is a draw proportional to p
                key = int(pop() / p * TWO_64) if p > TINY else LAST
                push(heaps[classes[k]], key << PAIR_BITS | pair | a)
                k += 1
            return node

        root = problem.start
        sim.restore(root)
        found.record(position(root), 0)
        add(root, -1, -1, False, 0)
        extras: dict[str, Any] = {}
        if self.seeder is not None:
            extras = self.seeder.seed_nodes(problem, rng, found, add, node_of, path)
        positions_seeded = len(found)

        # Planted bugs (Problem.monitor): every new node is checked (in `add`); with them a run
        # stops once every bug is found, not at saturation.
        stop_saturated = stop_at_saturation and monitor is None
        iteration = 0
        if monitor is None:
            done = stop_at_saturation and found.saturated
        else:  # (a crash while seeding may have been the last bug: the monitor knows)
            done = stop_at_saturation and monitor.done
        heappop, heappush = heapq.heappop, heapq.heappush
        restore, step, snapshot = sim.restore, sim.step, sim.snapshot
        record = found.record
        # the heaps in ORDER, each with its class, as locals: the first non-empty one is found
        # by a chain of tests, cheaper than a loop over ORDER at every pair taken
        (h0, c0), (h1, c1), (h2, c2), (h3, c3), (h4, c4), (h5, c5) = [(heaps[c], c) for c in ORDER]
        while not done and iteration < budget:
            if h0:
                heap, c = h0, c0
            elif h1:
                heap, c = h1, c1
            elif h2:
                heap, c = h2, c2
            elif h3:
                heap, c = h3, c3
            elif h4:
                heap, c = h4, c4
            elif h5:
                heap, c = h5, c5
            else:
                break  # no pair left that may change anything
            entry = heappop(heap)  # the most promising untried pair
            pair = entry & PAIR_MASK
            node, action = pair >> 3, pair & 7
            now = classify(node, action)
            if now != c:  # it has become less promising since it was pushed
                if now != SKIP:
                    heappush(heaps[now], entry)
                continue
            iteration += 1
            state = states[node]
            restore(state)
            try:
                terminal = step(action)
            except GameCrash:  # a planted crash: record it, go on from another pair
                if monitor is None:
                    raise
                crash = lambda n=node, a=action: path(n) + [a]  # noqa: E731
                if monitor.crashed(iteration, crash) and stop_at_saturation:
                    done = True
                continue
            child = snapshot()
            if action == FORWARD and child[0] == state[0] and child[1] == state[1]:
                # forward did not move, with nothing on the cell ahead: a wall
                fx, fy = state[0] + DX[state[2]], state[1] + DY[state[2]]
                if fy * width + fx not in of(state[3])[0]:
                    wall.add(fy * width + fx)
                continue
            new = add(child, node, action, terminal, iteration)
            if new is not None:
                at = (child[0], child[1])
                if at not in visited and record(at, iteration) and stop_saturated:
                    done = True
                if bugs_found and stop_at_saturation:
                    done = True
            if progress is not None and iteration % 4096 == 0:
                progress(iteration, len(found))
        if progress is not None:
            progress(iteration, len(found))
        sim.restore(root)
        # Compiled, the nested functions share one closure, which holds those that others call:
        # a cycle through which the whole run (its states, heaps, tables) would stay alive until
        # the cyclic collector ran. Dropping them here lets reference counting free the run.
        path = around = ahead_class = interact_class = face_class = turn_class = None  # noqa: F811
        classify = add = None
        return ExplorationResult(
            discoveries=found.rows,
            iterations=iteration,
            env_steps=sim.steps - steps_before,
            positions_seeded=positions_seeded,
            saturated_at=found.saturated_at,
            tree_size=len(states),
            extras={**extras, "walls_found": len(wall), **(prior.stats() if prior else {})},
        )


def ca_frontier(
    policy,
    smoothing,
    fallback: Sequence[float],
    rollouts: int,
    rollout_steps: int,
    rollout_prior: str = "cloned",
    name: str = "ca_frontier",
    noops: str = "auto",
    hold: int | None = None,
) -> Frontier:
    """CA-RRT's two ideas on the Frontier search: the cloned policy's rollouts as its first
    nodes, and its smoothed probabilities (the hand weights past the cutoff) ordering the
    pairs within each class."""
    prior = ClonedPrior(policy, smoothing, fallback)
    seeder = RolloutNodes(prior, rollouts, rollout_steps, rollout_prior)
    return Frontier(name=name, noops=noops, prior=prior, seeder=seeder, hold=hold)
