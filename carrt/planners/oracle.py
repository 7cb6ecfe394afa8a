"""The oracle: a planner that knows the map, as a reference line and a lower limit.

It reports how many expansions a planner with perfect knowledge needs to reach every reachable
position: a breadth-first search over simulator states finds each position's first visit (a
shortest action sequence to it), and the union of those shortest paths is the tree such a
planner would grow. Each node of that union, but the root, is one expansion; expanding them in
breadth-first order gives its discovery curve. Its `env_steps` is what the search itself cost.
The search skips door-closing toggles, which no shortest path contains.

Planted bugs (`Problem.monitor`): the search runs until it has found every bug (as the other
planners, a run with bugs stops there, not at saturation; without `stop_at_saturation`, until
it has found every bug and every position), and a bug's `found_at` is the length of the
shortest action sequence to it: the expansions that perfect knowledge needs to reach it.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from minigrid.core.world_object import Door

from carrt.planners.base import (
    Discoveries,
    ExplorationResult,
    Problem,
    Progress,
    check_budget,
    collector_paused,
)
from carrt.sim import GameCrash, Simulator
from carrt.state import DX, DY, N_ACTIONS, TOGGLE, position


def _faces_open_door(sim: Simulator) -> bool:
    x, y, d = sim.agent
    fx, fy = x + DX[d], y + DY[d]
    if not (0 <= fx < sim.width and 0 <= fy < sim.height):
        return False
    cell = sim.cells[fy * sim.width + fx]
    return isinstance(cell, Door) and cell.is_open


class Oracle:
    """`max_states` bounds the search: on maps where keys can be dropped anywhere the state
    space grows with every key (CascadingLockDoor-3 and -4 are past any bound), and the oracle
    stops with an error naming the bound instead of filling the memory."""

    def __init__(self, name: str = "oracle", max_states: int = 5_000_000):
        self.name = name
        self.max_states = max_states

    # it knows the map: it needs the game's ground truth (carrt.games.contract), and a game
    # without one (Atari) is refused in one line
    needs_ground_truth = True

    @collector_paused
    def explore(
        self,
        problem: Problem,
        rng: np.random.Generator,
        budget: int,
        stop_at_saturation: bool = True,
        progress: Progress | None = None,
    ) -> ExplorationResult:
        budget = check_budget(budget)
        if problem.reachable is None:
            raise ValueError("the oracle needs the ground truth (Problem.reachable)")
        sim = problem.sim
        steps_before = sim.steps
        root = problem.start
        targets = set(problem.reachable)

        # breadth-first search until every reachable position has had its first visit (and
        # every planted bug is found)
        states, parents, actions, depths = [root], [-1], [-1], [0]
        index = {root: 0}
        first_visit = {position(root): 0}
        queue = deque([0])
        monitor = problem.monitor

        def path(node: int) -> list[int]:
            steps = []
            while parents[node] >= 0:
                steps.append(actions[node])
                node = parents[node]
            return steps[::-1]

        def searching() -> bool:
            if monitor is None:
                return len(first_visit) < len(targets)
            if stop_at_saturation:  # with bugs a run stops once they are found
                return not monitor.done
            return not monitor.done or len(first_visit) < len(targets)

        while queue and searching():
            node = queue.popleft()
            state = states[node]
            for action in range(N_ACTIONS - 1):  # `done` changes nothing
                sim.restore(state)
                if action == TOGGLE and _faces_open_door(sim):
                    # Closing a door is never on a shortest path: it enables nothing, and a
                    # path that closes and reopens it is longer. Pruning it keeps every
                    # distance and shrinks the search (doors multiply the states).
                    continue
                try:
                    terminal = sim.step(action)
                except GameCrash:  # a planted crash: record it, go on
                    monitor.crashed(depths[node] + 1, lambda n=node, a=action: path(n) + [a])
                    continue
                child = sim.snapshot()
                if child in index:
                    continue
                new = index[child] = len(states)
                states.append(child)
                parents.append(node)
                actions.append(action)
                depths.append(depths[node] + 1)
                first_visit.setdefault(position(child), new)
                if monitor is not None:
                    monitor.check(child, depths[new], lambda n=new: path(n))
                if not terminal:
                    queue.append(index[child])
            if len(states) > self.max_states:
                sim.restore(root)
                raise RuntimeError(
                    f"the oracle's breadth-first search on {problem.env_id} instance "
                    f"{problem.instance} passed max_states={self.max_states} states with "
                    f"{len(first_visit)} of {len(targets)} positions visited; raise "
                    "planner.max_states if the memory allows (~300 bytes a state)"
                )
        sim.restore(root)

        # the union of the shortest paths to every first visit
        union: set[int] = set()
        for node in first_visit.values():
            while node > 0 and node not in union:
                union.add(node)
                node = parents[node]

        found = Discoveries(problem.reachable)
        found.record(position(root), 0)
        expansions = sorted(union)  # breadth-first order: every parent before its children
        iteration = 0
        for node in expansions[:budget]:
            iteration += 1
            state = states[node]
            if found.record(position(state), iteration) and stop_at_saturation:
                break
        if progress is not None:
            progress(iteration, len(found))
        return ExplorationResult(
            discoveries=found.rows,
            iterations=iteration,
            env_steps=sim.steps - steps_before,
            positions_seeded=1,
            saturated_at=found.saturated_at,
            tree_size=len(union) + 1,
            extras={"oracle_expansions": len(union), "bfs_states": len(states)},
        )
