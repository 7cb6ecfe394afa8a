"""The demonstrations shipped inside the package (carrt/demos/data/<name>).

They are made by the scripted tester (`python -m carrt.demos.make`; Montezuma's by scripted key
presses, carrt.demos.atari) on instance 1_000_000
(`DEMO_INSTANCE`), outside every sweep's seed range, so that no evaluation run ever sees the map
a demonstration was played on (docs/ARCHITECTURE.md). conf/demo/<name>.yaml loads each one.
"""

from __future__ import annotations

DEMO_INSTANCE = 1_000_000
# name -> (env id, instance, env kwargs)
SHIPPED: dict[str, tuple[str, int, dict]] = {
    "dual_hallway": ("CARRT/DualHallway-v0", DEMO_INSTANCE, {}),
    "cascading_lock_door": ("CARRT/CascadingLockDoor-v0", DEMO_INSTANCE, {}),
    "dual_hallway_noisy": ("CARRT/DualHallway-v0", DEMO_INSTANCE, {}),
    # scripted key presses through Montezuma's first room (carrt.demos.atari.SCRIPT); its
    # kwargs are gymnasium's, carrt.demos.atari.ENV_KWARGS
    "montezuma": (
        "ALE/MontezumaRevenge-v5",
        DEMO_INSTANCE,
        {"frameskip": 4, "repeat_action_probability": 0.0, "full_action_space": True},
    ),
}
# name -> the scripted tester's hesitation rate (carrt.demos.scripted): a noisier, more
# human-like play of the same trajectory; the others play clean
NOISE: dict[str, float] = {"dual_hallway_noisy": 0.15}
