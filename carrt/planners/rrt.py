"""The RRT exploration loop shared by RRT, weighted RRT, HS-RRT and CA-RRT.

Zhan et al.'s goal-free RRT as the paper runs it (Sec. III, Algorithm 1's `RRT(env, visited)`):
no goal, only expansion. What varies between planners is handed in as objects: the `seeder`
puts the first states into the tree (nothing more than the start state, a demonstration's
states for HS-RRT, the cloned policy's rollouts for CA-RRT), and the `prior` gives the action
distribution at the expanded node.

One iteration = one expansion = one `step` from a restored node (ARCHITECTURE.md). Seeding
steps are not iterations but are counted in `env_steps`.
"""

from __future__ import annotations

import numpy as np

from carrt.planners.base import Discoveries, ExplorationResult, Problem, Progress, check_budget
from carrt.planners.priors import FixedPrior, drawer
from carrt.planners.tree import Tree

# random numbers are drawn in blocks: one numpy call per block, not four per iteration
BLOCK = 4096


class RootSeeder:
    """The tree starts from the start state alone."""

    def seed(self, tree: Tree, problem: Problem, rng: np.random.Generator, found: Discoveries):
        return {}


class RRT:
    """Goal-free RRT over a simulator's states.

    Each iteration: sample a point q uniformly in the map's bounding box, take the tree node
    whose position is nearest to q (nodes on the same position equally likely), restore it,
    draw one action from the prior at that node, step, and add the result as a child if it is
    a state not in the tree yet.
    """

    def __init__(self, prior=None, seeder=None, name: str = "rrt"):
        self.prior = prior if prior is not None else FixedPrior.uniform()
        self.seeder = seeder if seeder is not None else RootSeeder()
        self.name = name

    def explore(
        self,
        problem: Problem,
        rng: np.random.Generator,
        budget: int,
        stop_at_saturation: bool = True,
        progress: Progress | None = None,
    ) -> ExplorationResult:
        budget = check_budget(budget)
        sim = problem.sim
        steps_before = sim.steps
        tree, found = Tree(), Discoveries(problem.reachable)
        root = problem.start
        sim.restore(root)
        tree.add(root, parent=-1)
        found.record((root[0], root[1]), 0)
        prior = self.prior
        if hasattr(prior, "start"):
            prior.start(problem)  # before seeding: a seeder may draw from the prior
        extras = dict(self.seeder.seed(tree, problem, rng, found) or {})
        positions_seeded = len(found)
        width, height = sim.width, sim.height
        index, states = tree.index, tree.states
        restore, step, snapshot, draw = sim.restore, sim.step, sim.snapshot, drawer(prior)

        iteration = 0
        done = stop_at_saturation and found.saturated
        while not done and iteration < budget:
            block = rng.random((min(BLOCK, budget - iteration), 4)).tolist()
            for qx, qy, u_node, u_action in block:
                iteration += 1
                node = index.nearest(qx * width, qy * height, u_node)  # nearest node to q
                state = states[node]
                restore(state)  # restore it
                action = draw(node, state, iteration, u_action)  # from the prior at that node
                terminal = step(action)  # one action, one step
                child = snapshot()
                if tree.add(child, node, expandable=not terminal) is not None:  # a new state
                    if found.record((child[0], child[1]), iteration) and stop_at_saturation:
                        done = True
                        break
            if progress is not None:
                progress(iteration, len(found))

        if hasattr(prior, "stats"):
            extras.update(prior.stats())
        return ExplorationResult(
            discoveries=found.rows,
            iterations=iteration,
            env_steps=sim.steps - steps_before,
            positions_seeded=positions_seeded,
            saturated_at=found.saturated_at,
            tree_size=len(tree),
            extras=extras,
        )
