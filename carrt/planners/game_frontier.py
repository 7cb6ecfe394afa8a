"""Frontier on a game of the contract beyond minigrid (an Atari game): `Frontier`'s search where
the game gives no rules to predict an action's effect by.

On minigrid, Frontier knows what a tester knows of the game's rules (forward enters the cell
ahead, a key opens a door) and ranks every (state, action) pair by what the rules say it reaches.
An ALE game says nothing of what an action does before it is stepped; what a tester still knows
is the joystick: RIGHT moves right, UP moves up (the action's name), and where the game's cell
has a place (Montezuma's level, room, keys and x, y bins: `game.cell_parts`), which places next
to a cell are still unknown. So here:

- **Nodes are cells.** A node is the first state that reached a cell, the only states kept
  (snapshotted: an emulator state is kilobytes, and a tree of every state of a 10M-frame run
  would not fit); every other step asks the game its `current_cell()`. How each node was
  reached is traced (`Trace`), so the run dir's paths and the replay work.
- **A pair is (node, action), tried once**, as on minigrid (sticky actions are off: an action
  from a state always does the same). Trying it restores the node's state and holds the action
  (the joystick held that way) until the cell changes, the state is terminal (a lost life under
  `env.life_loss=ends`, or the game's end: the cell counts as found, and is never a node), or
  `hold` steps pass. A cell it reaches that is new becomes a node, with its pairs. Each step is
  one iteration, as every planner counts.
- **Classes, smallest first** (re-evaluated when a pair is taken; they only grow as cells are
  found, so the search is exact best-first on what it knows):

  0. a move whose direction (or one of a diagonal's two) points at a neighbouring place not yet
     found (`CellParts.neighbour`, across rooms by the game's map of rooms), or past the places
     known (where the game has no map of rooms, or off it: missing, as the reference's
     selector counts it);
  1. an action with no direction (NOOP, FIRE), or any action on a cell with no place to read (a
     downscaled frame: every pair is of this class);
  2. a move whose neighbours are all found.

  A neighbour past the range of bins found so far is read across rooms (`neighbour`'s
  contract), so when a new node widens that range the pairs of class 2 are classified again,
  and those now of class 0 move there.

- **Ties** are broken by random keys drawn from the run's seed, or, given a prior (CA-Frontier),
  by exponential-race keys on the prior's probabilities at the node's view, as on minigrid.
- A run ends at its budget, or when no pair is left.

CA-Frontier's rollouts seed the nodes as they seed Go-Explore's archive on a game
(`RolloutNodes.seed_game`): each new cell a rollout reaches is a node before the first
iteration, its steps counted in env_steps.
"""

from __future__ import annotations

import heapq
import math
from typing import Any

import numpy as np

from carrt.checkpoint import Checkpoint
from carrt.planners.base import ExplorationResult, Problem, Progress
from carrt.planners.trace import Trace

# the classes of the module's docstring
TOWARDS_UNKNOWN, UNDIRECTED, TOWARDS_KNOWN = 0, 1, 2
N_CLASSES = 3
# A weight of at most TINY counts as none: its pair comes after every other of its class
TINY = 2.0**-900
U_FLOOR = 1e-300  # u = 0 (numpy draws it once in 2**53) as this: E = -log u finite


def action_moves(names: tuple[str, ...], y_up: bool) -> list[tuple[tuple[int, int], ...]]:
    """Per action (by its ALE name), the unit moves in cell bins its joystick direction makes:
    RIGHT (1, 0), LEFT (-1, 0), UP and DOWN along y (a bin up is +1 where the game's y byte
    counts upwards, `y_up`), a diagonal both of its two; none for NOOP and FIRE."""
    up = 1 if y_up else -1
    out = []
    for name in names:
        moves = []
        if "RIGHT" in name:
            moves.append((1, 0))
        if "LEFT" in name:
            moves.append((-1, 0))
        if "UP" in name:
            moves.append((0, up))
        if "DOWN" in name:
            moves.append((0, -up))
        out.append(tuple(moves))
    return out


def explore_game(
    frontier: Any,
    problem: Problem,
    rng: np.random.Generator,
    budget: int,
    progress: Progress | None,
    checkpoint: Checkpoint | None = None,
) -> ExplorationResult:
    """`Frontier.explore` on a game beyond minigrid (the module's docstring)."""
    sim = problem.sim
    steps_before = sim.steps
    hold = frontier.hold
    parts = sim.cell_parts
    moves = action_moves(sim.action_names, parts is not None and parts.y_up)
    n_actions = sim.n_actions
    trace = Trace()
    found = problem.traced_discoveries(trace.path)
    prior = frontier.prior
    if prior is not None:
        prior.start(problem)
    # a prior reads the node's view (CA-Frontier), read when the node joins, its screen current
    viewing = prior is not None
    view_until = prior.views_until if viewing else 0
    view_of = sim.first_person_view
    step, restore, snapshot = sim.step, sim.restore, sim.snapshot
    current_cell = sim.current_cell

    archive: dict[Any, int] = {}  # cell -> its node
    states: list = []  # per node its state, cell and trace node
    cells_of: list = []
    nodes: list[int] = []
    bounds: list[tuple[int, int]] = []  # the nodes' least and greatest x and y bins
    heaps: list[list] = [[] for _ in range(N_CLASSES)]
    iteration = pairs = ended = 0
    extras: dict[str, Any] = {}
    positions_seeded = 1
    externals = {"game": sim, "problem": problem, "planner": frontier, **problem.externals()}
    saved = checkpoint.load(externals) if checkpoint is not None else None
    if saved is not None:  # resumed at the pair it was saved before
        trace, found, archive, states, cells_of, nodes, bounds, heaps = saved["search"]
        iteration, pairs, ended, steps_before = saved["counts"]
        extras, positions_seeded = saved["seeded"]
        rng.bit_generator.state = saved["rng"]
        problem.resume(saved["problem"])
        if prior is not None:
            prior.resume(saved["prior"])
        sim.resume(saved["game"])
    discovered = found.seen

    def classify(node: int, action: int) -> int:
        directions = moves[action]
        if parts is None or not directions:
            return UNDIRECTED
        cell = cells_of[node]
        xs, ys = bounds
        for dx, dy in directions:
            neighbour = parts.neighbour(cell, dx, dy, xs, ys)
            if neighbour is None or neighbour not in discovered:
                return TOWARDS_UNKNOWN
        return TOWARDS_KNOWN

    def add(cell: Any, state: Any, node: int, iteration: int, view: Any) -> None:
        """A new cell's first state joins as a node (the game stands at it); its pairs are
        pushed, each keyed by a uniform draw, or given a prior by E / p (an exponential race:
        among a class's pairs, each comes first in proportion to its probability)."""
        entry = len(states)
        archive[cell] = entry
        states.append(state)
        cells_of.append(cell)
        nodes.append(node)
        if parts is not None:
            x, y = parts.xy(cell)
            if not bounds:
                bounds[:] = [(x, x), (y, y)]
            (x0, x1), (y0, y1) = bounds
            wider = [(min(x0, x), max(x1, x)), (min(y0, y), max(y1, y))]
            if wider != bounds:  # every neighbour past the old range moved: class 2 again
                bounds[:] = wider
                kept, moved = [], []
                for pair in heaps[TOWARDS_KNOWN]:
                    unknown = classify(pair[1], pair[2]) == TOWARDS_UNKNOWN
                    (moved if unknown else kept).append(pair)
                if moved:
                    heapq.heapify(kept)
                    heaps[TOWARDS_KNOWN] = kept
                    for pair in moved:
                        heapq.heappush(heaps[TOWARDS_UNKNOWN], pair)
        us = rng.random(n_actions).tolist()
        if prior is None:
            keys = us
        else:
            weights = prior.action_weights_view(view, iteration, range(n_actions))
            keys = [
                -math.log(max(u, U_FLOOR)) / p if p > TINY else math.inf
                for u, p in zip(us, weights, strict=True)
            ]
        for action in range(n_actions):
            heapq.heappush(heaps[classify(entry, action)], (keys[action], entry, action))

    def offer(actions: list[int], terminal: bool, view: Any) -> None:
        """A seeder's state, the game standing at it, `actions` from the start (a rollout's
        steps so far): a new cell joins as a node at iteration 0, its trace the rollout's."""
        if len(actions) == 1:  # a rollout's first step: its trace starts at the start
            chain[:] = [0, 0]
        cell = current_cell()
        if cell in archive or (terminal and cell in discovered):
            return
        chain[0] = trace.add(chain[0], tuple(actions[chain[1] :]))
        chain[1] = len(actions)
        if cell not in discovered:
            found.record(cell, 0, chain[0])
        if not terminal:
            add(cell, snapshot(), chain[0], 0, view if 0 < view_until else None)

    chain = [0, 0]  # the trace node a rollout's nodes chain from, and its length
    root = problem.start
    if saved is None:
        restore(root)
        root_cell = sim.cell(root)
        found.record(root_cell, 0, 0)
        root_view = view_of().tobytes() if viewing else None
        add(root_cell, root, 0, 0, root_view)
        if frontier.seeder is not None:
            extras = frontier.seeder.seed_game(problem, rng, found, root_view, offer)
            positions_seeded = len(found)

    heappop, heappush = heapq.heappop, heapq.heappush
    next_progress = (iteration // 4096 + 1) * 4096
    while iteration < budget:
        if checkpoint is not None and checkpoint.due():  # between two pairs
            search = {
                "lineage": sim.lineage(states),  # the states' parents first
                "search": (trace, found, archive, states, cells_of, nodes, bounds, heaps),
                "counts": (iteration, pairs, ended, steps_before),
                "seeded": (extras, positions_seeded),
                "rng": rng.bit_generator.state,
                "problem": problem.run_state(),
                "prior": prior.run_state() if prior is not None else None,
                "game": sim.run_state(),
            }
            checkpoint.save(iteration, search, externals)
        c = next((k for k in range(N_CLASSES) if heaps[k]), None)
        if c is None:
            break  # every pair tried
        entry = heappop(heaps[c])
        _, node, action = entry
        now = classify(node, action)
        if now != c:  # it has become less promising since it was pushed
            heappush(heaps[now], entry)
            continue
        pairs += 1
        start_cell = cells_of[node]
        restore(states[node])
        for k in range(1, hold + 1):
            if iteration >= budget:
                break
            iteration += 1
            terminal = step(action)
            cell = current_cell()
            if terminal:  # reached and found, never a node
                ended += 1
                if cell not in discovered:
                    found.record(cell, iteration, trace.add(nodes[node], (action,) * k))
                break
            if cell != start_cell:
                if cell not in archive:
                    here = trace.add(nodes[node], (action,) * k)
                    if cell not in discovered:  # (first: the new node's pairs see it found)
                        found.record(cell, iteration, here)
                    view = view_of().tobytes() if iteration < view_until else None
                    add(cell, snapshot(), here, iteration, view)
                break
        if progress is not None and iteration >= next_progress:
            progress(iteration, len(found))
            next_progress = (iteration // 4096 + 1) * 4096
    if progress is not None:
        progress(iteration, len(found))
    sim.restore(root)
    classify = add = offer = None  # noqa: F841 (the closures' cycle, once compiled)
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
            "pairs_tried": pairs,
            "pairs_left": sum(len(h) for h in heaps),
            "holds_ended": ended,
            **(prior.stats() if prior is not None else {}),
        },
    )
