"""Action priors: the distribution an RRT expansion draws its action from.

Every prior derives from `Prior`. Its `draw(node, state, iteration, u)` turns one uniform number
u in [0, 1) into one of minigrid's actions (`carrt.state.ACTION_NAMES`) by inverting the
cumulative weights it has for that node: the first action whose cumulative weight exceeds u
times the total. A prior gives those weights as `cumulative(node, state, iteration)` and gets
`draw` for free, or overrides `draw` where inverting without building the list is faster.
A prior with a policy of its own to draw from unsmoothed (`draw_cloned`: CA-RRT's rollouts)
derives from `PolicyPrior`, which says so.
"""

from __future__ import annotations

import time
from bisect import bisect_right
from collections.abc import Sequence
from itertools import accumulate
from typing import Any

from carrt.planners.base import Problem
from carrt.state import ACTION_NAMES, N_ACTIONS, State

assert N_ACTIONS == 7  # LaplaceSmoothing.draw is unrolled over minigrid's seven actions


def cumulative(
    weights: Sequence[float], name: str = "weights", n_actions: int = N_ACTIONS
) -> list[float]:
    """Cumulative weights, validated: one finite non-negative number per action (minigrid's
    seven, or a game's `n_actions`), not all zero."""
    weights = [float(w) for w in weights]
    if len(weights) != n_actions:
        actions = list(ACTION_NAMES) if n_actions == N_ACTIONS else f"of the game's {n_actions}"
        raise ValueError(f"{name} has {len(weights)} entries: it needs one per action {actions}")
    bad = [w for w in weights if not (w >= 0.0 and w < float("inf"))]
    if bad or sum(weights) <= 0.0:
        raise ValueError(f"{name}={weights} must be finite, non-negative and not all zero")
    return list(accumulate(weights))


class Prior:
    """The action distribution at a tree node.

    A subclass defines `cumulative`, or `draw`, or both; `start` and `stats` do nothing unless
    a prior has per-run state or something to report. `node` is None where no tree node
    stands for the state (a Go-Explore step); `state` is the node's state, with the simulator
    restored to it.
    """

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if vars(cls).get("_abstract", False):  # a contract of its own (PolicyPrior), no prior
            return
        if cls.draw is Prior.draw and cls.cumulative is Prior.cumulative:
            raise TypeError(f"{cls.__name__} must define cumulative() or draw() (or both)")

    def start(self, problem: Problem) -> None:
        """Called once a run, before the tree is seeded (a seeder may draw from the prior)."""

    def cumulative(self, node: int | None, state: State | None, iteration: int) -> list[float]:
        """The cumulative weights of the actions at the node, one per action."""
        raise NotImplementedError(f"{type(self).__name__} defines draw() only")

    def draw(self, node: int | None, state: State | None, iteration: int, u: float) -> int:
        """The action that u in [0, 1) draws: `cumulative` inverted at u."""
        cum = self.cumulative(node, state, iteration)
        return bisect_right(cum, u * cum[-1])

    def action_weights(
        self, node: int | None, state: State | None, iteration: int, actions: Sequence[int]
    ) -> list[float]:
        """The weight of each of `actions` at the node: `cumulative` at it less `cumulative`
        at the action before (their total is the cumulative's last, not 1). A prior may give
        them without building the whole cumulative, the same numbers to rounding (the smoothed
        cloned prior gives the paper's formula, `LaplaceSmoothing.action_weights`)."""
        cum = self.cumulative(node, state, iteration)
        return [cum[a] - (cum[a - 1] if a > 0 else 0.0) for a in actions]

    def run_state(self) -> Any:
        """What the prior holds of a run (carrt.checkpoint): nothing, for fixed weights."""
        return None

    def resume(self, state: Any) -> None:
        """Put back a saved `run_state()`, after `start` on the resumed run's problem."""

    def stats(self) -> dict[str, Any]:
        """What the run's record gets from the prior (its extras), after the run."""
        return {}


class PolicyPrior(Prior):
    """A prior that smooths a policy of its own (CA-RRT's cloned policy, pi_BC) and can also
    draw from that policy unsmoothed: `draw_cloned`, which CA-RRT's rollouts draw from (the
    paper's Algorithm 1, line 4; `RolloutSeeder` with `rollout_prior=cloned`).

    The capability is declared by the class, not probed on an instance: a seeder that needs it
    asks `isinstance(prior, PolicyPrior)` before the run. A subclass defines `draw_cloned`; as
    with `draw`, `start` may bind a per-run function under that name (`ClonedPrior.start`
    does), which a planner takes after `start`.
    """

    _abstract = True  # a contract, not a prior: `Prior`'s check and this one skip it

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if cls.draw_cloned is PolicyPrior.draw_cloned and not vars(cls).get("_abstract", False):
            raise TypeError(f"{cls.__name__} is a PolicyPrior: it must define draw_cloned()")

    def draw_cloned(self, node: int | None, state: State | None, iteration: int, u: float) -> int:
        """The action u in [0, 1) draws from the policy itself, neither smoothed nor switched."""
        raise NotImplementedError(f"{type(self).__name__} defines no draw_cloned()")


class FixedPrior(Prior):
    """The same weights at every node: uniform (vanilla RRT) or hand-crafted (weighted RRT)."""

    def __init__(self, weights: Sequence[float], n_actions: int = N_ACTIONS):
        self.weights = [float(w) for w in weights]
        self._cum = cumulative(weights, n_actions=n_actions)
        self._total = self._cum[-1]

    def cumulative(
        self, node: int | None = None, state: State | None = None, iteration: int = 0
    ) -> list[float]:
        """The cumulative weights, the same at every node (the list is shared: read it only)."""
        return self._cum

    def draw(self, node: int | None, state: State | None, iteration: int, u: float) -> int:
        return bisect_right(self._cum, u * self._total)

    @classmethod
    def uniform(cls) -> FixedPrior:
        return cls([1.0] * N_ACTIONS)


class LaplaceSmoothing:
    """The paper's schedule (Sec. IV-B): p'(a) = (p(a) + alpha) / (1 + alpha |A|), with
    alpha = alpha0 + rate * iteration; once alpha >= cutoff the hand weights take over.

    The paper's values: alpha0 = 0.1 and cutoff 0.5, rate 1e-5 per iteration on the DualHallway
    family and 1e-3 on CascadingLockDoor (each env config names its rate).
    """

    def __init__(
        self,
        alpha0: float = 0.1,
        rate: float = 1e-5,
        cutoff: float | None = 0.5,
        n_actions: int = N_ACTIONS,
    ):
        if alpha0 < 0 or rate < 0:
            raise ValueError(f"alpha0={alpha0} and rate={rate} must be non-negative")
        self.alpha0, self.rate, self.cutoff = float(alpha0), float(rate), cutoff
        self.n_actions = int(n_actions)
        self._weights, self._draw = _laplace(self.alpha0, self.rate, cutoff, self.n_actions)

    def for_actions(self, n_actions: int) -> LaplaceSmoothing:
        """The same schedule over `n_actions` actions (|A| in the formula: an Atari game's 18)."""
        if n_actions == self.n_actions:
            return self
        return LaplaceSmoothing(self.alpha0, self.rate, self.cutoff, n_actions)

    def bind(self):
        """`action_weights` and `draw` as plain functions of their arguments, the schedule's
        numbers bound in (a prior asks them at every node or iteration: no attribute to read)."""
        return self._weights, self._draw

    def alpha(self, iteration: int) -> float:
        return self.alpha0 + self.rate * iteration

    def switch_at(self) -> float:
        """The first iteration at which the hand weights take over (inf: never)."""
        if self.cutoff is None:
            return float("inf")
        if self.rate == 0:
            return 0.0 if self.alpha0 >= self.cutoff else float("inf")
        return max(0.0, (self.cutoff - self.alpha0) / self.rate)

    def smooth(self, raw_cum: list[float], iteration: int) -> list[float] | None:
        """Smoothed cumulative probabilities, or None once the hand weights take over."""
        alpha = self.alpha(iteration)
        if self.cutoff is not None and alpha >= self.cutoff:
            return None
        scale = 1.0 + alpha * self.n_actions
        return [(c + alpha * (k + 1)) / scale for k, c in enumerate(raw_cum)]

    def action_weights(
        self, raw_cum: list[float], iteration: int, actions: Sequence[int]
    ) -> list[float] | None:
        """The smoothed probabilities of `actions` (None once the hand weights take over), by
        the paper's formula: (p(a) + alpha) / (1 + alpha |A|), p(a) the difference of two
        entries of the cumulative (exact: the cloned probabilities lie on a grid,
        carrt.bc.inference.on_grid). The differences of `smooth`'s cumulative, to rounding."""
        return self._weights(raw_cum, iteration, actions)

    def draw(self, raw_cum: list[float], iteration: int, u: float) -> int | None:
        """The action u draws from the smoothed probabilities (None once the hand weights take
        over): the first k with raw_cum[k] + alpha (k + 1) > u (1 + alpha |A|), which is
        `smooth`'s cumulative inverted without building it, as the loop does every iteration."""
        return self._draw(raw_cum, iteration, u)


def _laplace(alpha0: float, rate: float, cutoff: float | None, n_actions: int = N_ACTIONS):
    """`LaplaceSmoothing.action_weights` and `.draw` for these numbers, as closures."""

    def action_weights(raw_cum, iteration, actions):
        alpha = alpha0 + rate * iteration
        if cutoff is not None and alpha >= cutoff:
            return None
        scale = 1.0 + alpha * n_actions
        return [
            ((raw_cum[a] - raw_cum[a - 1] if a else raw_cum[0]) + alpha) / scale for a in actions
        ]

    def draw(raw_cum, iteration, u):
        alpha = alpha0 + rate * iteration
        if cutoff is not None and alpha >= cutoff:
            return None
        v = u * (raw_cum[-1] + alpha * N_ACTIONS)
        # unrolled over minigrid's seven actions: a draw runs every iteration, and a loop's
        # own bookkeeping (its counter and bound) weighed as much as the sums compared
        if raw_cum[0] + alpha > v:
            return 0
        if raw_cum[1] + alpha * 2 > v:
            return 1
        if raw_cum[2] + alpha * 3 > v:
            return 2
        if raw_cum[3] + alpha * 4 > v:
            return 3
        if raw_cum[4] + alpha * 5 > v:
            return 4
        if raw_cum[5] + alpha * 6 > v:
            return 5
        return 6

    def draw_any(raw_cum, iteration, u):
        # the same inversion over a game's actions (not unrolled: |A| is the game's)
        alpha = alpha0 + rate * iteration
        if cutoff is not None and alpha >= cutoff:
            return None
        v = u * (raw_cum[-1] + alpha * n_actions)
        last = n_actions - 1
        for k in range(last):
            if raw_cum[k] + alpha * (k + 1) > v:
                return k
        return last

    return action_weights, (draw if n_actions == N_ACTIONS else draw_any)


class NoSmoothing:
    """The raw cloned probabilities throughout (for ablations)."""

    def for_actions(self, n_actions: int) -> NoSmoothing:
        return self  # it reads no action count

    def switch_at(self) -> float:
        return float("inf")

    def smooth(self, raw_cum: list[float], iteration: int) -> list[float]:
        return raw_cum

    def action_weights(
        self, raw_cum: list[float], iteration: int, actions: Sequence[int]
    ) -> list[float]:
        return [raw_cum[a] - (raw_cum[a - 1] if a > 0 else 0.0) for a in actions]

    def draw(self, raw_cum: list[float], iteration: int, u: float) -> int:
        return bisect_right(raw_cum, u * raw_cum[-1])


class _RunViews:
    """One run's look-ups of the cloned probabilities: the cumulative of each node's view, kept
    by node, and of each view the run has met, kept by its signature; and how the views first
    met in the run came (from the policy's cache or its network)."""

    def __init__(self, policy, signature, of_signature=None):
        self.policy = policy
        self.signature = signature  # the view's signature of a state of the run's map
        # the probabilities of a signature's view (minigrid's: `policy.of_signature`)
        self.of_signature = policy.of_signature if of_signature is None else of_signature
        self.by_node: dict[int, list[float]] = {}
        self.by_view: dict[bytes, list[float]] = {}
        self.unkept = 0  # look-ups for no node (a state of no tree): not kept in by_node
        self.shared_hits = self.misses = 0
        self.inference_s = 0.0

    def raw(self, node: int | None, state: State) -> list[float]:
        """The cumulative cloned probabilities of the view at `state`, kept by node (a node's
        state never changes)."""
        raw = self.by_node.get(node)  # (None for node None: nothing is kept under None)
        if raw is None:
            signature = self.signature(state)
            raw = self.by_view.get(signature)
            if raw is None:
                raw = self.first(signature)
            if node is None:
                self.unkept += 1
            else:
                self.by_node[node] = raw
        return raw

    def first(self, signature: bytes) -> list[float]:
        """The cumulative of a view this run has not met: from the policy's cache, or the
        network."""
        policy = self.policy
        cum = policy.cache.get(signature)
        if cum is None:  # a view the network has not seen: ask it
            self.misses += 1
            start = time.perf_counter()
            probs = self.of_signature(signature)
            self.inference_s += time.perf_counter() - start
            # the policy's probabilities lie on a grid (carrt.bc.inference.on_grid): their
            # sums are exact, so this cumulative and every draw from it are the same on
            # every machine; the last is 1 whatever policy is asked
            cum = list(accumulate(probs))
            cum[-1] = 1.0
            policy.cache[signature] = cum
        else:
            self.shared_hits += 1
        self.by_view[signature] = cum
        return cum


def _smoothing_functions(smoothing):
    """A smoothing's `action_weights` and `draw`, as it binds them (`LaplaceSmoothing.bind`)
    or as its methods."""
    bind = getattr(smoothing, "bind", None)
    return bind() if bind is not None else (smoothing.action_weights, smoothing.draw)


def _view_signer(game):
    """A state's view, given the state, from a game of the contract: the game restored to it and
    its `first_person_view()`, as bytes (the view is its own signature)."""
    restore, view = game.restore, game.first_person_view

    def signature(state) -> bytes:
        restore(state)
        return view().tobytes()

    return signature


class ClonedPrior(PolicyPrior):
    """CA-RRT's prior: the cloned policy's probabilities for the view at the node, smoothed,
    with a switch to the hand weights once the smoothing reaches its cutoff.

    The view is a deterministic function of the state, and a node's state never changes, so
    each node's probabilities are looked up once; across nodes they are cached by the view's
    signature (`Simulator.view_signature`, a few microseconds), so that a view goes through the
    network once however many states share it. The policy's cache, keyed the same way, carries
    views over from earlier runs of the process, on any map.

    The methods say what the prior gives. `start` binds, for its run, functions that give the
    same as `action_weights`, `draw`, `draw_cloned`, `draw_view` and `draw_cloned_view` over
    that run's tables, as instance attributes under those names: a planner asks one at every
    node or iteration, and a bound function reads no attribute (tests/test_frontier_speed.py
    checks that they agree). None of them refers to the prior, so no cycle holds a run's
    tables. To watch a run's draws, wrap them after `start`. The `_view` two take the state's
    view itself (its bytes), for a planner that hands it in (`draw_view`).
    """

    def __init__(self, policy, smoothing, fallback: Sequence[float]):
        self.policy = policy
        self.smoothing = smoothing
        # one weight per action of the policy (minigrid's 7, an Atari policy's 18)
        n = getattr(policy, "n_actions", N_ACTIONS)
        if n == N_ACTIONS and len(fallback) != n and len(fallback) > 0:
            raise ValueError(
                f"the cloned policy has {n} actions and the hand weights (weights.per_action) "
                f"{len(fallback)}: give one weight per action, or, on a game of other actions, "
                "clone a policy from a demonstration on it (on Montezuma: demo=montezuma "
                "bc=cnn_atari)"
            )
        self.fallback = FixedPrior(fallback, n_actions=n)
        self._switch = smoothing.switch_at()
        self._view_frames = None

    def start(self, problem: Problem) -> None:
        game = problem.sim
        fpv = getattr(game, "fpv", None)
        if fpv is not None:
            # the view's signature given the state (no reading it back from the Simulator), as
            # a function with the map's tables bound in (`FirstPersonView.signer`)
            self._run = _RunViews(self.policy, fpv.signer())
        else:  # a game of the contract: its `first_person_view()`, the image as its signature
            self._check_game(game)
            self.smoothing = self.smoothing.for_actions(game.n_actions)
            self._run = _RunViews(self.policy, _view_signer(game), self.policy.of_view)
            self._view_frames = lambda: getattr(game, "view_frames", 0)
        for name, function in self._bind(self._run).items():
            setattr(self, name, function)

    def _check_game(self, game) -> None:
        """One line when the policy cannot guide this game: no view, or other actions."""
        game.first_person_view()  # a game without one raises NoView, naming it
        ours = getattr(self.policy, "n_actions", N_ACTIONS)
        if ours != game.n_actions:
            raise ValueError(
                f"the cloned policy has {ours} actions and {getattr(game, 'env_id', 'the game')} "
                f"has {game.n_actions}: clone one from a demonstration on this game (on "
                "Montezuma: demo=montezuma bc=cnn_atari)"
            )

    def _bind(self, run: _RunViews) -> dict:
        """This run's `action_weights`, `draw`, `draw_cloned`, `draw_view` and
        `draw_cloned_view`, over `run`'s tables."""
        by_node, by_view, signature, first, raw_of = (
            run.by_node,
            run.by_view,
            run.signature,
            run.first,
            run.raw,
        )
        switch = self._switch
        smooth_weights, smooth_draw = _smoothing_functions(self.smoothing)
        fallback_weights, fallback_draw = self.fallback.action_weights, self.fallback.draw

        def action_weights(node, state, iteration, actions):
            if iteration < switch:
                raw = by_node.get(node)
                if raw is None:  # `run.raw`, inline: a Frontier asks at every new node
                    if node is None:
                        raw = raw_of(node, state)
                    else:
                        key = signature(state)
                        raw = by_view.get(key)
                        if raw is None:
                            raw = first(key)
                        by_node[node] = raw
                found = smooth_weights(raw, iteration, actions)
                if found is not None:
                    return found
            return fallback_weights(node, state, iteration, actions)

        def draw(node, state, iteration, u):
            if iteration < switch:
                raw = by_node.get(node)
                if raw is None:
                    raw = raw_of(node, state)
                action = smooth_draw(raw, iteration, u)
                if action is not None:
                    return action
            return fallback_draw(node, state, iteration, u)

        def draw_cloned(node, state, iteration, u):
            raw = by_node.get(node)
            if raw is None:
                raw = raw_of(node, state)
            return bisect_right(raw, u)  # raw[-1] is 1.0 exactly (`_RunViews.first`)

        def draw_view(view, iteration, u):
            if iteration < switch:
                raw = by_view.get(view)
                if raw is None:
                    raw = first(view)
                run.unkept += 1  # a look-up of no node, which `hits` counts
                action = smooth_draw(raw, iteration, u)
                if action is not None:
                    return action
            return fallback_draw(None, None, iteration, u)

        def draw_cloned_view(view, iteration, u):
            raw = by_view.get(view)
            if raw is None:
                raw = first(view)
            run.unkept += 1
            return bisect_right(raw, u)

        return {
            "action_weights": action_weights,
            "draw": draw,
            "draw_cloned": draw_cloned,
            "draw_view": draw_view,
            "draw_cloned_view": draw_cloned_view,
        }

    @property
    def hits(self) -> int:
        """Look-ups of a view this run had met already: every look-up past the node's record
        (one per node kept, one per state of no node) but each view's first."""
        run = self._run
        return len(run.by_node) + run.unkept - len(run.by_view)

    @property
    def shared_hits(self) -> int:
        """Views first met in this run that the policy's cache held (from an earlier run)."""
        return self._run.shared_hits

    @property
    def misses(self) -> int:
        """Views that went through the network in this run."""
        return self._run.misses

    @property
    def inference_s(self) -> float:
        return self._run.inference_s

    def raw(self, state: State) -> list[float]:
        """Cumulative cloned probabilities of the view at `state`, a state of the run's map."""
        return self._run.raw(None, state)

    def cumulative(self, node: int | None, state: State, iteration: int) -> list[float]:
        """The smoothed cumulative probabilities at the node."""
        if iteration >= self._switch:
            return self.fallback.cumulative()
        smoothed = self.smoothing.smooth(self._run.raw(node, state), iteration)
        return self.fallback.cumulative() if smoothed is None else smoothed

    def action_weights(
        self, node: int | None, state: State, iteration: int, actions: Sequence[int]
    ) -> list[float]:
        """`Prior.action_weights`, from the smoothing's own (`LaplaceSmoothing.action_weights`):
        only the entries asked for are computed."""
        if iteration < self._switch:
            raw = self._run.raw(node, state)
            found = self.smoothing.action_weights(raw, iteration, actions)
            if found is not None:
                return found
        return self.fallback.action_weights(node, state, iteration, actions)

    def draw(self, node: int | None, state: State, iteration: int, u: float) -> int:
        if iteration < self._switch:
            action = self.smoothing.draw(self._run.raw(node, state), iteration, u)
            if action is not None:
                return action
        return self.fallback.draw(node, state, iteration, u)

    def draw_cloned(self, node: int | None, state: State, iteration: int, u: float) -> int:
        """The action u draws from the cloned probabilities themselves, neither smoothed nor
        switched: pi_BC, which the paper's Algorithm 1 rolls out (line 4)."""
        return bisect_right(self._run.raw(node, state), u)  # raw[-1] is 1.0 exactly

    @property
    def views_until(self) -> float:
        """The first iteration at which `draw` and `draw_view` read no view (the switch to the
        hand weights; inf: never): a planner that hands the view in need not read it after."""
        return self._switch

    def _of_view(self, view: bytes) -> list[float]:
        run = self._run
        raw = run.by_view.get(view)
        if raw is None:
            raw = run.first(view)
        run.unkept += 1  # a look-up of no node, which `hits` counts
        return raw

    def draw_view(self, view: bytes | None, iteration: int, u: float) -> int:
        """`draw` at a state given by its view, the bytes of the game's `first_person_view()`
        there (the view is its own signature): for a planner that stands at states it never
        snapshotted (Go-Explore on a game, whose loop keeps the views of the states it
        restores). `view` may be None from `views_until` on, where the hand weights draw."""
        if iteration < self._switch:
            action = self.smoothing.draw(self._of_view(view), iteration, u)
            if action is not None:
                return action
        return self.fallback.draw(None, None, iteration, u)

    def draw_cloned_view(self, view: bytes, iteration: int, u: float) -> int:
        """`draw_cloned` at a state given by its view (as `draw_view`)."""
        return bisect_right(self._of_view(view), u)  # raw[-1] is 1.0 exactly

    def action_weights_view(
        self, view: bytes | None, iteration: int, actions: Sequence[int]
    ) -> list[float]:
        """`action_weights` at a state given by its view (as `draw_view`): for a planner that
        weighs a state's actions once, when it keeps the state (Frontier on a game)."""
        if iteration < self._switch:
            found = self.smoothing.action_weights(self._of_view(view), iteration, actions)
            if found is not None:
                return found
        return self.fallback.action_weights(None, None, iteration, actions)

    def run_state(self) -> dict:
        """The run's tables (each node's and each view's cloned probabilities) and counts."""
        run = self._run
        counts = ("unkept", "shared_hits", "misses", "inference_s")
        return {
            "by_node": run.by_node,
            "by_view": run.by_view,
            **{name: getattr(run, name) for name in counts},
        }

    def resume(self, state: dict) -> None:
        run = self._run
        # in place: the functions `start` bound read these very dicts
        run.by_node.update(state["by_node"])
        run.by_view.update(state["by_view"])
        for name in ("unkept", "shared_hits", "misses", "inference_s"):
            setattr(run, name, state[name])

    def stats(self) -> dict:
        meta = getattr(self.policy, "meta", {})
        return {
            # which policy drew: its checkpoint's name (the hash of demo + bc recipe), the hash
            # of its weights, and whether the package shipped it or this machine trained it
            "bc_checkpoint": meta.get("checkpoint"),
            "bc_checkpoint_weights": meta.get("weights"),
            "bc_checkpoint_source": meta.get("source"),
            "bc_view_cache_hits": self.hits,
            # views first met in this run but cached from an earlier run of this process
            "bc_view_cache_shared_hits": self.shared_hits,
            "bc_view_cache_misses": self.misses,
            "bc_inference_s": round(self.inference_s, 4),
            "bc_switch_iteration": None if self._switch == float("inf") else self._switch,
            # a game's frames spent drawing restored states' screens for their views
            **({} if self._view_frames is None else {"bc_view_frames": self._view_frames()}),
        }


class StateClonedPrior(ClonedPrior):
    """`ClonedPrior` for a planner that asks it by state, without a node (Go-Explore's steps):
    each state's cloned probabilities are kept by the state itself, one dict lookup where the
    view's signature takes several, since exploration returns to the same states again and
    again. The same draws and the same counts: a state met again is a view the prior's cache
    holds, so it counts as the hit the signature's lookup would have counted. Asked with a node
    (the rollouts'), it is ClonedPrior. On a game beyond minigrid Go-Explore asks it by view
    (`draw_view`), never by state: an Atari `Snapshot` compares by its RAM key, which states of
    different views share (the view shows what moves near the player; the key holds the
    player's position), and the state its loop stands at is seldom snapshotted."""

    def start(self, problem: Problem) -> None:
        self._by_state: dict = {}
        super().start(problem)

    def run_state(self) -> dict:
        return {**super().run_state(), "by_state": self._by_state}

    def resume(self, state: dict) -> None:
        super().resume(state)
        self._by_state.update(state["by_state"])

    def _bind(self, run: _RunViews) -> dict:
        functions = super()._bind(run)
        by_node_draw, by_state, raw_of = functions["draw"], self._by_state, run.raw
        switch = self._switch
        smooth_draw = _smoothing_functions(self.smoothing)[1]
        fallback_draw = self.fallback.draw

        def draw(node, state, iteration, u):
            if node is not None or iteration >= switch:
                return by_node_draw(node, state, iteration, u)
            raw = by_state.get(state)
            if raw is None:
                raw = by_state[state] = raw_of(None, state)
            else:
                run.unkept += 1  # a look-up of no node, which `hits` counts
            action = smooth_draw(raw, iteration, u)
            return fallback_draw(node, state, iteration, u) if action is None else action

        functions["draw"] = draw
        return functions

    def draw(self, node: int | None, state, iteration: int, u: float) -> int:
        if node is not None or iteration >= self._switch:
            return super().draw(node, state, iteration, u)
        raw = self._by_state.get(state)
        if raw is None:
            raw = self._by_state[state] = self.raw(state)
        else:
            self._run.unkept += 1  # a look-up of no node, which `hits` counts
        action = self.smoothing.draw(raw, iteration, u)
        return self.fallback.draw(node, state, iteration, u) if action is None else action
