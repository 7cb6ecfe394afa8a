"""carrt: RRT-family planners for automated game-state exploration.

Implements "Efficient Exploration via First-Person Behavior Cloning Assisted Rapidly-Exploring
Random Trees" (CA-RRT) with its environments, baselines and experiments.

Importing carrt (any of its modules) registers the paper's maps with gymnasium, as importing
minigrid registers minigrid's: ``gymnasium.make("CARRT/DualHallway-v0")`` then works. The entry
points are strings, so a map's module (`carrt.envs`) loads on the first `make` of one of its ids
and the layers below the maps (`carrt.sim`, `carrt.reach`, `carrt.planners`) never import it.
"""

from gymnasium.envs.registration import register, registry

from carrt import compiled

# the hot modules load compiled when built and up to date with their source (carrt.compiled)
compiled.install()

__version__ = "0.1.0"

# id -> (the env class in carrt.envs, its keyword arguments): the paper's maps
PAPER_ENVS: dict[str, tuple[str, dict]] = {
    "CARRT/DualHallway-v0": ("DualHallwayEnv", {}),
    "CARRT/SidewaysDualHallway-v0": ("DualHallwayEnv", {"sideways": True, "width": 7}),
    "CARRT/DualHallwayDistractors-v0": ("DualHallwayEnv", {"n_distractors": 5}),
    "CARRT/DualHallwayObstacles-v0": ("DualHallwayEnv", {"n_distractors": 5, "n_obstacles": 5}),
    "CARRT/CascadingLockDoor-v0": ("CascadingLockDoorEnv", {"num_rooms": 2}),
    "CARRT/CascadingLockDoor-3-v0": ("CascadingLockDoorEnv", {"num_rooms": 3}),
    "CARRT/CascadingLockDoor-4-v0": ("CascadingLockDoorEnv", {"num_rooms": 4}),
}


def _register() -> None:
    for env_id, (cls, kwargs) in PAPER_ENVS.items():
        if env_id not in registry:  # a reload of carrt registers nothing twice
            register(id=env_id, entry_point=f"carrt.envs:{cls}", kwargs=kwargs)


_register()
