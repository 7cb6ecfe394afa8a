"""Go-Explore on Atari (carrt.planners.go_explore, `GoExplore._explore_game`): carrt's variant
and the reference scripts' presets on the ALE at small budgets (a few thousand frames)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from carrt import records
from carrt.games.atari import PYRAMID_XY, AtariGame, make_problem
from carrt.games.cells import CellParts, CellSpec
from carrt.run import explore, resolved, run

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
BUDGET = 1000  # iterations: 4,000 frames

# (planner, game, cell, extra overrides): each preset on a game whose cell is of its kind
RUNS = (
    ("go_explore", "MontezumaRevenge", "montezuma", ["weights=atari"]),
    ("go_explore_ref_montezuma", "MontezumaRevenge", "montezuma", []),
    ("go_explore_ref_pitfall", "Venture", "room", []),
    ("go_explore_ref_downscaled", "Pitfall", "downscaled", []),
)


def cfg(*overrides: str, env: str = "atari"):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(
            config_name="config",
            overrides=[f"env={env}", f"budget={BUDGET}", "progress=false", *overrides],
        )


def run_cfg(planner: str, game: str, cell: str, extra: list[str]):
    return cfg(f"planner={planner}", f"env.game={game}", f"cell={cell}", *extra)


@pytest.mark.parametrize(("planner", "game", "cell", "extra"), RUNS, ids=lambda v: str(v))
def test_a_go_explore_run_on_atari_is_its_seeds(tmp_path, planner, game, cell, extra):
    """Same config and seed, same record; every frame counted, deaths' included."""
    a = run(run_cfg(planner, game, cell, extra), tmp_path / "a")
    b = run(run_cfg(planner, game, cell, extra), tmp_path / "b")
    assert a["game"] == b["game"] and a["config_hash"] == b["config_hash"]
    assert records.read_discoveries(tmp_path / "a").equals(records.read_discoveries(tmp_path / "b"))
    assert a["iterations"] == a["env_steps"] == BUDGET
    assert a["game"]["frames"] == 4 * BUDGET
    assert a["game"]["cells_found"] == a["positions_found"] >= a["tree_size"] > 1
    other = run(run_cfg(planner, game, cell, extra + ["seed=1"]), tmp_path / "c")
    assert records.read_discoveries(tmp_path / "c").shape[0] >= 1
    assert other["config_hash"] != a["config_hash"]


def test_the_presets_run_the_references_explorer_on_atari_and_carrts_on_minigrid():
    """The explorer in the game's units (`${carrt.on_game:...}`): the reference's 100 steps
    repeating the last action with probability 0.95 (a mean of 20, explorers.py's
    RepeatedRandomExplorer at main.py's --repeat_action 20), drawn uniformly, on Atari; carrt's
    8 steps from the hand weights on minigrid, resolved to the literal values they had."""
    for planner in ("go_explore_ref_montezuma", "go_explore_ref_pitfall"):
        atari = resolved(cfg(f"planner={planner}"))["planner"]
        assert (atari["explore_steps"], atari["repeat_prob"], atari["weights"]) == (100, 0.95, None)
        grid = resolved(cfg(f"planner={planner}", env="dual_hallway"))["planner"]
        weights = resolved(cfg(env="dual_hallway"))["weights"]["per_action"]
        assert (grid["explore_steps"], grid["repeat_prob"]) == (8, 0.0)
        assert grid["weights"] == weights and len(weights) == 7
    ours = resolved(cfg("planner=go_explore", "weights=atari"))
    assert (ours["planner"]["explore_steps"], ours["planner"]["repeat_prob"]) == (100, 0.95)
    assert ours["planner"]["weights"] == ours["weights"]["per_action"]


def test_every_found_cell_is_the_cell_of_the_state_its_path_reaches():
    """The archive's cells are the game's: each found cell's path, played from the reset on a
    fresh game, ends in a state whose cell (the game's cell function, from a snapshot) is it;
    and the cell an exploration reads at each step (`current_cell`) is `cell(snapshot())`."""
    c = resolved(run_cfg("go_explore_ref_montezuma", "MontezumaRevenge", "montezuma", []))
    problem, result, _ = explore(c)
    assert result.extras["archive_cells"] == result.tree_size > 1
    fresh = make_problem(c["env"], c["cell"], 0).sim
    start = fresh.snapshot()
    for _, cell in result.discoveries:
        fresh.restore(start)
        for action in problem.path_of(cell):
            fresh.step(action)
        assert fresh.current_cell() == fresh.cell(fresh.snapshot()) == cell
    rng = np.random.default_rng(0)
    for _ in range(300):
        fresh.step(int(rng.integers(fresh.n_actions)))
        here = fresh.current_cell()
        assert here == fresh.cell(fresh.snapshot())


@pytest.mark.parametrize(
    ("overrides", "words"),
    [
        (
            ["planner=go_explore_ref_downscaled"],
            ["cell=montezuma", "go_explore_ref_downscaled", "frame", "cell=downscaled"],
        ),
        (
            ["planner=go_explore_ref_montezuma", "cell=downscaled"],
            ["cell=downscaled", "go_explore_ref_montezuma", "domain-knowledge", "cell=montezuma"],
        ),
        (
            ["planner=go_explore_ref_pitfall", "env.game=Pitfall", "cell=room"],
            ["cell=room", "Pitfall", "downscaled"],
        ),
        (["planner=go_explore"], ["go_explore", "weights", "18", "weights=atari"]),
    ],
    ids=lambda v: " ".join(v) if isinstance(v, list) else None,
)
def test_what_go_explore_cannot_take_on_atari_is_one_line(tmp_path, overrides, words):
    with pytest.raises(ValueError) as e:
        run(cfg(*overrides), tmp_path / "run")
    message = str(e.value)
    assert "\n" not in message and all(w in message for w in words), message
    assert not (tmp_path / "run").exists()


def test_a_montezuma_cells_neighbours_cross_the_pyramids_rooms():
    """The reference's get_neighbor (randselectors.py 168-195): one bin away in the room, and
    past the archive's range of bins the first bin of the next room of the pyramid, or off it
    (None: missing for good). The y byte counts upwards: a bin below the range is the room
    below."""
    parts = CellParts((0, 1, 2, 3, 4), PYRAMID_XY, y_up=True)
    xs, ys = (0, 18), (2, 9)
    cell = (0, 1, 2, 7, 5)  # level 0, room 1, a key, x bin 7, y bin 5
    assert parts.neighbour(cell, 1, 0, xs, ys) == (0, 1, 2, 8, 5)
    assert parts.neighbour(cell, 0, -1, xs, ys) == (0, 1, 2, 7, 4)
    assert parts.neighbour((0, 1, 2, 18, 5), 1, 0, xs, ys) == (0, 2, 2, 0, 5)
    assert parts.neighbour((0, 1, 2, 0, 5), -1, 0, xs, ys) == (0, 0, 2, 18, 5)
    assert parts.neighbour((0, 0, 2, 0, 5), -1, 0, xs, ys) is None  # left of room 0: no room
    assert parts.neighbour((0, 1, 2, 7, 2), 0, -1, xs, ys) == (0, 5, 2, 7, 9)  # room 5 below
    assert parts.neighbour((0, 1, 2, 7, 9), 0, 1, xs, ys) is None  # above the top row
    assert parts.level(cell) == 0 and parts.objects(cell) == 1
    assert parts.place(cell) == (0, 1, 7, 5) and parts.xy(cell) == (7, 5)
    game = AtariGame("ALE/Venture-v5", CellSpec("room", "room"))
    room = game.cell_parts
    assert room.objects(game.cell(game.snapshot())) == 0 and room.level((3, 4, 5)) == 0
    assert room.neighbour((3, 0, 5), -1, 0, (0, 9), (0, 9)) is None  # no layout of rooms
    assert AtariGame("ALE/Pitfall-v5", CellSpec("downscaled", "downscaled")).cell_parts is None


def test_an_atari_run_leaves_no_cycles():
    """As every planner's minigrid run (tests/test_collector.py): with the collector off before
    and after, a Go-Explore run on Atari leaves nothing that only a collection would free."""
    import gc

    import hydra

    from carrt.run import build_problem, game_planner_config

    c = resolved(run_cfg("go_explore_ref_montezuma", "MontezumaRevenge", "montezuma", []))
    planner = game_planner_config(OmegaConf.create(c["planner"]))
    explorer = hydra.utils.instantiate(planner, _convert_="all")
    problem = build_problem(c)
    gc.collect()  # what composing the config left
    gc.disable()
    try:
        result = explorer.explore(problem, np.random.default_rng(0), BUDGET)
        del result
        assert gc.collect() == 0
        assert problem.sim.steps == BUDGET
    finally:
        gc.enable()


def test_the_atari_weights_on_minigrid_are_one_line(tmp_path):
    with pytest.raises(ValueError) as e:
        run(cfg("planner=go_explore", "weights=atari", env="dual_hallway"), tmp_path / "run")
    message = str(e.value)
    assert "\n" not in message and all(w in message for w in ("18", "7", "weights=ours")), message
    assert not (tmp_path / "run").exists()
