"""REPORT.md's header: what the report was made from, machine-specific lines marked apart."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from carrt import records
from carrt import report as report_cli
from carrt.analysis import report
from carrt.bc.checkpoint import shipped_manifest
from carrt.run import run

ROOT = Path(__file__).resolve().parents[1]


def make_cfg(*overrides: str, models_dir: Path):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose(
            config_name="config",
            overrides=["progress=false", f"models_dir={models_dir}", *overrides],
        )


@pytest.fixture(scope="module")
def experiment(tmp_path_factory) -> tuple[Path, Path]:
    """(runs, aggregate) of a small CA-RRT and weighted RRT sweep, the aggregate apart."""
    top = tmp_path_factory.mktemp("experiment")
    for planner in ("weighted_rrt", "ca_rrt"):
        for seed in (0, 1):
            cfg = make_cfg(
                f"planner={planner}", f"seed={seed}", "budget=2000", models_dir=top / "models"
            )
            run(cfg, top / "runs" / planner / f"seed={seed}")
    done = subprocess.run(
        [sys.executable, "-m", "carrt.aggregate", str(top / "runs"), "--out", str(top / "agg")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return top / "runs", top / "agg"


def header(text: str) -> list[str]:
    lines = text.splitlines()
    start = lines.index("## What it was made from")
    end = next(i for i in range(start + 1, len(lines)) if lines[i].startswith("## "))
    return lines[start:end]


def test_the_header_names_the_code_the_policies_and_the_machine(experiment, tmp_path):
    runs, agg = experiment
    assert report_cli.main([str(agg), "--out", str(tmp_path), "--runs", str(runs)]) == 0
    lines = header((tmp_path / "REPORT.md").read_text())
    code = next(line for line in lines if line.startswith("- code:"))
    tree = subprocess.run(
        ["git", "rev-parse", "HEAD:carrt"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    dirty = subprocess.run(
        ["git", "status", "--porcelain", "--", "carrt"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    if tree and not dirty:  # a clean git checkout (CI's)
        assert f"`carrt` {tree[:12]}" in code and "`conf`" in code
    elif tree:  # the work tree's trees, not HEAD's
        assert f"`carrt` {tree[:12]}" not in code and "uncommitted changes" in code
    # every record of the experiment was made by this code: no line lists other code
    assert not any("other code" in line for line in lines)
    (name, entry), *_ = [
        (n, e) for n, e in shipped_manifest().items() if e["demo"] == "dual_hallway"
    ]
    policy = next(line for line in lines if "dual_hallway x cnn" in line)
    assert Path(name).stem in policy and entry["weights"] in policy
    assert "shipped with the package (2 runs)" in policy
    machine = [line for line in lines if report.MACHINE in line]
    assert any("CPU:" in line for line in machine) and any("BLAS" in line for line in machine)
    assert not any(report.MACHINE in line for line in (code, policy))


def test_only_the_lines_marked_as_the_machines_change_with_the_machine(
    experiment, tmp_path, monkeypatch
):
    runs, agg = experiment
    args = [str(agg), "--out", str(tmp_path), "--runs", str(runs)]
    assert report_cli.main(args) == 0
    a = (tmp_path / "REPORT.md").read_text().splitlines()
    monkeypatch.setattr(report.platform, "machine", lambda: "riscv128")
    monkeypatch.setattr(report.platform, "processor", lambda: "another CPU")
    monkeypatch.setattr(report, "Path", _NoCpuinfo)
    assert report_cli.main(args) == 0
    b = (tmp_path / "REPORT.md").read_text().splitlines()
    assert len(a) == len(b)
    changed = [(x, y) for x, y in zip(a, b, strict=True) if x != y]
    assert changed and all(report.MACHINE in x and report.MACHINE in y for x, y in changed)
    assert any("another CPU" in y for _, y in changed)


class _NoCpuinfo(type(Path())):
    """A Path on which /proc/cpuinfo cannot be read, as on a machine without it."""

    def read_text(self, *args, **kwargs):
        if str(self) == "/proc/cpuinfo":
            raise OSError("no /proc here")
        return super().read_text(*args, **kwargs)


def test_the_header_lists_the_records_made_by_other_code(experiment, tmp_path):
    runs, agg = experiment
    copied = tmp_path / "runs"
    shutil.copytree(runs, copied)
    older = copied / "ca_rrt" / "seed=1" / records.RUN_JSON
    record = json.loads(older.read_text())
    record["code"] = {"trees": {"carrt": "0" * 40}, "dirty": []}
    older.write_text(json.dumps(record))
    assert report_cli.main([str(agg), "--out", str(tmp_path), "--runs", str(copied)]) == 0
    lines = header((tmp_path / "REPORT.md").read_text())
    listed = [line for line in lines if "other code" in line]
    assert listed == ["- records made by other code than this report's (1):"]
    entry = lines[lines.index(listed[0]) + 1]
    assert entry.startswith("  - 1 by `carrt` 000000000000") and "ca_rrt/seed=1" in entry


def test_without_the_run_records_the_header_says_so(experiment, tmp_path):
    _, agg = experiment
    assert report_cli.main([str(agg), "--out", str(tmp_path)]) == 0
    lines = header((tmp_path / "REPORT.md").read_text())
    assert any("no run records under" in line and "--runs" in line for line in lines)
