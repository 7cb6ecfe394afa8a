"""The Hydra experiment runner: configs composed in-process, and the command line."""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import pandas as pd
import pytest
from hydra import compose, initialize_config_dir
from hydra.errors import ConfigCompositionException

from carrt import records
from carrt.planners import RRT, FixedPrior, Problem
from carrt.reach import instance_key
from carrt.run import build_problem, config_hash, planner_rng, run
from carrt.sim import Simulator

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
WEIGHTS = [0.15, 0.15, 0.4, 0.1, 0.05, 0.15, 0.0]


# cloned policies trained by these tests stay out of the project's outputs/
MODELS = tempfile.mkdtemp(prefix="carrt-test-models-")


def make_cfg(*overrides: str):
    """The config with `overrides`; weighted RRT unless a planner is named (the default planner
    is CA-RRT, whose own tests are in test_bc.py)."""
    base = ["budget=300", "progress=false", f"models_dir={MODELS}"]
    if not any(o.startswith("planner=") for o in overrides):
        base.append("planner=weighted_rrt")
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name="config", overrides=[*base, *overrides])


def cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "carrt.run", *args, f"models_dir={MODELS}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def check_run_dir(run_dir: Path, coverage: bool = True) -> dict:
    """A complete run dir: its record, its discoveries, its figure (a single run's; a sweep's
    are drawn on demand), nothing half-written."""
    record = json.loads((run_dir / records.RUN_JSON).read_text())
    missing = [k for k in records.REQUIRED_KEYS if k not in record]
    assert not missing, missing
    assert record["schema"] == records.SCHEMA
    assert records.read_record(run_dir) == record
    frame = pd.read_parquet(run_dir / records.DISCOVERIES)
    assert list(frame.columns) == ["iteration", "x", "y"]
    assert len(frame) == record["positions_found"]
    assert all(str(t) == "int64" for t in frame.dtypes)
    assert frame["iteration"].is_monotonic_increasing
    assert frame["iteration"].iloc[0] == 0
    assert frame["iteration"].max() <= record["iterations"] <= record["budget"]
    assert not frame.duplicated(["x", "y"]).any()
    assert record["positions_found"] <= record["reachable_total"]
    png = run_dir / records.COVERAGE
    assert png.exists() == coverage
    if coverage:
        assert png.read_bytes()[:8] == PNG_MAGIC
    leftovers = [
        p.name
        for p in run_dir.iterdir()
        if p.name.endswith(".tmp") or p.name.startswith(f".{records.RUN_JSON}")
    ]
    assert not leftovers, leftovers
    return record


# -- in process -----------------------------------------------------------------------------------


def test_run_writes_a_complete_run_dir(tmp_path):
    cfg = make_cfg("seed=4", "planner=rrt")
    run_dir = tmp_path / "run"
    record = run(cfg, run_dir)
    on_disk = check_run_dir(run_dir)
    assert on_disk == json.loads(json.dumps(record))
    assert sorted(p.name for p in run_dir.iterdir()) == sorted(
        [records.RUN_JSON, records.DISCOVERIES, records.COVERAGE]
    )
    assert record["planner"] == "rrt"
    assert record["env_id"] == "CARRT/DualHallway-v0"
    assert record["seed"] == 4 and record["budget"] == 300
    assert record["reachable_total"] == 213
    assert record["iterations"] == record["env_steps"] == 300
    assert record["positions_seeded"] == 1
    assert record["config_hash"] == config_hash(cfg)
    assert record["config"]["planner"]["name"] == "rrt"


def test_identical_configs_identical_runs_and_hashes(tmp_path):
    cfg = make_cfg("seed=2")
    a, b = run(cfg, tmp_path / "a"), run(make_cfg("seed=2"), tmp_path / "b")
    assert a["config_hash"] == b["config_hash"]
    frame_a, frame_b = (records.read_discoveries(tmp_path / d) for d in "ab")
    pd.testing.assert_frame_equal(frame_a, frame_b)
    for key in ("positions_found", "iterations", "env_steps", "tree_size", "saturated_at"):
        assert a[key] == b[key], key

    c = run(make_cfg("seed=3"), tmp_path / "c")
    assert c["config_hash"] != a["config_hash"]
    assert not records.read_discoveries(tmp_path / "c").equals(frame_a)
    # how a run reports itself does not change it
    assert config_hash(make_cfg("seed=2", "progress=true")) == a["config_hash"]
    # but anything that changes the run changes the hash
    assert config_hash(make_cfg("seed=2", "budget=301")) != a["config_hash"]
    assert config_hash(make_cfg("seed=2", "planner=rrt")) != a["config_hash"]
    assert config_hash(make_cfg("seed=2", "instance=7")) != a["config_hash"]


def test_instance_defaults_to_the_seed():
    cfg = make_cfg("seed=5")
    assert cfg.instance == 5
    problem = build_problem(cfg)
    assert problem.instance == 5
    sim = Simulator.make("CARRT/DualHallway-v0", 5)
    assert problem.start == sim.snapshot()


def test_instance_override_changes_the_map_not_the_planner_stream(tmp_path):
    cfg = make_cfg("seed=0", "instance=1000")
    record = run(cfg, tmp_path / "i1000")
    assert record["instance"] == 1000 and record["seed"] == 0
    frame = records.read_discoveries(tmp_path / "i1000")

    # the map is instance 1000's, not instance 0's
    map_1000, map_0 = build_problem(cfg), build_problem(make_cfg("seed=0"))
    assert instance_key(map_1000.sim.env) != instance_key(map_0.sim.env)
    sim = Simulator.make("CARRT/DualHallway-v0", 1000)
    assert map_1000.start == sim.snapshot()

    # the planner's stream is seed 0's: the same run as the API's on instance 1000 with
    # planner_rng(0), not the one with seed 1000
    problem = Problem.make("CARRT/DualHallway-v0", 1000)
    expected = RRT(prior=FixedPrior(WEIGHTS)).explore(problem, planner_rng(0), 300)
    assert [tuple(r) for r in frame.itertuples(index=False)] == expected.discoveries
    other = run(make_cfg("seed=1000"), tmp_path / "s1000")
    assert other["instance"] == 1000
    assert not records.read_discoveries(tmp_path / "s1000").equals(frame)


@pytest.mark.parametrize(
    "override, text",
    [
        ("budget=-5", "budget=-5"),
        ("budget=0", "budget=0"),
        ("seed=-1", "seed=-1"),
        ("instance=-2", "instance=-2"),
    ],
)
def test_invalid_values_are_refused_in_process(tmp_path, override, text):
    with pytest.raises(ValueError) as info:
        run(make_cfg(override), tmp_path / "run")
    assert text in str(info.value)
    assert not (tmp_path / "run" / records.RUN_JSON).exists()


def test_every_planner_config_runs(tmp_path):
    for name in sorted(p.stem for p in (CONF / "planner").glob("*.yaml")):
        # HS-RRT runs only on its demonstration's instance
        instance = ["instance=${demo.instance}"] if name == "hs_rrt" else []
        record = run(make_cfg(f"planner={name}", "seed=1", *instance), tmp_path / name)
        check_run_dir(tmp_path / name)
        assert record["planner"] == name


# -- the command line -----------------------------------------------------------------------------


def test_joblib_multirun_leaves_complete_run_dirs(tmp_path):
    sweep = tmp_path / "sweep"
    proc = cli(
        "-m",
        "planner=rrt,weighted_rrt",
        "seed=0,1,2",
        "budget=300",
        f"hydra.sweep.dir={sweep}",
        "hydra.launcher.n_jobs=2",
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    run_jsons = sorted(sweep.glob("**/" + records.RUN_JSON))
    assert len(run_jsons) == 6, run_jsons
    seen = set()
    for path in run_jsons:
        record = check_run_dir(path.parent, coverage=False)
        seen.add((record["planner"], record["seed"]))
        assert record["instance"] == record["seed"]
        assert record["iterations"] == 300
    hashes = {json.loads(p.read_text())["config_hash"] for p in run_jsons}
    assert len(hashes) == 6
    assert seen == set(itertools.product(["rrt", "weighted_rrt"], [0, 1, 2]))
    # a sweep leaves coverage.png to `python -m carrt.coverage` (coverage=auto)
    assert not list(sweep.glob("**/" + records.COVERAGE))
    summaries = [line for line in proc.stdout.splitlines() if " env steps, " in line]
    assert len(summaries) == 6, proc.stdout
    for path in run_jsons:
        assert any(line.endswith(f"-> {path.parent}") for line in summaries)
    assert "sweep " + str(sweep) + ": 6 jobs: 0 complete already, 6 ran, 0 failed" in proc.stdout


@pytest.mark.parametrize(
    "group, valid",
    [
        ("planner", "weighted_rrt"),
        ("env", "dual_hallway"),
        ("bc", "cnn_mirror"),
        ("smoothing", "laplace"),
        ("demo", "cascading_lock_door"),
    ],
)
def test_unknown_group_option_lists_the_valid_ones(tmp_path, group, valid):
    proc = cli(f"{group}=nope", f"hydra.run.dir={tmp_path / 'run'}")
    assert proc.returncode != 0
    assert "nope" in proc.stderr
    assert valid in proc.stderr
    assert not (tmp_path / "run" / records.RUN_JSON).exists()


@pytest.mark.parametrize(
    "override",
    [
        "budget=abc",
        "budget=1.5",
        "seed=0.5",
        "stop_at_saturation=maybe",
        "planner.rollouts=1.5",
        "bc.epochs=many",
        "demo.instance=x",
    ],
)
def test_a_value_of_the_wrong_type_is_refused_when_composing(override):
    with pytest.raises(ConfigCompositionException) as info:
        make_cfg(override, "planner=ca_rrt")
    assert override.split("=")[0] in str(info.value.__cause__ or info.value)


def test_an_unknown_key_of_a_group_is_refused_when_composing():
    with pytest.raises(ConfigCompositionException, match="rollout"):
        make_cfg("planner=ca_rrt", "planner.rollout=4")  # a typo of planner.rollouts


@pytest.mark.parametrize(
    "value, text",
    [("-5", "budget=-5"), ("0", "budget=0"), ("abc", "Value 'abc' of type 'str' could not")],
)
def test_invalid_budget_is_refused_on_the_command_line(tmp_path, value, text):
    run_dir = tmp_path / "run"
    proc = cli(f"budget={value}", f"hydra.run.dir={run_dir}")
    assert proc.returncode != 0
    assert text in proc.stderr
    assert not (run_dir / records.RUN_JSON).exists()
    assert not (run_dir / records.DISCOVERIES).exists()


def test_stock_minigrid_env_from_the_command_line(tmp_path):
    run_dir = tmp_path / "run"
    proc = cli(
        "env=minigrid",
        "env.id=MiniGrid-DoorKey-5x5-v0",
        "budget=200",
        "planner=weighted_rrt",
        f"hydra.run.dir={run_dir}",
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "coverage.png" in proc.stdout
    assert str(run_dir / records.COVERAGE) in proc.stdout
    assert "MiniGrid-DoorKey-5x5-v0" in proc.stdout
    record = check_run_dir(run_dir)
    assert record["env_id"] == "MiniGrid-DoorKey-5x5-v0"
    assert record["env"] == "minigrid"
    # the command line and the compose API make the same run, with the same hash
    cfg = make_cfg("env=minigrid", "env.id=MiniGrid-DoorKey-5x5-v0", "budget=200")
    assert record["config_hash"] == config_hash(cfg)
    same = run(cfg, tmp_path / "in_process")
    pd.testing.assert_frame_equal(
        records.read_discoveries(run_dir), records.read_discoveries(tmp_path / "in_process")
    )
    assert same["iterations"] == record["iterations"]


@pytest.mark.parametrize(
    "overrides, named",
    [
        (["env.id=MiniGrid-Nope-v0"], ["'MiniGrid-Nope-v0'", "CARRT/DualHallway-v0"]),
        (["env.id=MiniGrid-DoorKey-8x8"], ["did you mean MiniGrid-DoorKey-8x8-v0"]),
        (["env.id=CartPole-v1"], ["'CartPole-v1'", "MiniGridEnv"]),
        (
            ["env.id=MiniGrid-Empty-5x5-v0", "+env.kwargs.size=2"],
            ["'MiniGrid-Empty-5x5-v0' with kwargs {'size': 2}", "failed"],
        ),
        (
            ["env.id=MiniGrid-Empty-5x5-v0", "+env.kwargs.nope=2"],
            ["kwargs {'nope': 2}", "unexpected keyword argument 'nope'"],
        ),
    ],
)
def test_a_bad_env_is_one_line_naming_it(tmp_path, overrides, named):
    run_dir = tmp_path / "run"
    proc = cli("env=minigrid", *overrides, "budget=10", f"hydra.run.dir={run_dir}")
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr
    (line,) = [line for line in proc.stderr.splitlines() if line.strip()]
    assert line.startswith("carrt.run: error: ")
    assert all(text in line for text in named), line
    assert not (run_dir / records.RUN_JSON).exists()
