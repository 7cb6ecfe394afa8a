"""Which code made a record: the git trees of the work tree as it is, not HEAD's."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from carrt import provenance, records

ROOT = Path(__file__).resolve().parents[1]


def git(cwd: Path, *args: str) -> str:
    return subprocess.run(
        ["git", *args], cwd=cwd, capture_output=True, text=True, check=True
    ).stdout.strip()


@pytest.fixture
def checkout(tmp_path, monkeypatch) -> Path:
    """A git checkout holding every path of CODE, committed, that provenance reads."""
    repo = tmp_path / "repo"
    for path in provenance.CODE:
        target = repo / path / "a.py" if "." not in path else repo / path
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(f"# {path}\n")
    git(repo.parent, "init", "-q", str(repo))
    git(repo, "add", ".")
    git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "code")
    monkeypatch.setattr(provenance, "ROOT", repo)
    monkeypatch.setattr(provenance, "_TREES", {})
    return repo


def test_a_clean_checkout_names_heads_trees(checkout):
    code = provenance.code_trees()
    assert code["dirty"] == []
    assert code["trees"] == {p: git(checkout, "rev-parse", f"HEAD:{p}") for p in provenance.CODE}


def test_uncommitted_changes_name_the_trees_they_make_and_leave_the_index_alone(checkout):
    (checkout / "carrt" / "a.py").write_text("# changed\n")
    (checkout / "conf" / "new.yaml").write_text("x: 1\n")
    code = provenance.code_trees()
    assert code["dirty"] == ["carrt/a.py", "conf/new.yaml"]
    assert git(checkout, "status", "--porcelain") == "M carrt/a.py\n?? conf/new.yaml"  # unstaged
    head = git(checkout, "rev-parse", "HEAD:carrt")
    git(checkout, "add", ".")
    git(checkout, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "change")
    # the trees named before the commit are the ones the commit then holds
    assert code["trees"]["carrt"] != head
    assert code["trees"] == {p: git(checkout, "rev-parse", f"HEAD:{p}") for p in provenance.CODE}
    assert "uncommitted changes** to carrt/a.py, conf/new.yaml" in provenance.describe(code)


def test_outside_a_checkout_the_code_is_not_identified(tmp_path, monkeypatch):
    monkeypatch.setattr(provenance, "ROOT", tmp_path)
    monkeypatch.setattr(provenance, "_TREES", {})
    code = provenance.code_trees()
    assert code["trees"] is None and not provenance.same_code(code, code)
    assert provenance.describe(code) == "not a git checkout: the code is not identified"


def test_a_resumed_sweep_says_which_records_older_code_made(tmp_path):
    def sweep() -> str:
        args = ["-m", "planner=rrt", "seed=0,1", "budget=50", f"hydra.sweep.dir={tmp_path}"]
        done = subprocess.run(
            [sys.executable, "-m", "carrt.run", *args],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode == 0, done.stderr[-2000:]
        return done.stdout

    sweep()
    made = sorted(tmp_path.glob("**/" + records.RUN_JSON))
    record = json.loads(made[0].read_text())
    assert record["code"] == provenance.code_trees()  # the run's record names this code
    assert "made by other code" not in sweep()
    record["code"] = {"trees": {"carrt": "0" * 40}, "dirty": []}
    made[0].write_text(json.dumps(record))
    again = sweep()
    assert "2 complete already (not run again; 1 of them made by other code than this" in again
    assert " 0 ran, 0 failed" in again
