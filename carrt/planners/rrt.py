"""The RRT exploration loop shared by RRT, weighted RRT, HS-RRT and CA-RRT.

Zhan et al.'s goal-free RRT as the paper runs it (Sec. III, Algorithm 1's `RRT(env, visited)`):
no goal, only expansion. As in OMPL's `RRT::solve`, what varies is handed in as objects and the
loop only calls them: the `seeder` puts the first states into the tree (the start state alone,
a demonstration's states for HS-RRT, the cloned policy's rollouts for CA-RRT), the `sampler`
draws the random point, the `nearest` index finds the tree's node nearest to it, and the
`prior` gives the action distribution at that node.

One iteration = one expansion = one `step` from a restored node. Seeding steps are not
iterations but are counted in `env_steps`.

The loop asks its game only the contract's verbs (`carrt.games.contract`): restore, step,
snapshot, a state's position (its first two fields) and its cell, so that it runs on minigrid
and on Atari alike. On a game whose actions are not minigrid's 7, its fixed weights are
`carrt.games.weights.GameWeights`, fitted to the game's actions (`fit_prior`).
"""

from __future__ import annotations

import numpy as np

from carrt.checkpoint import Checkpoint
from carrt.games.contract import ATARI, MINIGRID
from carrt.games.weights import GameWeights
from carrt.planners.base import (
    ExplorationResult,
    Problem,
    Progress,
    check_budget,
    collector_paused,
)
from carrt.planners.priors import ClonedPrior, FixedPrior, Prior
from carrt.planners.samplers import BoxSampler, Sampler
from carrt.planners.seeders import DemonstrationSeeder, RolloutSeeder, RootSeeder, Seeder
from carrt.planners.tree import NearestNeighbors, PositionIndex, Tree
from carrt.sim import GameCrash
from carrt.state import N_ACTIONS

# random numbers are drawn in blocks: one numpy call per block, not four per iteration
BLOCK = 4096


def _check(name: str, value: object, kind: type) -> object:
    if not isinstance(value, kind):
        raise TypeError(
            f"{name}={value!r} is not valid: it must be a {kind.__module__}.{kind.__name__}"
        )
    return value


def fit_prior(prior: Prior, n_actions: int, planner: str) -> Prior:
    """The prior over a game's `n_actions` actions: `prior` itself but for a game's fixed
    weights (`carrt.games.weights.GameWeights`), fitted to the game's action count."""
    if isinstance(prior, GameWeights):
        return prior.fit(n_actions, planner)
    return prior


class RRT:
    """Goal-free RRT over a simulator's states.

    Each iteration: sample a point q in the map, take the tree node nearest to q, restore it,
    draw one action from the prior at that node, step, and add the result as a child if it is
    a state not in the tree yet. The defaults are vanilla RRT's: a uniform prior, the start
    state alone, points uniform over the map's bounding box, and nodes near q by position (all
    the nodes on the nearest position equally likely), identical states merged (`dedupe`).
    """

    def __init__(
        self,
        prior: Prior | None = None,
        seeder: Seeder | None = None,
        name: str = "rrt",
        *,
        sampler: Sampler | None = None,
        nearest: NearestNeighbors | None = None,
        dedupe: bool = True,
    ):
        self.prior = _check("prior", FixedPrior.uniform() if prior is None else prior, Prior)
        self.seeder = _check("seeder", RootSeeder() if seeder is None else seeder, Seeder)
        self.sampler = _check("sampler", BoxSampler() if sampler is None else sampler, Sampler)
        self.nearest = _check(
            "nearest", PositionIndex() if nearest is None else nearest, NearestNeighbors
        )
        # merge identical states (a state joins the tree once); false keeps every expansion's
        # node, duplicates included (see Tree)
        self.dedupe = _check("dedupe", dedupe, bool)
        self.name = name

    # it samples points of the game's plane: a game must give a position (carrt.games.contract)
    needs_position = True

    def resumable(self, problem: Problem) -> bool:
        """Whether a run on `problem` can save and resume its search (carrt.checkpoint): on
        every game, but with planted bugs (minigrid's), whose monitor is not saved."""
        return problem.monitor is None

    def games(self) -> tuple[str, ...]:
        """The game kinds it runs on (carrt.games.contract): every game with carrt's priors and
        seeders (fixed weights or a cloned policy, which reads the game's
        `first_person_view()`; the start, a demonstration or the policy's rollouts); minigrid
        only with any other."""
        prior = type(self.prior) in (FixedPrior, GameWeights) or isinstance(self.prior, ClonedPrior)
        seeder = type(self.seeder) in (RootSeeder, DemonstrationSeeder, RolloutSeeder)
        return (MINIGRID, ATARI) if prior and seeder else (MINIGRID,)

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
        sim = problem.sim
        prior = fit_prior(self.prior, getattr(sim, "n_actions", N_ACTIONS), self.name)
        sampler = self.sampler
        cell = problem.cell  # the coverage unit (minigrid: the position)
        # what a save does not hold: the rerun's own set-up (carrt.checkpoint)
        externals = {"game": sim, "problem": problem, "planner": self, **problem.externals()}
        saved = checkpoint.load(externals) if checkpoint is not None else None
        if saved is None:
            steps_before = sim.steps
            self.nearest.clear()
            tree, found = Tree(self.nearest, self.dedupe), problem.discoveries()

            # visited <- {initial_config}
            root = problem.start
            sim.restore(root)
            tree.add(root, parent=-1)
            found.record(cell(root), 0)
            if problem.monitor is not None:
                problem.monitor.check(root, 0, list)
            prior.start(problem)  # before seeding: a seeder may draw from the prior
            sampler.start(problem)
            # seed the tree: a demonstration's states, or the cloned policy's rollouts
            extras = self.seeder.seed(tree, problem, rng, found)
            positions_seeded = len(found)
            iteration = 0
        else:  # resumed at the block boundary it was saved at
            prior.start(problem)
            sampler.start(problem)
            tree, found = saved["tree"], saved["found"]
            steps_before, extras = saved["steps_before"], saved["extras"]
            positions_seeded, iteration = saved["positions_seeded"], saved["iteration"]
            rng.bit_generator.state = saved["rng"]
            problem.resume(saved["problem"])
            prior.resume(saved["prior"])
            sim.resume(saved["game"])

        # RRT(env, visited)
        nearest, states = tree.index.nearest, tree.states
        restore, step, snapshot, draw = sim.restore, sim.step, sim.snapshot, prior.draw
        add, record = tree.add, found.record
        # Planted bugs (Problem.monitor): checked on every new node; with them, a run stops once
        # every bug is found, not at saturation.
        monitor = problem.monitor
        check = monitor.check if monitor is not None else None
        stop_saturated = stop_at_saturation and monitor is None
        if monitor is None:
            done = stop_at_saturation and found.saturated
        else:
            done = stop_at_saturation and monitor.done
        while not done and iteration < budget:
            # a block of iterations' uniform numbers: two for the point, one to pick the node
            # among those nearest to it, one for the action
            u = rng.random((min(BLOCK, budget - iteration), 4))
            points = sampler.sample(u[:, :2]).tolist()  # sample the random points q
            for (qx, qy), (u_node, u_action) in zip(points, u[:, 2:].tolist(), strict=True):
                iteration += 1
                node = nearest(qx, qy, u_node)  # find the tree's nearest node to q
                state = states[node]
                restore(state)  # return to its state
                action = draw(node, state, iteration, u_action)  # sample the prior there
                try:
                    terminal = step(action)  # expand: one action, one step
                except GameCrash:  # a planted crash: record it, go on from another node
                    path = lambda n=node, a=action: tree.path(n) + [a]  # noqa: E731
                    if monitor.crashed(iteration, path) and stop_at_saturation:
                        done = True
                        break
                    continue
                child = snapshot()
                new = add(child, node, not terminal, action)
                if new is not None:  # a new state
                    if record(cell(child), iteration) and stop_saturated:
                        done = True  # every reachable position found
                        break
                    if check is not None and check(child, iteration, lambda n=new: tree.path(n)):
                        if stop_at_saturation:
                            done = True  # every planted bug found
                            break
            if progress is not None:
                progress(iteration, len(found))
            if checkpoint is not None and not done and iteration < budget and checkpoint.due():
                search = {
                    # the states' parents first (carrt.checkpoint.lineage)
                    "lineage": sim.lineage(states),
                    "tree": tree,
                    "found": found,
                    "iteration": iteration,
                    "steps_before": steps_before,
                    "extras": extras,
                    "positions_seeded": positions_seeded,
                    "rng": rng.bit_generator.state,
                    "problem": problem.run_state(),
                    "prior": prior.run_state(),
                    "game": sim.run_state(),
                }
                checkpoint.save(iteration, search, externals)

        return ExplorationResult(
            discoveries=found.rows,
            iterations=iteration,
            env_steps=sim.steps - steps_before,
            positions_seeded=positions_seeded,
            saturated_at=found.saturated_at,
            tree_size=len(tree),
            extras={**extras, **prior.stats()},
        )
