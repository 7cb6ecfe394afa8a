"""Demonstrations: recording, the scripted tester, loading and saving.

    from carrt.demos import load_demo, scripted_demo, save_demo
    demo = load_demo("dual_hallway")                      # a shipped one (carrt/demos/data/)
    demo = scripted_demo("CARRT/DualHallway-v0", 1_000_000)
    save_demo(demo, "outputs/demos/mine")                 # a Minari dataset dir

Shipped demonstrations are made by `python -m carrt.demos.make`; a person records one with
`python -m carrt.record env=dual_hallway instance=N`. An Atari game's (`montezuma`: scripted key
presses through Montezuma's first room) stores the first-person view per step, the ALE action
indices and the RAM: carrt.demos.atari describes that format.
"""

from carrt.demos.base import Demonstration
from carrt.demos.scripted import demo_positions, scripted_demo
from carrt.demos.shipped import DEMO_INSTANCE, SHIPPED
from carrt.demos.storage import (
    DemoFileError,
    DemoMismatchError,
    DemoNotFoundError,
    load_demo,
    save_demo,
    shipped_names,
)

__all__ = [
    "DEMO_INSTANCE",
    "SHIPPED",
    "DemoFileError",
    "DemoMismatchError",
    "DemoNotFoundError",
    "Demonstration",
    "demo_positions",
    "load_demo",
    "save_demo",
    "scripted_demo",
    "shipped_names",
]
