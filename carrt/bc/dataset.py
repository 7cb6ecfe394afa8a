"""The behaviour-cloning dataset: a demonstration replayed on its own instance."""

from __future__ import annotations

import numpy as np

from carrt.demos.base import Demonstration
from carrt.sim import Simulator


def replay_views(demo: Demonstration) -> tuple[np.ndarray, np.ndarray]:
    """(views, actions): the first-person view (56x56x3 uint8) the player saw before each action
    (an Atari game's: the frame's window around the player, carrt.demos.atari)."""
    if demo.env_id.startswith("ALE/"):
        from carrt.demos.atari import replay_views as game_views

        return game_views(demo)
    sim = Simulator.make(demo.env_id, demo.instance, **dict(demo.env_kwargs))
    views, actions = [], []
    for action in demo.actions:
        views.append(sim.first_person_view())
        actions.append(int(action))
        sim.step(int(action))
    if not views:
        raise ValueError(f"demonstration {demo.name or demo.env_id!r} has no actions to clone")
    return np.stack(views).astype(np.uint8), np.asarray(actions, dtype=np.int64)


def mirror(views: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The same moments seen in a mirror: the view flipped left-right, left and right swapped.

    minigrid's first-person view puts the agent at the bottom centre facing up, so a left-right
    flip of the image is the mirrored world, in which turning left is turning right.
    """
    swapped = actions.copy()
    swapped[actions == 0], swapped[actions == 1] = 1, 0
    return views[:, :, ::-1, :].copy(), swapped
