"""carrt.replay: a small bug sweep's found bugs replay with minigrid's own step (all of them),
a report that does not reproduce is named, and the GIF."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

from carrt import records
from carrt.replay import main as replay_main

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> Path:
    """The bug sweep's configs (experiments/figure/bugs.yaml), small: every map and every bug
    kind, the fast planners, 2 seeds, a short budget."""
    out = tmp_path_factory.mktemp("bugs")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "carrt.run",
            "-m",
            "+figure=bugs",
            "seed=range(2)",
            "budget=3000",
            "planner=weighted_rrt,go_explore,ca_go_explore,oracle",
            f"hydra.sweep.dir={out}",
            "hydra.launcher.n_jobs=2",
        ],
        capture_output=True,
        text=True,
        timeout=900,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return out


def found_bugs(sweep: Path) -> list[tuple[Path, dict]]:
    out = []
    for run_json in sorted(sweep.rglob(records.RUN_JSON)):
        record = json.loads(run_json.read_text())
        for bug in record["bugs"]:
            if bug["found_at"] is not None:
                out.append((run_json.parent, bug))
    return out


def test_every_found_bug_of_a_sweep_reproduces_with_minigrids_step(sweep, capsys):
    found = found_bugs(sweep)
    runs = list(sweep.rglob(records.RUN_JSON))
    assert len(runs) == 6 * 4 * 2  # maps x planners x seeds
    kinds = {bug["kind"] for _, bug in found}
    assert kinds == {"wall_gap", "softlock", "key_skip", "crash"}
    assert len(found) >= len(runs)  # most runs find several of their four bugs
    failed = []
    for run_dir, bug in found:
        code = replay_main([str(run_dir), "--bug", bug["name"]])
        if code != 0:
            failed.append((run_dir, bug["name"]))
    assert not failed  # 100%
    out = capsys.readouterr().out
    assert out.count("reproduced with minigrid's step") == len(found)


def test_a_report_that_does_not_reproduce_is_named(sweep, tmp_path, capsys):
    run_dir, bug = next((d, b) for d, b in found_bugs(sweep) if b["kind"] != "crash")
    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    record = json.loads((copy / records.RUN_JSON).read_text())
    for entry in record["bugs"]:
        if entry["name"] == bug["name"]:
            entry["actions"] = entry["actions"][:-1]  # one step short of the bug
    records.write_json(copy / records.RUN_JSON, record)
    assert replay_main([str(copy)]) == 1
    err = capsys.readouterr().err
    assert f"FAILED {bug['name']}" in err and "does not show" in err


def test_a_crash_report_must_crash_on_its_last_step(sweep, tmp_path, capsys):
    run_dir, bug = next((d, b) for d, b in found_bugs(sweep) if b["kind"] == "crash")
    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    record = json.loads((copy / records.RUN_JSON).read_text())
    for entry in record["bugs"]:
        if entry["name"] == bug["name"]:
            entry["actions"] = entry["actions"] + [0]  # the crash is no longer the last step
    records.write_json(copy / records.RUN_JSON, record)
    assert replay_main([str(copy), "--bug", "crash"]) == 1
    assert "crashed the game before the report's end" in capsys.readouterr().err


def test_the_gif_shows_the_path(sweep, tmp_path):
    run_dir, bug = next((d, b) for d, b in found_bugs(sweep) if b["kind"] == "wall_gap")
    gif = tmp_path / "repro.gif"
    assert replay_main([str(run_dir), "--bug", bug["name"], "--gif", str(gif)]) == 0
    with Image.open(gif) as image:
        # the start, then every step (a step that changes nothing adds to the frame before)
        assert 2 <= image.n_frames <= len(bug["actions"]) + 1


def test_bad_input(sweep, tmp_path, capsys):
    run_dir, _ = found_bugs(sweep)[0]
    assert replay_main([str(run_dir), "--bug", "no_such_bug"]) == 2
    err = capsys.readouterr().err
    assert "no_such_bug" in err and "wall_gap" in err
    assert replay_main([str(tmp_path)]) == 2
    assert "no run record" in capsys.readouterr().err
