"""Seeders put the first states into an RRT tree before the loop starts (Algorithm 1, lines
2-8: `visited` before `RRT(env, visited)`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from carrt.checks import integer
from carrt.demos.base import Demonstration
from carrt.planners.base import Discoveries, Problem
from carrt.planners.priors import PolicyPrior, Prior
from carrt.planners.tree import Tree
from carrt.sim import GameCrash, Simulator
from carrt.state import position


class Seeder:
    """What the tree holds before the first iteration, besides the start state.

    A seeder adds states with `seed_step` and returns what the run's record gets from it (its
    extras); the base adds nothing.
    """

    def seed(
        self, tree: Tree, problem: Problem, rng: np.random.Generator, found: Discoveries
    ) -> dict[str, Any]:
        return {}


class RootSeeder(Seeder):
    """The tree starts from the start state alone (vanilla and weighted RRT)."""


def seed_step(
    tree: Tree,
    sim: Simulator,
    found: Discoveries,
    parent: int,
    action: int,
    monitor: Any = None,
    cell: Any = position,
) -> tuple[int, bool]:
    """One seeding step: act, let the state join the tree under `parent` (once), record its
    cell (`Problem.cell`; minigrid's: the position) at iteration 0. Returns the node to continue
    from and whether the game ended.

    Planted bugs (`monitor`, Problem.monitor) found while seeding count at iteration 0; a step
    that crashes the game is recorded and changes nothing: seeding goes on from `parent`."""
    action = int(action)
    try:
        terminal = sim.step(action)
    except GameCrash:
        if monitor is not None:
            monitor.crashed(0, lambda: tree.path(parent) + [action])
        return parent, False
    state = sim.snapshot()
    node = tree.add(state, parent, expandable=not terminal, action=action)
    found.record(cell(state), 0)
    if node is not None and monitor is not None:
        monitor.check(state, 0, lambda: tree.path(node))
    return (tree.node_of[state] if node is None else node), terminal


class DemonstrationSeeder(Seeder):
    """HS-RRT (Chang et al. 2019): every state of a demonstration joins the tree.

    The demonstration is replayed on its own instance (on an Atari game: each of its states is
    the emulator state its actions reach from the reset, as gymnasium's `env.step` reaches
    it). Replayed anywhere else its states would be states of another map, so it refuses to
    run there.
    """

    def __init__(self, demo: Demonstration):
        self.demo = demo

    def seed(
        self, tree: Tree, problem: Problem, rng: np.random.Generator, found: Discoveries
    ) -> dict[str, Any]:
        demo = self.demo
        if (problem.env_id, problem.instance) != (demo.env_id, demo.instance):
            raise ValueError(
                f"HS-RRT replays its demonstration {demo.name or ''!s} on the instance it was "
                f"recorded on, {demo.env_id} instance {demo.instance}, but this run is on "
                f"{problem.env_id} instance {problem.instance}: set env and instance to the "
                "demonstration's, or use a planner that generalizes (ca_rrt)"
            )
        sim = problem.sim
        frameskip = getattr(sim, "frameskip", None)  # an Atari game's: the demo's must agree
        if frameskip is not None and demo.env_kwargs.get("frameskip", frameskip) != frameskip:
            raise ValueError(
                f"HS-RRT replays its demonstration {demo.name or ''!s} with frameskip "
                f"{demo.env_kwargs['frameskip']}, as it was recorded, but this run's "
                f"env.frameskip is {frameskip}: set env.frameskip={demo.env_kwargs['frameskip']}"
            )
        sim.restore(tree.states[0])
        parent, replayed = 0, 0
        cell = problem.cell
        for action in demo.actions:
            replayed += 1
            parent, terminal = seed_step(tree, sim, found, parent, action, problem.monitor, cell)
            if terminal:
                break
        return {"demo_steps": replayed}


class RolloutSeeder(Seeder):
    """CA-RRT's seeding (the paper's Algorithm 1, lines 3-8): K rollouts of N steps of the cloned
    policy from the start state (at iteration 0); every visited state joins the tree. Rollout
    steps are counted in env_steps, not iterations.

    `draw` says what the rollouts draw from: "cloned", pi_BC itself (Algorithm 1, line 4: the
    paper's; its `draw_cloned`, so the prior must be a `PolicyPrior`), or "smoothed", the
    prior's smoothed probabilities at iteration 0 (alpha0's Laplace mixture), which adds every
    action a share of alpha0 / (1 + 7 alpha0) however sure the policy is. The seeder starts its
    prior itself, so that it also serves an RRT whose loop draws from another prior (the
    seed-only ablation); starting the loop's own prior again before any draw changes nothing.
    """

    DRAWS = ("cloned", "smoothed")

    def __init__(self, prior: Prior, rollouts: int, steps: int, draw: str = "cloned"):
        rollouts, steps, draw = self.settings(rollouts, steps, draw, prior)
        self.prior, self.rollouts, self.steps, self.draw = prior, rollouts, steps, draw

    @classmethod
    def settings(
        cls, rollouts: int, steps: int, draw: str, prior: Prior | None = None
    ) -> tuple[int, int, str]:
        """K and N as integers >= 0 and what the rollouts draw from, checked (the config's
        names in the messages): CA-RRT's rollouts, wherever a planner runs them. Cloned draws
        need a `prior` that declares them (a `PolicyPrior`)."""
        rollouts = integer("rollouts", rollouts, minimum=0)
        steps = integer("rollout_steps", steps, minimum=0)
        if draw not in cls.DRAWS:
            raise ValueError(
                f"rollout_prior={draw!r} is not valid: choose {' or '.join(cls.DRAWS)}"
            )
        if draw == "cloned" and prior is not None and not isinstance(prior, PolicyPrior):
            raise ValueError(
                f"rollout_prior=cloned needs a prior with a cloned policy to draw from (a "
                f"PolicyPrior: ClonedPrior), not {type(prior).__name__}: give the rollouts a "
                "ClonedPrior, or draw them from the prior's own draw with rollout_prior=smoothed"
            )
        return rollouts, steps, draw

    def seed(
        self, tree: Tree, problem: Problem, rng: np.random.Generator, found: Discoveries
    ) -> dict[str, Any]:
        self.prior.start(problem)
        sim = problem.sim
        draw = self.prior.draw_cloned if self.draw == "cloned" else self.prior.draw
        root = tree.states[0]
        cell = problem.cell
        for _ in range(self.rollouts):
            sim.restore(root)
            parent = 0
            for u in rng.random(self.steps).tolist():
                action = draw(parent, tree.states[parent], 0, u)
                parent, terminal = seed_step(
                    tree, sim, found, parent, action, problem.monitor, cell
                )
                if terminal:
                    break
        # the policy's cache and checkpoint; when or whether a loop switches is the loop's own
        stats = {k: v for k, v in self.prior.stats().items() if k != "bc_switch_iteration"}
        return {
            **stats,
            "rollout_positions": len(found),
            "rollouts": self.rollouts,
            "rollout_steps": self.steps,
            "rollout_prior": self.draw,
        }
