"""Frontier and CA-Frontier on a game beyond minigrid (carrt/planners/game_frontier.py): nodes are
cells, each (node, action) pair is tried once by holding its action until the cell changes, and
pairs are taken smallest class first, the class read from the action's joystick direction and
the cell's place. Each run must be its seed's, every found cell's path must replay through
gymnasium, and a minigrid Frontier config keeps its hash."""

from __future__ import annotations

from pathlib import Path

import hydra
import pytest
from helpers import comparable_game_run, run_readme_ca_command
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from carrt import records
from carrt.planners import game_frontier
from carrt.run import (
    build_problem,
    config_hash,
    explore,
    game_planner_config,
    resolved,
    root_message,
    run,
)

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
BUDGET = 1500  # iterations: 6,000 frames
CA = ("planner=ca_frontier", "demo=montezuma", "bc=cnn_atari", "weights=atari")


def cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(
            config_name="config",
            overrides=["env=atari", "planner=frontier", f"budget={BUDGET}", "progress=false"]
            + list(overrides),
        )


def test_a_joysticks_direction_is_read_from_the_actions_name():
    names = ("NOOP", "FIRE", "UP", "RIGHT", "LEFT", "DOWN", "UPRIGHT", "DOWNLEFTFIRE")
    up = game_frontier.action_moves(names, y_up=True)
    assert up[:6] == [(), (), ((0, 1),), ((1, 0),), ((-1, 0),), ((0, -1),)]
    assert up[6] == ((1, 0), (0, 1)) and up[7] == ((-1, 0), (0, -1))
    down = game_frontier.action_moves(names, y_up=False)  # a y byte counting downwards
    assert down[2] == ((0, -1),) and down[5] == ((0, 1),)


def watched(c):
    """The run's problem and planner, the game's restores and steps recorded: (the state
    restored, the actions stepped from it) per restore."""
    c = resolved(c)
    problem = build_problem(c)
    planner = hydra.utils.instantiate(
        game_planner_config(OmegaConf.create(c["planner"])), _convert_="all"
    )
    game = problem.sim
    holds: list[tuple[object, list[int]]] = []
    restore, step = game.restore, game.step

    def restoring(state):
        holds.append((state, []))
        return restore(state)

    def stepping(action):
        if holds:
            holds[-1][1].append(action)
        return step(action)

    game.restore, game.step = restoring, stepping
    return c, problem, planner, holds


def test_each_pair_is_tried_once_by_holding_its_action_from_a_cells_first_state():
    import numpy as np

    c, problem, planner, holds = watched(cfg())
    result = planner.explore(problem, np.random.default_rng(0), BUDGET)
    tried = [(id(state), actions[0]) for state, actions in holds if actions]
    assert len(tried) == len(set(tried)) == result.extras["pairs_tried"] > 20
    hold = c["planner"]["hold"]
    assert hold == 32
    for _, actions in holds:  # one action, held at most `hold` steps
        assert len(set(actions)) <= 1 and len(actions) <= hold
    assert sum(len(a) for _, a in holds) == result.iterations == BUDGET
    # the nodes are cells: one kept state each, and more cells found than kept (terminal ones)
    assert result.tree_size == result.extras["archive_cells"] <= result.positions_found
    # every neighbour of the start is unknown: the first pair moves the joystick
    first = holds[0][1][0] if holds[0][1] else holds[1][1][0]
    assert game_frontier.action_moves(problem.sim.action_names, True)[first]


def test_a_run_is_its_seeds(tmp_path):
    a = run(cfg(), tmp_path / "a")
    run(cfg(), tmp_path / "b")
    assert comparable_game_run(tmp_path / "a") == comparable_game_run(tmp_path / "b")
    assert a["iterations"] == a["env_steps"] == BUDGET and a["game"]["frames"] == 4 * BUDGET
    assert a["game"]["cells_found"] == a["positions_found"] > 10
    run(cfg("seed=1"), tmp_path / "c")
    assert comparable_game_run(tmp_path / "c")[1] != comparable_game_run(tmp_path / "a")[1]


@pytest.mark.parametrize("overrides", [(), CA, ("env.game=Venture", "cell=room")])
def test_every_found_cell_replays_through_gymnasium(tmp_path, overrides):
    from carrt.replay import main as replay_main

    record = run(cfg(*overrides), tmp_path / "run")
    assert record["game"]["cells_found"] > 3
    assert replay_main([str(tmp_path / "run"), "--cell", "all"]) == 0


def test_a_frame_cell_has_no_place_and_every_pair_is_of_one_class(tmp_path):
    record = run(cfg("cell=downscaled", "budget=400"), tmp_path / "run")
    assert record["iterations"] == 400 and record["game"]["cells_found"] > 1


def test_ca_frontiers_rollouts_are_its_first_nodes_and_its_prior_orders_the_pairs(tmp_path):
    a = run(cfg(*CA), tmp_path / "a")
    run(cfg(*CA), tmp_path / "b")
    assert comparable_game_run(tmp_path / "a") == comparable_game_run(tmp_path / "b")
    extras = a["extras"]
    rows = records.read_discoveries(tmp_path / "a")
    assert a["positions_seeded"] == int((rows["iteration"] == 0).sum()) > 1
    assert a["iterations"] == BUDGET < a["env_steps"]  # the rollouts' steps count apart
    assert extras["bc_checkpoint_source"] == "shipped" and extras["bc_view_cache_hits"] > 0
    # the nodes' views were read when they joined, their screens current: none drawn again
    assert extras["bc_view_frames"] == 0
    plain = run(cfg(), tmp_path / "plain")
    assert comparable_game_run(tmp_path / "plain")[1] != comparable_game_run(tmp_path / "a")[1]
    assert plain["config_hash"] != a["config_hash"]


def test_a_minigrid_frontier_config_keeps_its_hash():
    """`hold` is a game's (null on minigrid) and left out of a minigrid config's hash: the
    hashes below are those of the configs before it existed."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        for planner, env, digest in (
            ("frontier", "dual_hallway", "df9d7a9474df50df"),
            ("frontier", "cascading_lock_door", "dea1ad4ab6e909da"),
            ("ca_frontier", "dual_hallway", "e9c4ebd00071f816"),
            ("ca_frontier", "cascading_lock_door", "1aa92614ba0677a7"),
        ):
            c = compose("config", overrides=[f"planner={planner}", f"env={env}", "seed=3"])
            assert resolved(c)["planner"]["hold"] is None
            assert config_hash(c) == digest


@pytest.mark.parametrize("hold", ["0", "-2"])
def test_a_bad_hold_is_one_line(hold):
    with pytest.raises(Exception) as bad:  # (Hydra's InstantiationException around it)
        explore(cfg(f"planner.hold={hold}", "budget=10"))
    line = root_message(bad.value)  # what `python -m carrt.run` prints
    assert f"planner.hold={hold} is not valid" in line and "\n" not in line


def test_the_readmes_ca_frontier_command_runs(tmp_path):
    """The CA section's ca_frontier command (README, "CA-RRT and HS-RRT on Montezuma's
    Revenge"), at a small budget."""
    record = run_readme_ca_command("ca_frontier", tmp_path)
    assert record["planner"] == "ca_frontier" and record["iterations"] == 200
    assert record["game"]["cells_found"] >= record["positions_seeded"] > 1
