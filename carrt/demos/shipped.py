"""The demonstrations shipped inside the package (carrt/demos/data/<name>).

They are made by the scripted tester (`python -m carrt.demos.make`; Montezuma's by scripted key
presses, carrt.demos.atari) on instance 1_000_000
(`DEMO_INSTANCE`), outside every sweep's seed range, so that no evaluation run ever sees the map
a demonstration was played on (docs/ARCHITECTURE.md). conf/demo/<name>.yaml loads each one.
"""

from __future__ import annotations

from carrt.demos.atari import ENV_KWARGS, MONTEZUMA

DEMO_INSTANCE = 1_000_000
# name -> (env id, instance, env kwargs)
SHIPPED: dict[str, tuple[str, int, dict]] = {
    "dual_hallway": ("CARRT/DualHallway-v0", DEMO_INSTANCE, {}),
    "cascading_lock_door": ("CARRT/CascadingLockDoor-v0", DEMO_INSTANCE, {}),
    "dual_hallway_noisy": ("CARRT/DualHallway-v0", DEMO_INSTANCE, {}),
    # scripted key presses through Montezuma's first room (carrt.demos.atari.SCRIPT), with
    # gymnasium's kwargs as carrt plays Atari, which a recorded Montezuma demonstration has too
    "montezuma": (MONTEZUMA, DEMO_INSTANCE, dict(ENV_KWARGS)),
}
# name -> the scripted tester's hesitation rate (carrt.demos.scripted): a noisier, more
# human-like play of the same trajectory; the others play clean
NOISE: dict[str, float] = {"dual_hallway_noisy": 0.15}
