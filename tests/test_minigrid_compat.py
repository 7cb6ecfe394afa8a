"""carrt as a minigrid citizen: importing it changes nothing of stock minigrid, and minigrid's
wrappers, gymnasium's checker, pickling, spec JSON, vector envs and rendering work on its ids."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.registration import EnvSpec
from helpers import full_state
from minigrid import wrappers
from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX, STATE_TO_IDX
from minigrid_fingerprint import OBSERVATION_WRAPPERS, fingerprint

from carrt.envs import PAPER_ENVS, HeavyBall, MultiLockDoor
from carrt.reach import reachable_positions
from carrt.sim import Simulator
from carrt.state import DONE

IDS = list(PAPER_ENVS)
TESTS = Path(__file__).resolve().parent

# minigrid.wrappers, each as a user would apply it to one of our envs
WRAPPERS = {
    **{k: w for k, w in OBSERVATION_WRAPPERS.items() if k != "none"},
    "ReseedWrapper": lambda env: wrappers.ReseedWrapper(env, seeds=(3, 4)),
    "ActionBonus": wrappers.ActionBonus,
    "PositionBonus": wrappers.PositionBonus,
    "NoDeath": lambda env: wrappers.NoDeath(env, no_death_types=("lava",)),
    "StochasticActionWrapper": lambda env: wrappers.StochasticActionWrapper(env, prob=0.5),
}
# the wrappers whose observation shows the cell in front of the agent as minigrid's encoding
ENCODING_WRAPPERS = ["none", "ImgObsWrapper", "ViewSizeWrapper", "DictObservationSpaceWrapper"]


def use_all_of_carrt() -> None:
    """What a run does with minigrid: every paper env stepped, drawn whole and first-person,
    simulated, viewed and searched, MultiLockDoors with some locks open included."""
    rng = np.random.default_rng(0)
    for env_id in IDS:
        env = gym.make(env_id, render_mode="rgb_array")
        env.reset(seed=0)
        for door in getattr(env.unwrapped, "doors", [])[1:]:
            door.locks = frozenset(list(door.locks)[:1])  # a lock of each door opened
        for action in rng.integers(0, 6, 30).tolist():
            env.step(action)
        env.render()
        env.unwrapped.get_frame(tile_size=8, agent_pov=True)
        sim = Simulator(env)
        sim.first_person_view()
        sim.view_signature()
        reachable_positions(env)


def test_importing_carrt_changes_nothing_of_minigrid():
    # this process imported carrt and used it; the child never imports carrt
    use_all_of_carrt()
    here = fingerprint()
    child = subprocess.run(
        [sys.executable, str(TESTS / "minigrid_fingerprint.py")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert child.returncode == 0, child.stderr
    there = json.loads(child.stdout)
    assert there.pop("carrt_imported") is False
    for part in ("tables", "methods", "decodings", "observations"):
        differ = sorted(
            k
            for k in here[part].keys() | there[part].keys()
            if here[part].get(k) != there[part].get(k)
        )
        assert differ == [], f"{part} differ from stock minigrid's: {differ}"


def test_minigrid_tables_hold_only_minigrids_types():
    assert max(OBJECT_TO_IDX.values()) == len(OBJECT_TO_IDX) - 1
    assert "multilockdoor" not in OBJECT_TO_IDX and "heavyball" not in OBJECT_TO_IDX
    assert list(STATE_TO_IDX) == ["open", "closed", "locked"]


# -- minigrid's wrappers on our ids ---------------------------------------------------------------


def reset(env, seed: int = 0):
    # ReseedWrapper picks the seed itself (and warns of any other)
    return env.reset(seed=None if isinstance(env, wrappers.ReseedWrapper) else seed)


def steps(env, n: int = 40, seed: int = 0) -> list:
    """Observations of a reset and `n` actions (forward and toggle often, to open doors)."""
    obs, _ = reset(env, seed)
    seen = [obs]
    p = [0.15, 0.15, 0.35, 0.1, 0.1, 0.15]
    for action in np.random.default_rng(seed).choice(6, n, p=p).tolist():
        obs, reward, terminated, truncated, _ = env.step(action)
        assert not terminated and not truncated
        seen.append(obs)
    return seen


@pytest.mark.parametrize("name", list(WRAPPERS))
@pytest.mark.parametrize("env_id", IDS)
def test_minigrid_wrapper_works(env_id, name):
    env = WRAPPERS[name](gym.make(env_id))
    for obs in steps(env):
        assert env.observation_space.contains(obs), name


def test_direction_obs_wrapper_needs_a_goal_our_maps_have_none():
    # an exploration map has no goal, like minigrid's own goal-free maps: the wrapper refuses
    # both alike, with minigrid's message
    for env_id in [*IDS, "MiniGrid-KeyCorridorS3R3-v0"]:
        with pytest.raises(ValueError, match="requires an environment with a Goal object"):
            wrappers.DirectionObsWrapper(gym.make(env_id)).reset(seed=0)


def test_one_hot_sees_each_lock_state_of_a_multilockdoor():
    """The agent faces a MultiLockDoor in each of its states: every wrapper's observation lies
    in its space, and minigrid's encoding shows a door, locked while any lock is."""
    envs = {
        name: (WRAPPERS.get(name, lambda e: e))(gym.make("CARRT/CascadingLockDoor-3-v0"))
        for name in ["none", *WRAPPERS]
    }
    for name, env in envs.items():
        reset(env)
        base = env.unwrapped
        door = base.doors[2]  # three locks
        x, y = (int(v) for v in door.cur_pos)
        base.agent_pos, base.agent_dir = (x, y - 1), 1  # above it, facing down
        locks = sorted(door.locks)
        states = [(frozenset(locks[:k]), False) for k in range(len(locks), -1, -1)]
        states.append((frozenset(), True))
        for locked, is_open in states:
            door.locks, door.is_open = locked, is_open
            obs, *_ = env.step(DONE)
            assert env.observation_space.contains(obs), (name, sorted(locked), is_open)
            expected = "open" if is_open else "locked" if locked else "closed"
            if name in ENCODING_WRAPPERS:
                image = obs["image"] if isinstance(obs, dict) else obs
                front = image[image.shape[0] // 2, image.shape[1] - 2]
                assert tuple(front) == (
                    OBJECT_TO_IDX["door"],
                    COLOR_TO_IDX[door.color],
                    STATE_TO_IDX[expected],
                )
            if name == "OneHotPartialObsWrapper":
                bits = obs["image"][3, 5]
                assert bits[OBJECT_TO_IDX["door"]] == 1
                assert bits[len(OBJECT_TO_IDX) + len(COLOR_TO_IDX) + STATE_TO_IDX[expected]] == 1
                assert bits.sum() == 3


def test_heavy_ball_shows_as_a_locked_ball():
    env = wrappers.OneHotPartialObsWrapper(gym.make("CARRT/DualHallwayObstacles-v0"))
    env.reset(seed=0)
    base = env.unwrapped
    width = base.grid.width
    (index, ball), *_ = [(i, o) for i, o in enumerate(base.grid.grid) if isinstance(o, HeavyBall)]
    x, y = index % width, index // width
    # stand next to it, facing it (d: 0 right, 1 down, 2 left, 3 up)
    for d, (dx, dy) in enumerate([(1, 0), (0, 1), (-1, 0), (0, -1)]):
        if base.grid.get(x - dx, y - dy) is None:
            base.agent_pos, base.agent_dir = (x - dx, y - dy), d
            break
    obs, *_ = env.step(DONE)
    bits = obs["image"][3, 5]
    assert bits[OBJECT_TO_IDX["ball"]] == 1
    assert bits[len(OBJECT_TO_IDX) + COLOR_TO_IDX[ball.color]] == 1
    assert bits[len(OBJECT_TO_IDX) + len(COLOR_TO_IDX) + STATE_TO_IDX["locked"]] == 1


@pytest.mark.parametrize("env_id", IDS)
def test_mission_is_in_minigrids_vocabulary(env_id):
    env = wrappers.DictObservationSpaceWrapper(gym.make(env_id))
    obs, _ = env.reset(seed=0)
    words = env.unwrapped.mission.split()
    assert len(words) >= 2 and all(w in env.word_dict for w in words)
    assert list(obs["mission"][: len(words)]) == [env.word_dict[w] + 1 for w in words]


# -- gymnasium ------------------------------------------------------------------------------------


@pytest.mark.parametrize("env_id", IDS)
def test_pickled_env_goes_on_the_same(env_id):
    env = gym.make(env_id)
    steps(env, 25)
    copy = pickle.loads(pickle.dumps(env))
    assert full_state(copy) == full_state(env)
    for action in [2, 5, 2, 1, 2, 3, 5, 2, 0, 2]:
        a, b = env.step(action)[0], copy.step(action)[0]
        assert np.array_equal(a["image"], b["image"]) and a["direction"] == b["direction"]
        assert a["mission"] == b["mission"]
        assert full_state(copy) == full_state(env)
    # and the Simulator takes it
    assert Simulator(copy).snapshot() == Simulator(env).snapshot()


@pytest.mark.parametrize("env_id", IDS)
def test_spec_round_trips_through_json(env_id):
    spec = gym.spec(env_id)
    again = EnvSpec.from_json(spec.to_json())
    assert again == spec
    made = gym.make(again, agent_view_size=5)
    assert EnvSpec.from_json(made.spec.to_json()) == made.spec
    assert made.spec.kwargs["agent_view_size"] == 5
    obs, _ = made.reset(seed=0)
    assert obs["image"].shape == (5, 5, 3)


@pytest.mark.parametrize("env_id", IDS)
def test_sync_vector_env(env_id):
    vec = gym.make_vec(env_id, num_envs=2, vectorization_mode="sync", render_mode="rgb_array")
    obs, _ = vec.reset(seed=[5, 6])
    assert vec.observation_space.contains(obs)
    for k, seed in enumerate([5, 6]):  # each copy is the env on its own instance
        single, _ = gym.make(env_id).reset(seed=seed)
        assert np.array_equal(obs["image"][k], single["image"])
    obs, reward, terminated, truncated, _ = vec.step(np.array([2, 5]))
    assert vec.observation_space.contains(obs)
    assert reward.tolist() == [0, 0] and not terminated.any() and not truncated.any()
    frames = vec.render()
    assert len(frames) == 2 and all(f.dtype == np.uint8 and f.ndim == 3 for f in frames)
    vec.close()


@pytest.mark.parametrize("env_id", IDS)
def test_render_rgb_array(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    base = env.unwrapped
    assert isinstance(img, np.ndarray) and img.dtype == np.uint8
    assert img.shape == (base.height * 32, base.width * 32, 3)  # minigrid's default tile size
    assert np.array_equal(img, base.get_full_render(highlight=True, tile_size=32))
    # the agent's view, as minigrid draws it, is the Simulator's first-person image
    sim = Simulator(env)
    assert np.array_equal(base.get_frame(tile_size=8, agent_pov=True), sim.first_person_view(8))


def test_multilockdoor_is_a_door_to_minigrid_code():
    # minigrid's own helpers know it by its stock type: pprint_grid, Grid's `in`, agent_sees
    env = gym.make("CARRT/CascadingLockDoor-v0").unwrapped
    env.reset(seed=0)
    door = env.doors[0]
    assert isinstance(door, MultiLockDoor) and (door.color, "door") in env.grid
    x, y = (int(v) for v in door.cur_pos)
    assert env.pprint_grid().splitlines()[y][2 * x : 2 * x + 2] == "L" + door.color[0].upper()
    door.locks = frozenset()
    assert env.pprint_grid().splitlines()[y][2 * x : 2 * x + 2] == "D" + door.color[0].upper()
    env.agent_pos, env.agent_dir = (x, y - 1), 1
    assert env.agent_sees(x, y)
