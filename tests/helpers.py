"""Shared test helpers: a tiny hand-built env, the full observable state, BFS planning."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable

import numpy as np

from carrt.envs.base import ExplorationEnv
from carrt.objects import encode_full
from carrt.sim import Simulator
from carrt.state import DROP, FORWARD, LEFT, PICKUP, RIGHT, TOGGLE

ALL_ACTIONS = (LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE)
WALK = (LEFT, RIGHT, FORWARD)


class TinyEnv(ExplorationEnv):
    """A walled w x h room whose contents `build(env, grid)` places (it must set the agent)."""

    def __init__(self, build: Callable, width: int = 5, height: int = 5, **kwargs):
        self._build = build
        super().__init__(width=width, height=height, **kwargs)

    def _gen_grid(self, width: int, height: int) -> None:
        grid = self._new_grid(width, height)
        grid.wall_rect(0, 0, width, height)
        self._build(self, grid)


def full_state(env) -> tuple:
    """Everything observable about a minigrid env's game state, object identity aside:
    agent, what it carries (and what that hides), every cell's encoding and box contents."""
    env = env.unwrapped
    carrying = env.carrying
    hidden = tuple(
        (i, encode_full(o.contains))
        for i, o in enumerate(env.grid.grid)
        if o is not None and o.contains
    )
    return (
        (int(env.agent_pos[0]), int(env.agent_pos[1])),
        int(env.agent_dir),
        None if carrying is None else encode_full(carrying),
        None if carrying is None or carrying.contains is None else encode_full(carrying.contains),
        # every cell's full encoding (a MultiLockDoor's locks included)
        tuple(None if o is None else encode_full(o) for o in env.grid.grid),
        hidden,
    )


def front(env) -> tuple[int, int]:
    x, y = env.unwrapped.front_pos
    return int(x), int(y)


def bfs(
    sim: Simulator,
    goal: Callable[[object], bool],
    actions: Iterable[int] = ALL_ACTIONS,
    max_states: int = 200_000,
) -> list[int]:
    """Shortest action sequence from the simulator's state to one where `goal(env)` holds.

    Leaves the simulator in the goal state. Fails the test when no such state is found.
    """
    actions = tuple(actions)
    env = sim.env
    start = sim.snapshot()
    if goal(env):
        return []
    parent: dict = {start: None}
    queue = deque([start])
    while queue:
        state = queue.popleft()
        for action in actions:
            sim.restore(state)
            sim.step(action)
            child = sim.snapshot()
            if child in parent:
                continue
            parent[child] = (state, action)
            if goal(env):
                path = []
                node = child
                while parent[node] is not None:
                    node, a = parent[node]
                    path.append(a)
                return path[::-1]
            queue.append(child)
            assert len(parent) <= max_states, "bfs: goal not found within max_states"
    sim.restore(start)
    raise AssertionError("bfs: goal unreachable")


def walk_to_face(sim: Simulator, target: tuple[int, int]) -> list[int]:
    """Turn and walk (no other action) until the agent faces `target`."""
    return bfs(sim, lambda env: front(env) == tuple(target), actions=WALK)


def explorer_actions(rng: np.random.Generator, env, n: int):
    """A random policy that likes to go straight and to interact, so that random runs reach
    objects and change the world. Yields actions drawn from the env's *current* state (two envs
    driven by it must be kept equal)."""
    base = env.unwrapped
    for _ in range(n):
        cell = base.grid.get(*front(base))
        u = rng.random()
        if cell is not None and cell.type != "wall" and u < 0.5:
            yield int(rng.choice([PICKUP, TOGGLE]))
        elif base.carrying is not None and cell is None and u < 0.05:
            yield DROP
        elif (cell is None or cell.can_overlap()) and u < 0.7:
            yield FORWARD
        else:
            yield int(rng.choice([LEFT, RIGHT, LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE, 6]))
