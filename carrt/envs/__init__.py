"""The paper's environments (registered with gymnasium by importing carrt: see `carrt.PAPER_ENVS`).

import carrt
env = gymnasium.make("CARRT/DualHallway-v0")
# or, without importing first:
env = gymnasium.make("carrt.envs:CARRT/DualHallway-v0")
"""

from carrt import PAPER_ENVS
from carrt.envs.base import ExplorationEnv
from carrt.envs.cascading_lock_door import CascadingLockDoorEnv
from carrt.envs.dual_hallway import DualHallwayEnv
from carrt.objects import BoundedGrid, HeavyBall, MultiLockDoor

__all__ = [
    "PAPER_ENVS",
    "BoundedGrid",
    "CascadingLockDoorEnv",
    "DualHallwayEnv",
    "ExplorationEnv",
    "HeavyBall",
    "MultiLockDoor",
]
