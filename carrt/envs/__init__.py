"""The paper's environments, registered with gymnasium on import.

import carrt.envs
env = gymnasium.make("CARRT/DualHallway-v0")
# or, without importing first:
env = gymnasium.make("carrt.envs:CARRT/DualHallway-v0")
"""

from gymnasium.envs.registration import register, registry

from carrt.envs.base import ExplorationEnv
from carrt.envs.cascading_lock_door import CascadingLockDoorEnv
from carrt.envs.dual_hallway import DualHallwayEnv
from carrt.envs.objects import BoundedGrid, HeavyBall, MultiLockDoor

# id -> keyword arguments of the env class; the paper's maps (ARCHITECTURE.md).
PAPER_ENVS: dict[str, tuple[str, dict]] = {
    "CARRT/DualHallway-v0": ("DualHallwayEnv", {}),
    "CARRT/SidewaysDualHallway-v0": ("DualHallwayEnv", {"sideways": True, "width": 7}),
    "CARRT/DualHallwayDistractors-v0": ("DualHallwayEnv", {"n_distractors": 5}),
    "CARRT/DualHallwayObstacles-v0": ("DualHallwayEnv", {"n_distractors": 5, "n_obstacles": 5}),
    "CARRT/CascadingLockDoor-v0": ("CascadingLockDoorEnv", {"num_rooms": 2}),
    "CARRT/CascadingLockDoor-3-v0": ("CascadingLockDoorEnv", {"num_rooms": 3}),
    "CARRT/CascadingLockDoor-4-v0": ("CascadingLockDoorEnv", {"num_rooms": 4}),
}

for _id, (_cls, _kwargs) in PAPER_ENVS.items():
    if _id not in registry:
        register(id=_id, entry_point=f"carrt.envs:{_cls}", kwargs=_kwargs)

__all__ = [
    "PAPER_ENVS",
    "BoundedGrid",
    "CascadingLockDoorEnv",
    "DualHallwayEnv",
    "ExplorationEnv",
    "HeavyBall",
    "MultiLockDoor",
]
