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


def outcome(sweep_dir: Path) -> dict[str, tuple]:
    """Every complete run under a sweep: its config hash and its discoveries."""
    out = {}
    for path in sorted(sweep_dir.glob("*/*/" + records.RUN_JSON)):
        record = json.loads(path.read_text())  # never a partial file
        frame = records.read_discoveries(path.parent)
        key = f"{record['planner']}/{record['seed']}"
        out[key] = (record["config_hash"], [tuple(r) for r in frame.itertuples(index=False)])
    return out


GRID = ("planner=rrt,weighted_rrt,ca_rrt", "seed=0,1", "budget=400")


def test_basic_joblib_and_submitit_local_give_the_same_records(tmp_path):
    results = {}
    for launcher in ("basic", "local", "submitit_local"):
        d = tmp_path / launcher
        proc = subprocess.run(
            sweep(d, *GRID, launcher=launcher),
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert proc.returncode == 0, proc.stderr[-2000:]
        results[launcher] = outcome(d)
    assert len(results["basic"]) == 6
    assert results["basic"] == results["local"] == results["submitit_local"]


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
    grid = ("planner=rrt,weighted_rrt", "seed=range(6)", "budget=2000", "hydra.launcher.n_jobs=2")
    reference = tmp_path / "reference"
    subprocess.run(sweep(reference, *grid), cwd=ROOT, capture_output=True, timeout=300, check=True)

    target = tmp_path / "interrupted"
    proc = subprocess.Popen(
        sweep(target, *grid),
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group: the kill reaches the workers too
    )
    deadline = time.monotonic() + 120
    while len(list(target.glob("*/*/run.json"))) < 3 and time.monotonic() < deadline:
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
bc = OmegaConf.to_container(OmegaConf.load(sys.argv[2]))
bc["epochs"] = 3
path = t.ensure_checkpoint(load_demo("dual_hallway"), bc, Path(sys.argv[1]))
print("trained" if calls else "read", path.name)
"""


def test_concurrent_workers_train_a_checkpoint_once(tmp_path):
    models = tmp_path / "models"
    args = [sys.executable, "-c", CONCURRENT_TRAINING, str(models), str(ROOT / "conf/bc/cnn.yaml")]
    procs = [subprocess.Popen(args, stdout=subprocess.PIPE, text=True) for _ in range(3)]
    outs = [p.communicate(timeout=300)[0].split() for p in procs]
    assert all(p.returncode == 0 for p in procs)
    assert sorted(o[0] for o in outs) == ["read", "read", "trained"]
    assert len({o[1] for o in outs}) == 1
    assert [p.name for p in models.glob("*.pt")] == [outs[0][1]]
    assert not list(models.glob(".*.tmp"))
