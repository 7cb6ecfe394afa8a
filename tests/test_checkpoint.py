"""Long runs survive interruption (carrt.checkpoint): a run stopped mid-way and run again resumes
from its last save, to the record an uninterrupted run gives; SIGTERM, SIGINT and SIGUSR2 each
save and stop it; SIGKILL loses only what came after the last save; a save of another config is
not resumed."""

from __future__ import annotations

import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from carrt import checkpoint, records
from carrt import run as carrt_run
from carrt.planners import rrt

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
# what depends on the process and the moment, not on the config (tests/test_sweeps.py): times,
# memory, and the views the policy's cache of the process had met before the run
MEASURED = ("wall_s", "peak_rss_mb")
PROCESS_EXTRAS = ("bc_view_cache_misses", "bc_view_cache_shared_hits")


def config(*overrides: str) -> dict:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return carrt_run.resolved(compose("config", overrides=list(overrides)))


def comparable(record: dict) -> dict:
    record = {k: v for k, v in record.items() if k not in MEASURED}
    record["extras"] = {
        k: v
        for k, v in record["extras"].items()
        if not k.endswith("_s") and k not in PROCESS_EXTRAS
    }
    return record


def outcome(run_dir: Path) -> tuple[dict, list]:
    record = json.loads((run_dir / records.RUN_JSON).read_text())
    rows = records.read_discoveries(run_dir)
    plain = [tuple(getattr(v, "tolist", lambda v=v: v)() for v in r) for r in rows.itertuples()]
    return comparable(record), plain


def stop_after_saves(monkeypatch, n: int, signum: int = signal.SIGTERM) -> list[int]:
    """Make the run's `n`th save end it, as a signal arriving before it would; the iterations
    saved at."""
    saved_at: list[int] = []
    save = checkpoint.Checkpoint.save

    def counted(self, iteration, search, externals):
        saved_at.append(iteration)
        if len(saved_at) == n:
            self.requested = signum
        return save(self, iteration, search, externals)

    monkeypatch.setattr(checkpoint.Checkpoint, "save", counted)
    return saved_at


# (overrides, budget): each planner family whose loop resumes, on both games; blocks of the RRT
# loop made small so that a short run has several boundaries to stop at (its draws are the same
# numbers in blocks of any size)
CASES = {
    "rrt minigrid": ("planner=rrt", "env=dual_hallway", "stop_at_saturation=false"),
    "ca_rrt minigrid": ("planner=ca_rrt", "env=dual_hallway", "stop_at_saturation=false"),
    "rrt atari": ("env=atari", "planner=rrt"),
    "weighted_rrt atari downscaled": ("env=atari", "planner=weighted_rrt", "weights=atari"),
    "ca_rrt atari": (
        "env=atari",
        "planner=ca_rrt",
        "demo=montezuma",
        "bc=cnn_atari",
        "weights=atari",
    ),
    "go_explore atari": ("env=atari", "planner=go_explore", "weights=atari"),
    # the archive's views and the rollouts' finds are in the save, with the cloned prior's tables
    "ca_go_explore atari": (
        "env=atari",
        "planner=ca_go_explore",
        "demo=montezuma",
        "bc=cnn_atari",
        "weights=atari",
    ),
    # Frontier saves between two pairs: its nodes, heaps and trace
    "frontier atari": ("env=atari", "planner=frontier"),
    "ca_frontier atari": (
        "env=atari",
        "planner=ca_frontier",
        "demo=montezuma",
        "bc=cnn_atari",
        "weights=atari",
    ),
    "go_explore_ref_montezuma atari": (
        "env=atari",
        "planner=go_explore_ref_montezuma",
        "planner.batch=5",
    ),
}
BUDGETS = {"rrt minigrid": 6000, "ca_rrt minigrid": 6000}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_run_stopped_and_run_again_gives_the_uninterrupted_record(case, tmp_path, monkeypatch):
    monkeypatch.setattr(rrt, "BLOCK", 256)
    overrides = [*CASES[case], f"budget={BUDGETS.get(case, 1500)}", "checkpoint_every_s=0"]
    if case == "weighted_rrt atari downscaled":
        overrides.append("cell=downscaled")
    cfg = config(*overrides)
    carrt_run.run(cfg, tmp_path / "whole")
    assert not (tmp_path / "whole" / checkpoint.FILE).exists()  # removed once complete

    saved_at = stop_after_saves(monkeypatch, 2)
    with pytest.raises(checkpoint.Interrupted) as stop:
        carrt_run.run(cfg, tmp_path / "parts")
    assert stop.value.signum == signal.SIGTERM and stop.value.iteration == saved_at[-1] > 0
    assert (tmp_path / "parts" / checkpoint.FILE).exists()
    assert not (tmp_path / "parts" / records.RUN_JSON).exists()
    monkeypatch.undo()
    monkeypatch.setattr(rrt, "BLOCK", 256)
    record = carrt_run.run(cfg, tmp_path / "parts")
    assert record["iterations"] == cfg["budget"] > saved_at[-1]
    assert outcome(tmp_path / "parts") == outcome(tmp_path / "whole")
    assert not (tmp_path / "parts" / checkpoint.FILE).exists()


def test_a_save_of_another_config_is_not_resumed(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(rrt, "BLOCK", 256)
    cfg = config("env=atari", "planner=rrt", "budget=1200", "checkpoint_every_s=0")
    stop_after_saves(monkeypatch, 1)
    with pytest.raises(checkpoint.Interrupted):
        carrt_run.run(cfg, tmp_path / "run")
    monkeypatch.undo()
    other = config("env=atari", "planner=rrt", "budget=1200", "seed=1", "checkpoint_every_s=0")
    carrt_run.run(other, tmp_path / "run")
    assert "saved by another config or code" in capsys.readouterr().err
    carrt_run.run(other, tmp_path / "fresh")
    assert outcome(tmp_path / "run") == outcome(tmp_path / "fresh")


def test_a_signal_saves_the_run_and_stops_it(tmp_path, monkeypatch):
    """SIGUSR2 (submitit's warning before the time limit) asks for a save at the next boundary,
    and the handlers are the process's own again once the run stops."""
    monkeypatch.setattr(rrt, "BLOCK", 256)
    cfg = config("env=atari", "planner=rrt", "budget=1500", "checkpoint_every_s=null")
    due = checkpoint.Checkpoint.due
    calls = []

    def signalled(self):
        calls.append(1)
        if len(calls) == 2:
            os.kill(os.getpid(), signal.SIGUSR2)
        return due(self)

    monkeypatch.setattr(checkpoint.Checkpoint, "due", signalled)
    before = {s: signal.getsignal(s) for s in checkpoint.SIGNALS}
    with pytest.raises(checkpoint.Interrupted) as stop:
        carrt_run.run(cfg, tmp_path / "run")
    assert stop.value.signum == signal.SIGUSR2 and stop.value.iteration in (512, 768)
    assert {s: signal.getsignal(s) for s in checkpoint.SIGNALS} == before
    with open(tmp_path / "run" / checkpoint.FILE, "rb") as f:
        assert pickle.load(f)["iteration"] == stop.value.iteration


def test_a_bad_interval_is_one_line(tmp_path):
    cfg = config("env=atari", "planner=rrt", "budget=10", "checkpoint_every_s=-1")
    with pytest.raises(ValueError, match="checkpoint_every_s=-1(.0)? is not valid"):
        carrt_run.run(cfg, tmp_path / "run")
    assert not (tmp_path / "run").exists()


def _saved_iteration(path: Path) -> int | None:
    try:
        with open(path, "rb") as f:
            return pickle.load(f)["iteration"]
    except (OSError, EOFError, pickle.UnpicklingError):
        return None


def _run_until_saved(command: list[str], save: Path, after: int | None) -> subprocess.Popen:
    """Start the run; return once it has saved past iteration `after`."""
    proc = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        at = _saved_iteration(save)
        if at is not None and (after is None or at > after):
            return proc
        time.sleep(0.05)
    proc.kill()
    out, err = proc.communicate()
    raise AssertionError(f"the run saved nothing past {after}: {err.decode()[-2000:]}")


def readme_command() -> list[str]:
    """The overrides of the README's "Long runs survive interruption" command."""
    text = (ROOT / "README.md").read_text()
    section = text.split("### Long runs survive interruption", 1)[1].split("\n#", 1)[0]
    (line,) = [x for x in section.split("```")[1].splitlines() if x.startswith("python -m")]
    return line.split()[3:]


def test_a_killed_run_resumes_from_its_last_save(tmp_path):
    """The README's command, at a small budget and saving at every batch (of 5 explorations),
    interrupted three ways in turn, each time run again."""
    run_dir = tmp_path / "run"
    overrides = [
        *(o for o in readme_command() if not o.startswith(("budget=", "hydra.run.dir="))),
        "budget=21000",
        "planner.batch=5",
        "checkpoint_every_s=0",
        "progress=false",
    ]
    command = [sys.executable, "-m", "carrt.run", *overrides, f"hydra.run.dir={run_dir}"]
    save = run_dir / checkpoint.FILE
    after = None
    for signum in (signal.SIGTERM, signal.SIGINT, signal.SIGKILL):
        proc = _run_until_saved(command, save, after)
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=300)
        assert not (run_dir / records.RUN_JSON).exists()
        if signum == signal.SIGKILL:
            assert proc.returncode == -signal.SIGKILL
        else:
            assert proc.returncode == 128 + signum, err.decode()
            assert f"hydra.run.dir={run_dir}" in err.decode()  # how to resume it
        after = _saved_iteration(save)
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert f"resuming from {save}" in done.stderr
    assert not save.exists()
    carrt_run.run(config(*overrides), tmp_path / "whole")
    assert outcome(run_dir) == outcome(tmp_path / "whole")


def test_a_planner_whose_explore_takes_no_checkpoint_runs_as_it_did(tmp_path, monkeypatch):
    """A subclass of a resumable planner with an `explore` of its own (a planner of yours, written
    before saves existed) is handed no checkpoint, and saves nothing."""

    class Mine(rrt.RRT):
        def explore(self, problem, rng, budget, stop_at_saturation=True, progress=None):
            return super().explore(problem, rng, budget, stop_at_saturation, progress)

    monkeypatch.setattr(rrt, "BLOCK", 256)
    cfg = config("env=atari", "planner=rrt", "budget=800", "checkpoint_every_s=0")
    saves = stop_after_saves(monkeypatch, 10**6)
    plain = carrt_run.run(cfg, tmp_path / "plain")
    assert saves  # the resumable RRT saved at its boundaries
    saves.clear()
    import hydra

    instantiate = hydra.utils.instantiate

    def built(*args, **kwargs):
        planner = instantiate(*args, **kwargs)
        planner.__class__ = Mine  # the configured RRT, with an explore of its own
        return planner

    monkeypatch.setattr(hydra.utils, "instantiate", built)
    mine = carrt_run.run(cfg, tmp_path / "mine")
    assert not saves and comparable(mine) == comparable(plain)
