"""Seeders put the first states into an RRT tree before the loop starts."""

from __future__ import annotations

import numpy as np

from carrt.demos.base import Demonstration
from carrt.planners.base import Discoveries, Problem
from carrt.planners.tree import Tree


class DemonstrationSeeder:
    """HS-RRT (Chang et al. 2019): every state of a demonstration joins the tree.

    The demonstration is replayed on its own instance. Replayed anywhere else its states would
    be states of another map, so it refuses to run there.
    """

    def __init__(self, demo: Demonstration):
        self.demo = demo

    def seed(self, tree: Tree, problem: Problem, rng: np.random.Generator, found: Discoveries):
        demo = self.demo
        if (problem.env_id, problem.instance) != (demo.env_id, demo.instance):
            raise ValueError(
                f"HS-RRT replays its demonstration {demo.name or ''!s} on the instance it was "
                f"recorded on, {demo.env_id} instance {demo.instance}, but this run is on "
                f"{problem.env_id} instance {problem.instance}: set env and instance to the "
                "demonstration's, or use a planner that generalizes (ca_rrt)"
            )
        sim = problem.sim
        sim.restore(tree.states[0])
        parent, replayed = 0, 0
        for action in demo.actions:
            replayed += 1
            terminal = sim.step(int(action))
            state = sim.snapshot()
            node = tree.add(state, parent, expandable=not terminal)
            parent = tree.node_of[state] if node is None else node
            found.record((state[0], state[1]), 0)
            if terminal:
                break
        return {"demo_steps": replayed}
