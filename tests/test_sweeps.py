"""Sweeps that survive: launchers agree, a failing job is isolated, a killed sweep resumes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import pytest
from omegaconf import OmegaConf

from carrt import records

ROOT = Path(__file__).resolve().parents[1]
MODELS = tempfile.mkdtemp(prefix="carrt-test-models-")


def sweep(sweep_dir: Path, *overrides: str, launcher: str | None = None, **popen):
    args = [
        sys.executable,
        "-m",
        "carrt.run",
        "-m",
        *overrides,
        f"hydra.sweep.dir={sweep_dir}",
        "hydra.sweep.subdir=${planner.name}/${seed}",
        f"models_dir={MODELS}",
    ]
    if launcher:
        args.append(f"hydra/launcher={launcher}")
    return args


# what depends on the process and the moment a run ran in, not on its config: times, memory,
# and which views the policy's cache of the process had met before the run
MEASURED = ("wall_s", "peak_rss_mb")
PROCESS_EXTRAS = ("bc_view_cache_misses", "bc_view_cache_shared_hits")


def outcome(sweep_dir: Path) -> dict[str, tuple]:
    """Every complete run under a sweep: its record (measured times aside), its discoveries and
    the config its .hydra/ says made it."""
    out = {}
    for path in sorted(sweep_dir.glob("*/*/" + records.RUN_JSON)):
        record = json.loads(path.read_text())  # never a partial file
        record = {k: v for k, v in record.items() if k not in MEASURED}
        record["extras"] = {
            k: v
            for k, v in record["extras"].items()
            if not k.endswith("_s") and k not in PROCESS_EXTRAS
        }
        frame = records.read_discoveries(path.parent)
        saved = OmegaConf.to_container(OmegaConf.load(path.parent / ".hydra" / "config.yaml"))
        key = f"{record['planner']}/{record['seed']}"
        out[key] = (record, [tuple(r) for r in frame.itertuples(index=False)], saved)
    return out


GRID = ("planner=rrt,weighted_rrt,ca_rrt", "seed=0,1", "budget=400")


LAUNCHERS = {
    "basic": ["hydra/launcher=basic"],
    "joblib": ["hydra/launcher=joblib", "hydra.launcher.n_jobs=2"],
    "submitit_local": ["hydra/launcher=submitit_local"],
    "local": [],  # carrt's, the default
    "local, one worker": ["hydra.launcher.n_jobs=1"],
    "slurm, packed on local processes": [
        "hydra/launcher=slurm",
        "hydra.launcher.cluster=local",
        "hydra.launcher.runs_per_task=4",
    ],
}


def test_every_launcher_gives_the_same_records(tmp_path):
    results = {}
    for name, args in LAUNCHERS.items():
        d = tmp_path / name.replace(" ", "_").replace(",", "")
        proc = subprocess.run(
            sweep(d, *GRID, *args), cwd=ROOT, capture_output=True, text=True, timeout=300
        )
        assert proc.returncode == 0, (name, proc.stderr[-2000:])
        results[name] = outcome(d)
    reference = results.pop("basic")
    assert len(reference) == 6
    # carrt's default launcher is on joblib's workers, and the saved Hydra config says so
    saved = OmegaConf.load(next((tmp_path / "local").glob("*/*/.hydra/hydra.yaml")))
    assert saved.hydra.launcher._target_ == "hydra_plugins.carrt_sweeps.launcher.JoblibLauncher"
    for name, result in results.items():
        assert result == reference, name


def test_a_failing_job_does_not_stop_the_others(tmp_path):
    # hs_rrt on instance 0 is refused (its demonstration is of instance 1,000,000)
    proc = subprocess.run(
        sweep(tmp_path, "planner=rrt,hs_rrt,weighted_rrt", "seed=0", "instance=0", "budget=300"),
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 1
    assert "1 job(s) failed" in proc.stderr and "planner=hs_rrt" in proc.stderr
    failed = tmp_path / "hs_rrt" / "0" / "failed.json"
    assert str(failed) in proc.stderr
    info = json.loads(failed.read_text())
    assert "HS-RRT" in info["error"] and any("Traceback" in line for line in info["traceback"])
    assert set(outcome(tmp_path)) == {"rrt/0", "weighted_rrt/0"}


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_a_killed_sweep_resumes_to_the_uninterrupted_result(tmp_path, sig):
    # runs long enough (rrt never saturates DualHallway within 20,000) that the kill, sent once
    # two are complete, lands with most of the sweep still to run however loaded the machine
    grid = ("planner=rrt,weighted_rrt", "seed=range(6)", "budget=20000", "hydra.launcher.n_jobs=2")
    reference = tmp_path / "reference"
    subprocess.run(sweep(reference, *grid), cwd=ROOT, capture_output=True, timeout=300, check=True)

    target = tmp_path / "interrupted"
    proc = subprocess.Popen(
        sweep(target, *grid),
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group: the kill reaches the workers too
        # Ctrl-C as a terminal sends it, even where this test runs in the background (a shell
        # starts background jobs with SIGINT ignored, and Python then never raises on it)
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 120
    while len(list(target.glob("*/*/run.json"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(proc.pid, sig)
    proc.wait(timeout=60)
    done_before = set(outcome(target))
    assert 0 < len(done_before) < 12, "the kill came too late to interrupt anything"

    resumed = subprocess.run(
        sweep(target, *grid), cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    # the runs that were complete were not run again; the rest were
    n = len(done_before)
    assert f"12 jobs, {n} complete already (not run again), {12 - n} to run" in resumed.stdout
    assert f"12 jobs: {n} complete already, {12 - n} ran, 0 failed" in resumed.stdout
    assert outcome(target) == outcome(reference)
    assert not list(target.glob("**/.*.tmp"))
    frames = [pd.read_parquet(p) for p in target.glob("*/*/" + records.DISCOVERIES)]
    assert len(frames) == 12


CONCURRENT_TRAINING = """
import importlib
import sys
from pathlib import Path
from carrt.demos import load_demo
from omegaconf import OmegaConf

t = importlib.import_module("carrt.bc.train")  # the module (carrt.bc.train is also a function)
calls = []
real = t.train
t.train = lambda demo, bc: calls.append(1) or real(demo, bc)
from hydra import compose, initialize_config_dir

with initialize_config_dir(config_dir=sys.argv[2], version_base="1.3"):
    bc = OmegaConf.to_container(compose(config_name="config", overrides=["bc=cnn"]).bc)
bc["epochs"] = 3
path = t.ensure_checkpoint(load_demo("dual_hallway"), bc, Path(sys.argv[1]))
print("trained" if calls else "read", path.name)
"""


def test_concurrent_workers_train_a_checkpoint_once(tmp_path):
    models = tmp_path / "models"
    args = [sys.executable, "-c", CONCURRENT_TRAINING, str(models), str(ROOT / "conf")]
    procs = [subprocess.Popen(args, stdout=subprocess.PIPE, text=True) for _ in range(3)]
    outs = [p.communicate(timeout=300)[0].split() for p in procs]
    assert all(p.returncode == 0 for p in procs)
    assert sorted(o[0] for o in outs) == ["read", "read", "trained"]
    assert len({o[1] for o in outs}) == 1
    assert [p.name for p in models.glob("*.pt")] == [outs[0][1]]
    assert not list(models.glob(".*.tmp"))


def test_the_headline_command_with_the_flag_between_the_overrides(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "carrt.run", "planner=ca_rrt", "env=sideways", "-m"]
        + ["seed=range(2)", "budget=300", f"hydra.sweep.dir={tmp_path}", f"models_dir={MODELS}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    runs = sorted(tmp_path.glob("**/" + records.RUN_JSON))
    assert [json.loads(p.read_text())["seed"] for p in runs] == [0, 1]
    assert all(json.loads(p.read_text())["env"] == "sideways" for p in runs)
    assert "2 jobs: 0 complete already, 2 ran, 0 failed" in proc.stdout


@pytest.mark.parametrize(
    "args, shown",
    [
        (["planner=rrt", "--cfg", "job", "budget=7"], "budget: 7"),
        (["planner=rrt", "budget=7", "-c", "job", "--resolve"], "name: rrt"),
        (["budget=7", "--info", "config"], "budget: 7"),
        (["planner=rrt", "--info"], "Config search path"),
    ],
)
def test_hydra_flags_anywhere_among_the_overrides(tmp_path, args, shown):
    proc = subprocess.run(
        [sys.executable, "-m", "carrt.run", *args, f"hydra.run.dir={tmp_path / 'run'}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert shown in proc.stdout
    assert not (tmp_path / "run" / records.RUN_JSON).exists()


def test_a_changed_config_is_never_skipped_and_nothing_is_overwritten(tmp_path):
    grid = ("planner=rrt", "seed=0,1", "budget=200")
    first = subprocess.run(sweep(tmp_path, *grid), cwd=ROOT, capture_output=True, timeout=300)
    assert first.returncode == 0
    before = {p: p.read_bytes() for p in tmp_path.glob("**/" + records.RUN_JSON)}
    changed = subprocess.run(
        sweep(tmp_path, "planner=rrt", "seed=0,1", "budget=201"),
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert changed.returncode == 1
    assert "2 jobs, 0 complete already (not run again), 0 to run" in changed.stdout
    assert changed.stderr.count("another config") >= 2 and "2 job(s) failed" in changed.stderr
    assert {p: p.read_bytes() for p in tmp_path.glob("**/" + records.RUN_JSON)} == before
    assert not list(tmp_path.glob("**/failed.json"))


def test_coverage_is_drawn_on_demand_for_a_sweeps_run(tmp_path):
    proc = subprocess.run(
        sweep(tmp_path, "planner=weighted_rrt", "seed=3", "budget=300"),
        cwd=ROOT,
        capture_output=True,
        timeout=300,
    )
    assert proc.returncode == 0
    (run_dir,) = [p.parent for p in tmp_path.glob("**/" + records.RUN_JSON)]
    assert not (run_dir / records.COVERAGE).exists()
    drawn = subprocess.run(
        [sys.executable, "-m", "carrt.coverage", str(run_dir), str(tmp_path / "nothing")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert drawn.returncode == 1 and "nothing" in drawn.stderr
    assert drawn.stdout.strip() == str(run_dir / records.COVERAGE)
    assert (run_dir / records.COVERAGE).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "args, named",
    [
        (["hydra.launcher.n_jobs=0"], "hydra.launcher.n_jobs=0"),
        (["hydra/launcher=slurm", "hydra.launcher.runs_per_task=0"], "runs_per_task=0"),
        (["hydra/launcher=slurm", "hydra.launcher.cluster=moon"], "cluster='moon'"),
    ],
)
def test_a_bad_launcher_setting_is_one_line_and_runs_nothing(tmp_path, args, named):
    proc = subprocess.run(
        sweep(tmp_path, "planner=rrt", "seed=0,1", "budget=50", *args),
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert named in proc.stderr and "Traceback" not in proc.stderr
    assert not list(tmp_path.glob("**/" + records.RUN_JSON))


KILLER = '''
import os
import signal
from pathlib import Path

from carrt.planners import RRT


class Killer(RRT):
    """Weighted RRT whose process dies on the seeds in $CARRT_TEST_KILL: once for each (a marker
    file remembers), or every time when $CARRT_TEST_KILL_ALWAYS is set."""

    def explore(self, problem, rng, budget, stop_at_saturation=True, progress=None, **saves):
        seeds = {int(s) for s in os.environ["CARRT_TEST_KILL"].split(",")}
        marker = Path(os.environ["CARRT_TEST_MARKERS"]) / str(problem.instance)
        again = os.environ.get("CARRT_TEST_KILL_ALWAYS") or not marker.exists()
        if problem.instance in seeds and again:
            marker.touch()
            os.kill(os.getpid(), signal.SIGKILL)
        return super().explore(problem, rng, budget, stop_at_saturation, progress, **saves)
'''


@pytest.mark.parametrize("always", [False, True])
def test_a_dead_worker_fails_only_its_job(tmp_path, always):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "carrt_test_killer.py").write_text(KILLER)
    (tmp_path / "markers").mkdir()
    env = {
        **os.environ,
        "PYTHONPATH": str(tmp_path / "lib"),
        "CARRT_TEST_KILL": "2",
        "CARRT_TEST_MARKERS": str(tmp_path / "markers"),
    }
    if always:
        env["CARRT_TEST_KILL_ALWAYS"] = "1"
    args = ("planner=weighted_rrt", "planner._target_=carrt_test_killer.Killer")
    # 24 jobs go out 3 to a batch (carrt.launch): the job that dies shares its batch with others
    proc = subprocess.run(
        sweep(tmp_path / "sweep", *args, "seed=range(24)", "budget=300", "hydra.launcher.n_jobs=2"),
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    done = sorted(int(p.parent.name) for p in (tmp_path / "sweep").glob("*/*/" + records.RUN_JSON))
    if always:
        assert proc.returncode == 1
        assert "24 jobs: 0 complete already, 23 ran, 1 failed" in proc.stdout, proc.stdout
        assert "seed=2" in proc.stderr and "died running it" in proc.stderr
        assert proc.stderr.count("FAILED") == 2  # as it happened, and in the list at the end
        assert done == [s for s in range(24) if s != 2]
    else:
        assert proc.returncode == 0, proc.stderr[-2000:]
        assert "24 jobs: 0 complete already, 24 ran, 0 failed" in proc.stdout
        assert done == list(range(24))


def test_a_failure_of_an_earlier_sweep_is_not_this_ones(tmp_path):
    old = tmp_path / "old" / "1"
    old.mkdir(parents=True)
    (old / "failed.json").write_text(json.dumps({"overrides": ["old=1"], "error": "old"}))
    proc = subprocess.run(
        sweep(tmp_path, "planner=rrt", "seed=0", "budget=50"),
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "old=1" not in proc.stderr
