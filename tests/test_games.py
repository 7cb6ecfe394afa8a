"""The game contract (carrt.games) on both of its games: minigrid and Atari through the ALE."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from carrt import records
from carrt.analysis.runs import read_run
from carrt.games.atari import GAMES, AtariGame, Snapshot
from carrt.games.cells import KEY_BITS, CellSpec
from carrt.games.contract import Game
from carrt.games.minigrid import MinigridGame
from carrt.planners import Problem
from carrt.run import config_hash, explore, resolved, run

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
MONTEZUMA = "ALE/MontezumaRevenge-v5"


def cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(
            config_name="config",
            overrides=["env=atari", "budget=200", "progress=false", *overrides],
        )


def cell(kind: str) -> CellSpec:
    return CellSpec(kind, kind)


@pytest.fixture(scope="module")
def montezuma() -> AtariGame:
    return AtariGame(MONTEZUMA, cell("montezuma"))


def test_both_games_answer_the_contract(montezuma):
    problem = Problem.make("CARRT/DualHallway-v0", 0)
    assert isinstance(problem.sim, MinigridGame)
    for game in (problem.sim, montezuma):
        assert isinstance(game, Game)
        state = game.snapshot()
        assert state[:2] == (state[0], state[1]) and 0 <= state[0] < game.width
        assert 0 <= state[1] < game.height
    assert problem.sim.n_actions == 7 and montezuma.n_actions == 18
    assert problem.sim.cell(problem.start) == problem.start[:2]
    assert montezuma.ground_truth() is None and problem.sim.ground_truth() == problem.reachable


def test_an_atari_restore_is_exact(montezuma):
    start = montezuma.reset()
    actions = np.random.default_rng(0).integers(18, size=300)

    def trace() -> list:
        montezuma.restore(start)
        out = []
        for a in actions:
            terminal = montezuma.step(int(a))
            s = montezuma.snapshot()
            out.append((s[0], s[1], s[3], s[4], terminal, montezuma.ale.getRAM().tobytes()))
        return out

    first = trace()
    assert len({row[:2] for row in first}) > 5  # it moved
    assert trace() == first


def test_a_step_is_gymnasiums_v5_step(montezuma):
    """A path played here and through gymnasium's ALE/MontezumaRevenge-v5 (frameskip 4, sticky
    actions off, the full action space) passes through the same RAM and rewards."""
    import ale_py

    gym.register_envs(ale_py)
    env = gym.make(MONTEZUMA, repeat_action_probability=0.0, full_action_space=True)
    env.reset(seed=0)
    montezuma.reset()
    for a in np.random.default_rng(1).integers(18, size=200):
        _, reward, terminated, truncated, _ = env.step(int(a))
        before = montezuma.snapshot()[4]
        montezuma.step(int(a))
        after = montezuma.snapshot()
        assert np.array_equal(env.unwrapped.ale.getRAM(), montezuma.ale.getRAM())
        assert after[4] - before == reward
        if terminated or truncated:
            break
    env.close()


def test_the_montezuma_cell_reads_gos_ram_fields(montezuma):
    start = montezuma.reset()
    ram = montezuma.ale.getRAM()
    assert start[3] == (ram[57], ram[3], ram[65] & KEY_BITS, ram[42] // 8, ram[43] // 16)
    assert start[3][:3] == (0, 1, 0)  # level 0, room 1 (Go-Explore's start room), no key


def test_the_downscaled_cell_is_11_by_8_in_8_levels():
    game = AtariGame("ALE/Pitfall-v5", cell("downscaled"))
    frame = np.frombuffer(game.snapshot()[3], dtype=np.uint8)
    assert frame.size == 88 and frame.max() <= 8 and len(set(frame.tolist())) > 1


@pytest.mark.parametrize(
    ("env_id", "kind", "words"),
    [
        ("ALE/Pitfall-v5", "room", ["cell=room", "Pitfall", "downscaled"]),
        ("ALE/Venture-v5", "montezuma", ["cell=montezuma", "Venture", "room, downscaled"]),
    ],
)
def test_a_cell_the_game_cannot_give_is_refused(env_id, kind, words):
    with pytest.raises(ValueError) as e:
        AtariGame(env_id, cell(kind))
    assert all(w in str(e.value) for w in words), str(e.value)


def test_states_are_kept_once_per_key(montezuma):
    """What the tree keeps (carrt/games/atari.py: memory): states equal on their RAM key are
    one node, whatever their emulator states."""
    start = montezuma.reset()
    montezuma.step(0)  # NOOP: the player stays where it stood
    later = montezuma.snapshot()
    assert later[7] is not start[7] and later == start and hash(later) == hash(start)
    assert isinstance(later, Snapshot) and later != (*start[:2], None)


def test_venture_s_opening_is_told_apart_by_its_frame_and_ends_where_its_spec_says():
    """Venture ignores the joystick for its first `intro_frames` frames (GameSpec): states there
    are told apart by their frame number, so that a one-action expansion gets past the opening;
    after it the key is the RAM fields' again, and the player moves."""
    game = AtariGame("ALE/Venture-v5", cell("room"))
    intro = GAMES["Venture"].intro_frames // game.frameskip
    right = game.action_names.index("RIGHT")
    start = game.reset()
    states = [start]
    for _ in range(intro + 2):
        game.step(right)
        states.append(game.snapshot())
    frozen, moved = states[: intro + 1], states[intro + 1 :]
    assert {s[:2] for s in frozen} == {start[:2]}  # the opening: the player stands still
    assert len(set(frozen)) == len(frozen)  # yet each is a state of its own
    assert moved[0][:2] != start[:2]  # then the player moves
    assert moved[0][2][-1] == moved[1][2][-1] == GAMES["Venture"].intro_frames


def test_the_weights_files_equalities_hold(montezuma):
    """conf/weights/atari.yaml: from the start, each diagonal moves as its horizontal part,
    UPFIRE as FIRE, DOWNFIRE as DOWN, each diagonal jump as its sideways jump."""
    names = montezuma.action_names
    start = montezuma.reset()

    def path(name: str) -> list:
        montezuma.restore(start)
        out = []
        for _ in range(6):
            montezuma.step(names.index(name))
            out.append(montezuma.snapshot()[:2])
        return out

    same = {
        "UPRIGHT": "RIGHT",
        "DOWNRIGHT": "RIGHT",
        "UPLEFT": "LEFT",
        "DOWNLEFT": "LEFT",
        "UPFIRE": "FIRE",
        "DOWNFIRE": "DOWN",
        "UPRIGHTFIRE": "RIGHTFIRE",
        "DOWNRIGHTFIRE": "RIGHTFIRE",
        "UPLEFTFIRE": "LEFTFIRE",
        "DOWNLEFTFIRE": "LEFTFIRE",
    }
    for a, b in same.items():
        assert path(a) == path(b), (a, b)
    assert path("RIGHT") != path("LEFT") != path("FIRE")


@pytest.mark.parametrize("planner", ["rrt", "weighted_rrt"])
def test_an_atari_run_is_recorded_and_read(tmp_path, planner):
    overrides = [f"planner={planner}"] + (["weights=atari"] if planner == "weighted_rrt" else [])
    record = run(cfg(*overrides), tmp_path)
    game = record["game"]
    assert record["reachable_total"] is None and record["saturated_at"] is None
    assert record["iterations"] == 200 and game["frames"] == 4 * record["env_steps"]
    assert game["cells_found"] == record["positions_found"] > 1
    assert game["rooms_found"] == len(game["rooms"]) >= 1 and game["rooms"][0][0] == [0, 1]
    assert game["lives_lost"] >= 0 and game["best_score"] >= 0
    assert (tmp_path / records.COVERAGE).exists()
    got = read_run(tmp_path)  # the analysis reads it as it reads a minigrid run
    assert len(got.found_at) == record["positions_found"] and got.saturation == float("inf")
    again = run(cfg(*overrides), tmp_path / "again")
    assert again["game"] == game
    assert records.read_discoveries(tmp_path).equals(records.read_discoveries(tmp_path / "again"))


def test_games_other_than_montezuma_run(tmp_path):
    for game, kind in (("Venture", "room"), ("PrivateEye", "room"), ("Freeway", "downscaled")):
        _, result, _ = explore(cfg("planner=rrt", f"env.game={game}", f"cell={kind}"))
        assert result.iterations == 200 and result.positions_found >= 1, game
        # the tree grows past its start: a game's opening is no wall (Venture's, below)
        assert result.tree_size > 1, game
    assert set(GAMES) == {"MontezumaRevenge", "Pitfall", "Venture", "PrivateEye", "Freeway"}


@pytest.mark.parametrize(
    ("overrides", "words"),
    [
        (["env.game=Montezuma"], ["env.id='ALE/Montezuma-v5'", "MontezumaRevenge", "Freeway"]),
        (
            ["env.repeat_action_probability=0.25"],
            ["repeat_action_probability=0.25", "rrt", "last action", "0.0"],
        ),
        (["planner=oracle"], ["oracle", "ground truth", "minigrid"]),
        (["planner=frontier", "planner.hold=null"], ["frontier", "planner.hold", "frontier.yaml"]),
        (
            ["planner=ca_frontier", "demo=montezuma", "bc=cnn_atari", "weights=atari"]
            + ["env.game=Venture", "cell=room"],
            ["Venture", "first-person view", "MontezumaRevenge"],
        ),
        (["env.game=Pitfall", "cell=room"], ["cell=room", "Pitfall", "downscaled"]),
        (["env.id=ALE/Breakout-v5", "cell=downscaled"], ["rrt", "position", "MontezumaRevenge"]),
    ],
)
def test_bad_atari_input_is_one_line_and_writes_nothing(tmp_path, overrides, words):
    if not any(o.startswith("planner=") for o in overrides):
        overrides = ["planner=rrt", *overrides]
    with pytest.raises(ValueError) as e:
        run(cfg(*overrides), tmp_path / "run")
    message = str(e.value)
    assert "\n" not in message and all(w in message for w in words), message
    assert not (tmp_path / "run").exists()


def test_the_command_line_says_it_in_one_line(tmp_path):
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "carrt.run",
            "env=atari",
            "env.game=Zork",
            "planner=rrt",
            f"hydra.run.dir={tmp_path / 'run'}",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
    assert "Zork" in out.stderr and "MontezumaRevenge" in out.stderr
    assert not (tmp_path / "run" / records.RUN_JSON).exists()
    assert not (tmp_path / "run" / records.DISCOVERIES).exists()


def test_minigrid_configs_keep_their_hash():
    """A minigrid config carries no cell (carrt.run hashes it as before cells existed)."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        c = compose(config_name="config", overrides=["env=dual_hallway", "planner=rrt"])
    assert c.cell is None
    before_cells = {k: v for k, v in resolved(c).items() if k != "cell"}
    assert config_hash(c) == config_hash(before_cells)


def readme_commands() -> list[list[str]]:
    text = (ROOT / "README.md").read_text()
    section = text.split("## Real games", 1)[1].split("\n## ", 1)[0]
    block = section.split("```", 2)[1]
    return [
        line.split()[3:] for line in block.splitlines() if line.startswith("python -m carrt.run ")
    ]


@pytest.mark.parametrize("command", readme_commands(), ids=" ".join)
def test_the_readmes_real_games_commands_run(tmp_path, command):
    """Each command of the README's "Real games", as written but for a smaller budget."""
    overrides = [o for o in command if not o.startswith("budget=")] + ["budget=40"]
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        c = compose(config_name="config", overrides=[*overrides, "progress=false"])
    record = run(c, tmp_path)
    assert record["iterations"] == 40 and record["game"]["cells_found"] >= 1


def test_the_bench_section_prints_every_contender(capsys):
    from carrt.bench import bench_atari

    bench_atari(iterations=30, rounds=1)
    out = capsys.readouterr().out
    names = ("ALE floor", "AtariGame restore + step + snapshot", "rrt", "weighted_rrt")
    for name in (*names, "go_explore", "go_explore_ref_montezuma", "frontier"):
        assert f"  {name}" in out
    assert out.count("x ALE's floor") == 8


@pytest.mark.parametrize(
    "overrides",
    [
        ["planner=weighted_rrt", "weights=atari"],
        ["planner=rrt", "env.game=Venture", "cell=room"],
        ["planner=rrt", "env.game=Pitfall", "cell=downscaled"],
    ],
    ids=" ".join,
)
def test_every_found_cell_replays_through_gymnasium(tmp_path, capsys, overrides):
    """python -m carrt.replay RUN_DIR --cell all: each found cell's path, played with
    gymnasium's env.step from the reset, ends in that cell."""
    from carrt.replay import main as replay

    record = run(cfg(*overrides), tmp_path)
    assert replay([str(tmp_path), "--cell", "all"]) == 0
    assert f"{record['positions_found']} cells: each reached" in capsys.readouterr().out
    one = records.read_discoveries(tmp_path)["cell"].iloc[-1]
    gif = tmp_path / "cell.gif"
    assert replay([str(tmp_path), "--cell", one, "--gif", str(gif)]) == 0
    assert gif.read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    assert replay([str(tmp_path), "--cell", "nowhere"]) == 2
    assert "nowhere" in capsys.readouterr().err


def test_a_dir_of_runs_replays_every_found_cell(tmp_path, capsys):
    """python -m carrt.replay SWEEP_DIR --cell all: every game run under the dir, each found
    cell's path through gymnasium, and the share reached; a path that does not reach its cell
    is named, and fails the replay."""
    import pyarrow.parquet as pq

    from carrt.replay import main as replay

    sweep = tmp_path / "sweep"
    runs = [
        run(cfg("planner=rrt"), sweep / "montezuma" / "rrt"),
        run(cfg("planner=go_explore_ref_montezuma", "budget=600"), sweep / "montezuma" / "ge"),
        run(cfg("planner=rrt", "env.game=Venture", "cell=room"), sweep / "venture" / "rrt"),
    ]
    total = sum(r["positions_found"] for r in runs)
    assert replay([str(sweep), "--cell", "all"]) == 0
    assert f"3 game runs under {sweep}: {total} of {total} found cells (100.0%)" in (
        capsys.readouterr().out
    )
    # one cell's path emptied: the start is not that cell, and the replay says which
    found = sweep / "montezuma" / "rrt" / records.DISCOVERIES
    table = pq.read_table(found).to_pandas()
    last = len(table) - 1
    paths = [list(p) for p in table["path"]]
    paths[last] = []
    records.write_cells(found, list(zip(table["iteration"], table["cell"], strict=True)), paths)
    assert replay([str(sweep), "--cell", "all"]) == 1
    captured = capsys.readouterr()
    assert f"FAILED {sweep / 'montezuma' / 'rrt'}: cell {table.at[last, 'cell']}" in captured.err
    assert f"{total - 1} of {total} found cells" in captured.out
    assert replay([str(sweep), "--cell", table.at[0, "cell"]]) == 2
    assert "a dir of runs replays with --cell all" in capsys.readouterr().err


def test_the_aggregate_reads_a_games_runs_apart(tmp_path):
    """A run without ground truth goes to the game tables (tests/test_atari_analysis.py), not
    to the minigrid ones."""
    from carrt.analysis.tables import aggregate

    record = run(cfg("planner=rrt"), tmp_path / "run")
    agg = aggregate([tmp_path])
    assert agg.runs.empty and agg.curves.empty and len(agg.game_runs) == 1
    got = agg.game_runs.iloc[0]
    assert got["cells_at_budget"] == record["game"]["cells_found"] == got["cells_found"]
    assert got["frames"] == got["frame_budget"] == record["game"]["frames"] == 800


def test_the_first_person_view_is_a_window_around_the_player(montezuma):
    """Montezuma's view follows the player, found from RAM: its face pixels (red 228, as
    Go-Explore finds the player) lie in the window's middle wherever it goes."""
    from carrt.games.contract import NoView

    start = montezuma.reset()
    rng = np.random.default_rng(3)
    seen = 0
    for i in range(300):
        if montezuma.step(int(rng.integers(18))):
            montezuma.restore(start)
            continue
        view = montezuma.first_person_view()
        assert view.shape == (56, 56, 3) and view.dtype == np.uint8
        face = np.argwhere(montezuma.frame()[:, :, 0] == 228)
        if i % 20 == 0 and len(face):
            rows, cols = np.nonzero(view[:, :, 0] == 228)
            assert len(rows) and 8 <= rows.mean() <= 48 and 8 <= cols.mean() <= 48
            seen += 1
        montezuma.snapshot()
    assert seen >= 5
    with pytest.raises(NoView):
        AtariGame("ALE/Pitfall-v5", cell("downscaled")).first_person_view()
