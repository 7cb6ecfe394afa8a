"""What a process makes of stock minigrid: its tables, its classes' methods, and what its stock
envs observe and draw, under every observation wrapper. Imports gymnasium and minigrid only.

    python tests/minigrid_fingerprint.py   # prints it as JSON, and whether carrt was imported

tests/test_minigrid_compat.py compares this in a process that never imports carrt with the same
in a process that has imported and used all of carrt.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import re
import sys
from typing import Any

import gymnasium as gym
import numpy as np
from minigrid import wrappers
from minigrid.core import constants, grid, mission, world_object
from minigrid.core.world_object import WorldObj
from minigrid.minigrid_env import MiniGridEnv

STOCK_IDS = [
    "MiniGrid-Empty-5x5-v0",
    "MiniGrid-DoorKey-8x8-v0",  # a locked door and its key
    "MiniGrid-KeyCorridorS3R3-v0",  # locked doors and a ball
    "MiniGrid-LockedRoom-v0",
    "MiniGrid-ObstructedMaze-2Dlhb-v1",  # balls blocking locked doors, keys in boxes
    "MiniGrid-Fetch-8x8-N3-v0",
    "MiniGrid-LavaCrossingS9N1-v0",
]
OBSERVATION_WRAPPERS = {
    "none": lambda env: env,
    "ImgObsWrapper": wrappers.ImgObsWrapper,
    "OneHotPartialObsWrapper": wrappers.OneHotPartialObsWrapper,
    "FullyObsWrapper": wrappers.FullyObsWrapper,
    "RGBImgObsWrapper": wrappers.RGBImgObsWrapper,
    "RGBImgPartialObsWrapper": wrappers.RGBImgPartialObsWrapper,
    "DictObservationSpaceWrapper": wrappers.DictObservationSpaceWrapper,
    "SymbolicObsWrapper": wrappers.SymbolicObsWrapper,
    "ViewSizeWrapper": lambda env: wrappers.ViewSizeWrapper(env, agent_view_size=5),
    "FlatObsWrapper": wrappers.FlatObsWrapper,
}
STEPS = 25


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return [str(value.dtype), value.tolist()]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _space(space: gym.Space) -> str:
    # a MissionSpace shows its mission function, with the address it has in this process
    return re.sub(r" at 0x[0-9a-f]+", "", repr(space))


def _digest(value: Any) -> str:
    text = json.dumps(_plain(value), sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def tables() -> dict[str, Any]:
    """Every public constant of minigrid.core.constants."""
    return {
        name: _plain(getattr(constants, name))
        for name in dir(constants)
        if name.isupper() and not name.startswith("_")
    }


def methods() -> dict[str, str]:
    """Where each method of minigrid's classes comes from: a patched one names another module."""
    classes = [grid.Grid, MiniGridEnv, mission.MissionSpace]
    classes += [c for _, c in inspect.getmembers(world_object, inspect.isclass)]
    out = {}
    for cls in classes:
        for name, attr in vars(cls).items():
            func = getattr(attr, "__func__", attr)
            if callable(func) and hasattr(func, "__module__"):
                out[f"{cls.__module__}.{cls.__qualname__}.{name}"] = (
                    f"{func.__module__}.{getattr(func, '__qualname__', name)}"
                )
    return out


def decodings() -> dict[str, str]:
    """minigrid's `WorldObj.decode` of every stock (object, colour, state) triple."""
    out = {}
    for kind in constants.IDX_TO_OBJECT:
        for color in constants.IDX_TO_COLOR:
            for state in constants.STATE_TO_IDX.values():
                try:
                    obj = WorldObj.decode(kind, color, state)
                    got = "None" if obj is None else f"{type(obj).__name__} {obj.encode()}"
                except Exception as e:  # minigrid refuses some triples (the agent's)
                    got = type(e).__name__
                out[f"{kind},{color},{state}"] = got
    return out


def observations() -> dict[str, Any]:
    """Per stock env and wrapper: its observation space and a digest of what it observes along
    a fixed action sequence; per env, a digest of its rgb_array frames."""
    actions = np.random.default_rng(0).integers(0, 6, STEPS).tolist()
    out = {}
    for env_id in STOCK_IDS:
        for name, wrap in OBSERVATION_WRAPPERS.items():
            env = wrap(gym.make(env_id))
            obs, _ = env.reset(seed=1)
            seen = [obs]
            for action in actions:
                seen.append(env.step(action)[0])
            out[f"{env_id} {name}"] = [_space(env.observation_space), _digest(seen)]
        env = gym.make(env_id, render_mode="rgb_array")
        env.reset(seed=1)
        frames = [env.render()]
        for action in actions[:5]:
            env.step(action)
            frames.append(env.render())
        base = env.unwrapped
        frames.append(base.get_frame(tile_size=8, agent_pov=True))
        out[f"{env_id} frames"] = _digest(frames)
    return out


def fingerprint() -> dict[str, Any]:
    return {
        "tables": tables(),
        "methods": methods(),
        "decodings": decodings(),
        "observations": observations(),
    }


if __name__ == "__main__":
    result = fingerprint()
    result["carrt_imported"] = any(m == "carrt" or m.startswith("carrt.") for m in sys.modules)
    print(json.dumps(result))
