"""The same RRT written the straightforward way, as the benchmark's reference.

Every node keeps a deep copy of the env, an expansion copies the node's env and calls
minigrid's own `step` (building the observation it never reads), states are told apart by
the grid's full encoding (`carrt.objects.encode_grid_full`: minigrid's, with a
MultiLockDoor's locks), and the nearest node is found by a scan over every node. It draws
the same random numbers in the same order as `RRT` and breaks ties the same way, so both give
the same discoveries: the benchmark compares like with like, and a test checks the fast loop
against this one.
"""

from __future__ import annotations

import copy

import numpy as np

from carrt.objects import encode_full, encode_grid_full
from carrt.planners.base import (
    Discoveries,
    ExplorationResult,
    Problem,
    Progress,
    check_budget,
    collector_paused,
)
from carrt.planners.priors import FixedPrior
from carrt.planners.rrt import BLOCK
from carrt.sim import GameCrash


def _key(env) -> tuple:
    carrying = encode_full(env.carrying) if env.carrying is not None else None
    pos = (int(env.agent_pos[0]), int(env.agent_pos[1]))
    return (pos, int(env.agent_dir), carrying, encode_grid_full(env.grid).tobytes())


class NaiveRRT:
    def __init__(self, weights=None, name: str = "naive_rrt"):
        self.prior = FixedPrior(weights) if weights is not None else FixedPrior.uniform()
        self.name = name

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
        problem.sim.restore(problem.start)
        root = copy.deepcopy(problem.sim.env)
        envs, positions, expandable = [root], [tuple(map(int, root.agent_pos))], [True]
        seen = {_key(root)}
        found = Discoveries(problem.reachable)
        found.record(positions[0], 0)
        draw = self.prior.draw
        width, height = root.width, root.height
        iteration, steps = 0, 0
        # planted bugs (Problem.monitor), as in RRT: read from each new env, paths from the
        # parents and actions
        monitor = problem.monitor
        parents, actions = [-1], [-1]

        def path(node: int) -> list[int]:
            out = []
            while parents[node] >= 0:
                out.append(actions[node])
                node = parents[node]
            return out[::-1]

        if monitor is None:
            done = stop_at_saturation and found.saturated
        else:
            done = stop_at_saturation and monitor.check_env(root, 0, list)
        while not done and iteration < budget:
            block = rng.random((min(BLOCK, budget - iteration), 4)).tolist()
            for qx, qy, u_node, u_action in block:
                iteration += 1
                qx, qy = qx * width, qy * height
                best, nearest_position, candidates = None, None, []
                for node, (x, y) in enumerate(positions):  # scan every node
                    if not expandable[node]:
                        continue
                    d = (x + 0.5 - qx) ** 2 + (y + 0.5 - qy) ** 2
                    if best is None or d < best:
                        best, nearest_position, candidates = d, (x, y), [node]
                    elif (x, y) == nearest_position:
                        candidates.append(node)
                node = candidates[int(u_node * len(candidates))]
                env = copy.deepcopy(envs[node])
                action = draw(node, None, iteration, u_action)
                steps += 1
                try:
                    _, _, terminated, _, _ = env.step(action)
                except GameCrash:
                    crash_path = lambda n=node, a=action: path(n) + [a]  # noqa: E731
                    if monitor.crashed(iteration, crash_path) and stop_at_saturation:
                        done = True
                        break
                    continue
                key = _key(env)
                if key in seen:
                    continue
                seen.add(key)
                envs.append(env)
                positions.append(key[0])
                expandable.append(not terminated)
                parents.append(node)
                actions.append(action)
                if found.record(key[0], iteration) and stop_at_saturation and monitor is None:
                    done = True
                    break
                if monitor is not None:
                    new = len(envs) - 1
                    if monitor.check_env(env, iteration, lambda n=new: path(n)):
                        if stop_at_saturation:
                            done = True
                            break
        return ExplorationResult(
            discoveries=found.rows,
            iterations=iteration,
            env_steps=steps,
            positions_seeded=1,
            saturated_at=found.saturated_at,
            tree_size=len(envs),
        )
