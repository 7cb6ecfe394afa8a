"""CA-RRT and HS-RRT on Atari: the Montezuma demonstration, its cloned policy, the planners.

The demonstration (carrt/demos/data/montezuma) must replay exactly through gymnasium's own
`env.step`; training on it must be deterministic; the planners that use it must give the same
record for the same seed, and their found cells must replay through gymnasium.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from carrt.bc.checkpoint import weights_digest
from carrt.demos import DEMO_INSTANCE, load_demo, save_demo
from carrt.demos.atari import SCRIPT, montezuma_demo, replay
from carrt.demos.storage import DemoMismatchError
from carrt.games.atari import GAMES, view_window
from carrt.run import explore, run

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
MONTEZUMA = "ALE/MontezumaRevenge-v5"
SPEC = GAMES["MontezumaRevenge"]


def cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(
            config_name="config",
            overrides=[
                "env=atari",
                "demo=montezuma",
                "bc=cnn_atari",
                "weights=atari",
                "progress=false",
                *overrides,
            ],
        )


@pytest.fixture(scope="module")
def demo():
    return load_demo("montezuma", env_id=MONTEZUMA, instance=DEMO_INSTANCE)


def gymnasium_play(actions, seed):
    """(RAM, view, reward) of every step through gymnasium's env, made as the issue names it."""
    import ale_py

    gym.register_envs(ale_py)
    env = gym.make(MONTEZUMA, frameskip=4, repeat_action_probability=0.0)
    obs, _ = env.reset(seed=seed)
    ale = env.unwrapped.ale
    rams, views, rewards = [ale.getRAM().copy()], [view_window(SPEC, ale.getRAM(), obs)], []
    for action in actions:
        obs, reward, terminated, truncated, _ = env.step(int(action))
        assert not (terminated or truncated)
        rams.append(ale.getRAM().copy())
        views.append(view_window(SPEC, ale.getRAM(), obs))
        rewards.append(reward)
    env.close()
    return np.stack(rams), np.stack(views), rewards


def test_the_demo_replays_exactly_through_gymnasium(demo):
    import minari

    episode = minari.MinariDataset(ROOT / "carrt/demos/data/montezuma/data")[0]
    assert demo.source == "scripted" and len(demo.actions) == sum(n for _, n, _ in SCRIPT)
    assert list(episode.actions) == list(demo.actions)
    rams, views, rewards = gymnasium_play(demo.actions, demo.instance)
    # every step's RAM and first-person view are the stored ones, bit for bit
    assert np.array_equal(rams, episode.infos["ram"])
    assert np.array_equal(views, episode.observations)
    assert episode.observations.shape == (len(demo.actions) + 1, 56, 56, 3)
    # the key (100), then the door (300), then room 0, and no life lost
    gains = [i for i, r in enumerate(rewards) if r]
    assert [rewards[i] for i in gains] == [100, 300]
    room = rams[:, SPEC.room]
    assert room[0] == 1 and room[-1] == 0 and np.flatnonzero(room == 0)[0] > gains[1]
    assert rams[gains[0] + 1, SPEC.inventory] != 0
    assert (rams[:, 58] == rams[0, 58]).all()  # Montezuma's lives byte (AtariARI num_lives=58)
    # Montezuma with sticky actions off plays alike on every seed
    other, _, _ = gymnasium_play(demo.actions, 0)
    assert np.array_equal(other, rams)


def test_the_shipped_demo_is_what_the_script_plays(demo):
    assert montezuma_demo(DEMO_INSTANCE) == demo
    views, rams = replay(demo)  # carrt's AtariGame
    assert views.shape == (len(demo.actions) + 1, 56, 56, 3) and rams.shape[1] == 128


def test_a_demo_whose_views_were_changed_is_refused(demo, tmp_path):
    import h5py

    path = save_demo(demo, tmp_path / "mz")
    with h5py.File(path / "data" / "main_data.hdf5", "r+") as f:
        (group,) = [f[k] for k in f if k.startswith("episode")]
        obs = group["observations"][()]
        obs[100, 28, 28] ^= 0xFF
        group["observations"][...] = obs
    with pytest.raises(DemoMismatchError) as e:
        load_demo(str(path))
    assert "after step 100" in str(e.value) and "\n" not in str(e.value)


def test_training_on_it_is_deterministic(demo):
    from carrt.bc.train import as_dict, train

    bc = as_dict(cfg().bc)
    bc["epochs"] = 2
    first, second = train(demo, bc), train(demo, bc)
    assert weights_digest(first["state_dict"]) == weights_digest(second["state_dict"])
    assert first["state_dict"]["head.6.weight"].shape[0] == 18
    assert first["train_samples"] == len(demo.actions)
    bc["seed"] = 1
    assert weights_digest(train(demo, bc)["state_dict"]) != weights_digest(first["state_dict"])


def test_the_montezuma_policy_ships():
    from carrt.bc import ship
    from carrt.bc.checkpoint import checkpoint_name, shipped_manifest, shipped_path

    name = checkpoint_name(*ship.recipe("montezuma", "cnn_atari", 0))
    assert shipped_path(name) is not None and name in shipped_manifest()


PROCESS_DEPENDENT = (
    "bc_inference_s",
    "bc_view_cache_hits",
    "bc_view_cache_shared_hits",
    "bc_view_cache_misses",
)


def outcome(planner: str, seed: int, budget: int = 150) -> dict:
    problem, result, _ = explore(cfg(f"planner={planner}", f"seed={seed}", f"budget={budget}"))
    return {
        "discoveries": result.discoveries,
        "iterations": result.iterations,
        "env_steps": result.env_steps,
        "tree_size": result.tree_size,
        "seeded": result.positions_seeded,
        # what a run does, not how fast nor what the process's policy cache held before it
        "extras": {k: v for k, v in result.extras.items() if k not in PROCESS_DEPENDENT},
        "rooms": dict(problem.sim.rooms),
    }


@pytest.mark.parametrize("planner", ["ca_rrt", "ca_rrt_prior_only", "ca_rrt_seed_only", "hs_rrt"])
def test_the_planners_are_deterministic_on_atari(planner):
    first, again = outcome(planner, 0), outcome(planner, 0)
    assert first == again
    assert first["iterations"] == 150 and first["discoveries"]
    if planner != "hs_rrt":
        assert first["extras"]["bc_checkpoint_source"] == "shipped"
        assert outcome(planner, 1)["discoveries"] != first["discoveries"]


def test_hs_rrt_is_seeded_with_the_demos_states(demo):
    """Its tree holds the demonstration's states: its cells and room 0, where it ends."""
    result = outcome("hs_rrt", 0, budget=20)
    assert result["extras"]["demo_steps"] == len(demo.actions)
    assert result["seeded"] >= 20 and (0, 0) in result["rooms"]
    assert result["rooms"][(0, 0)] <= len(demo.actions)  # reached while seeding


def test_found_cells_replay_through_gymnasium(tmp_path, capsys):
    from carrt.replay import main as replay_main

    for planner in ("hs_rrt", "ca_rrt"):
        run_dir = tmp_path / planner
        record = run(cfg(f"planner={planner}", "budget=60"), run_dir)
        assert record["game"]["cells_found"] >= 2
        assert replay_main([str(run_dir), "--cell", "all"]) == 0


@pytest.mark.parametrize(
    ("overrides", "words"),
    [
        # a game the view cannot find the player in
        (["planner=ca_rrt", "env.game=Venture", "cell=room"], ["Venture", "view", "Montezuma"]),
        # a minigrid policy on an Atari game
        (["planner=ca_rrt", "demo=dual_hallway", "bc=cnn"], ["7 actions", "18", "cnn_atari"]),
        # a minigrid demonstration for HS-RRT on an Atari game
        (["planner=hs_rrt", "demo=dual_hallway"], ["HS-RRT", "DualHallway", "Montezuma"]),
    ],
)
def test_a_policy_or_demo_the_game_cannot_take_is_one_line(tmp_path, overrides, words):
    from hydra.errors import InstantiationException

    from carrt.run import root_message

    with pytest.raises((ValueError, InstantiationException)) as e:
        run(cfg("budget=20", *overrides), tmp_path / "run")
    message = root_message(e.value)  # what the command line prints
    assert "\n" not in message and all(w in message for w in words), message
    assert not (tmp_path / "run").exists()


def test_a_minigrid_bc_config_on_the_atari_demo_is_refused(demo):
    from carrt.bc.train import as_dict, train

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        bc = as_dict(compose(config_name="config", overrides=["bc=cnn"]).bc)
    with pytest.raises(ValueError, match="cnn_atari"):
        train(demo, bc)
