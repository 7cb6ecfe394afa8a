"""The recorders' config (`python -m carrt.record`, keyboard and browser alike): its schema and
its compose. Apart from carrt.record, which dispatches to the browser recorder, so that the
browser recorder reads the config without importing the command line that imports it."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from carrt.demos.shipped import DEMO_INSTANCE

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"
CONFIG_NAME = "carrt_record"
# conf/config.yaml's search path: env=atari lives in carrt/games/conf
SEARCH_PATH = "hydra.searchpath=[pkg://carrt.games.conf]"


@dataclass
class RecordConfig:
    # conf/env/*.yaml may override /demo (the run's demonstration), so the group is listed too
    defaults: list[Any] = field(
        default_factory=lambda: [
            "_self_",
            {"demo": "dual_hallway"},
            # every env's keys (conf/env_defaults.yaml), which an Atari env's schema overrides
            "env_defaults",
            {"env": "dual_hallway"},
            {"rules": "ours"},
        ]
    )
    env: Any = None
    demo: Any = None  # not used here
    # the env rules (conf/rules/): a paper env's yaml passes them on
    rules: Any = None
    # an Atari game's cell (conf/cell/, set by env=atari): what the page counts as found
    cell: Any = None
    # the map instance: env.reset(seed=instance)
    instance: int = DEMO_INSTANCE
    # the dataset dir written on exit; default outputs/demos/<env.name>_<instance>
    out: str | None = None
    # --web: where its datasets (<demo.name>-<digest>) and journals (journals/) go
    demos_dir: str = "outputs/demos"
    # minigrid's window
    tile_size: int = 32
    screen_size: int = 640
    # --web: pixels per cell of the page's map (the page scales it to fit; a key press waits
    # for it to be drawn and encoded, so it is no larger than a screen shows DualHallway's 50
    # rows at)
    map_tile_size: int = 16


def compose_config(overrides: list[str]):
    from hydra import compose, initialize_config_dir
    from hydra.core.config_store import ConfigStore

    ConfigStore.instance().store(name=CONFIG_NAME, node=RecordConfig)
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name=CONFIG_NAME, overrides=[SEARCH_PATH, *overrides])
