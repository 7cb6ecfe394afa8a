"""The golden records (tests/golden/): a sample of runs recomputed here must match them exactly.

They hold what every machine must agree on (README, "What reproduces where"). A change that
moves one of them is a change of results: regenerate them on purpose with `make golden`, and
say why in the commit.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

GOLDEN = Path(__file__).resolve().parent / "golden"


def load_golden():
    spec = importlib.util.spec_from_file_location("golden", GOLDEN / "golden.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_sample_covers_every_planner_and_paper_map():
    golden = load_golden()
    conf = golden.CONF
    planners = {p.stem for p in (conf / "planner").glob("*.yaml")}
    envs = {p.stem for p in (conf / "env").glob("*.yaml")} - {"minigrid"}
    sample = golden.sample()
    assert {p for p, _, _ in sample} == planners
    assert {e for _, e, _ in sample} == envs
    assert {(p, e) for p, e, _ in sample} >= {("ca_rrt", e) for e in envs}
    saved = json.loads(golden.RECORDS.read_text())
    assert [(r["planner"], r["env"], r["seed"]) for r in saved] == sample


def test_the_golden_records_are_recomputed_exactly(tmp_path):
    golden = load_golden()
    got = golden.compute(str(tmp_path))
    diff = golden.differences(json.loads(golden.RECORDS.read_text()), got)
    assert not diff, (
        "runs moved from tests/golden/records.json (if on purpose, `make golden` and say why "
        "in the commit):\n" + "\n".join(diff)
    )
    # CA-RRT drew from the shipped policies: nothing was trained on this machine
    assert not list(tmp_path.iterdir())
    sources = {r["bc_checkpoint_source"] for r in got if r["planner"] == "ca_rrt"}
    assert sources == {"shipped"}
