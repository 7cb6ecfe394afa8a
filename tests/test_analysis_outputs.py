"""The analysis's outputs, byte for byte, on a fixed set of hand-made run dirs.

`tests/analysis_expected/` holds what the analysis wrote for these runs: summary.md,
summary.csv, comparisons.csv, the curves (as CSV: parquet's bytes are pyarrow's) and REPORT.md
without its header (the code's git trees and this machine's packages belong to a checkout, not
to the runs). It was first written by the code before `carrt.analysis` existed, so a refactor
that moves any number, any format or any order fails here. A change meant to move them
rewrites the files on purpose, and its commit says why:

    python tests/test_analysis_outputs.py      # rewrite tests/analysis_expected/
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))  # test_aggregate's make_run, also when run as a script

from test_aggregate import make_run  # noqa: E402

EXPECTED = HERE / "analysis_expected"
COMMAND = "python -m carrt.aggregate runs --grid 21"
GRID = 21  # a few points a curve: the rules are the same at any grid
FILES = ("summary.md", "summary.csv", "comparisons.csv", "curves.csv", "REPORT.md")


def found_at(rng: np.random.Generator, reachable: int, seeded: int, last: int, found: int):
    """`found` discovery iterations: `seeded` at 0, the others spread up to `last`."""
    later = np.sort(rng.choice(np.arange(1, last + 1), found - seeded - 1, replace=False))
    return [0] * seeded + later.tolist() + [last]


def build_runs(root: Path) -> None:
    """Runs that exercise every rule: unsaturated runs and +inf percentiles, censored medians on
    either side, the milestone, an env without the baseline, two budgets, reachable counts that
    vary by instance, an oracle, a planner outside the paper's order."""
    rng = np.random.default_rng(15)
    for seed in range(5):
        # dual_hallway: ca_rrt saturates early; weighted_rrt once misses; rrt never saturates
        make_run(root, "dual_hallway", "ca_rrt", seed, found_at(rng, 40, 12, 300 + 90 * seed, 40))
        wr = found_at(rng, 40, 1, 500 + 70 * seed, 40 if seed != 3 else 33)
        make_run(root, "dual_hallway", "weighted_rrt", seed, wr, reachable=40)
        make_run(
            root, "dual_hallway", "rrt", seed, found_at(rng, 40, 1, 900, 20 + seed), reachable=40
        )
        make_run(root, "dual_hallway", "zz_planner", seed, found_at(rng, 40, 3, 700, 40))
    make_run(root, "dual_hallway", "oracle", 0, found_at(rng, 40, 1, 60, 40))
    for seed in range(4):
        # cascading_lock_door: the 37th position is the milestone; few saturate
        cld = 74 if seed == 0 else 36 + 2 * seed
        make_run(
            root,
            "cascading_lock_door",
            "ca_rrt",
            seed,
            found_at(rng, 74, 5, 800, cld),
            reachable=74,
        )
        wr = found_at(rng, 74, 1, 950, 36 if seed < 2 else 40)
        make_run(root, "cascading_lock_door", "weighted_rrt", seed, wr, reachable=74)
    for seed in range(3):
        # sideways: no baseline; two budgets; reachable by instance
        reachable = 30 + seed
        sat = found_at(rng, reachable, 4, 200 + 300 * seed, reachable)
        make_run(root, "sideways", "ca_rrt", seed, sat, budget=1000 + 500 * (seed % 2))


def outputs(top: Path) -> dict[str, str]:
    """What the analysis writes for build_runs(top / "runs"), as text; cwd must be `top`."""
    from carrt.analysis import report, summary, tables

    build_runs(Path("runs"))
    agg = tables.aggregate([Path("runs")], grid=GRID)
    summary.write(agg, Path("agg"), COMMAND)
    text = report.build(Path("agg"), Path("no-figures"), Path("out"), "python -m carrt.report agg")
    return {
        "summary.md": (Path("agg") / "summary.md").read_text(),
        "summary.csv": (Path("agg") / "summary.csv").read_text(),
        "comparisons.csv": (Path("agg") / "comparisons.csv").read_text(),
        "curves.csv": agg.curves.to_csv(index=False),
        "REPORT.md": without_header(text),
    }


def without_header(report: str) -> str:
    lines = report.splitlines(keepends=True)
    start = lines.index("## What it was made from\n")
    end = next(i for i in range(start + 1, len(lines)) if lines[i].startswith("## "))
    return "".join(lines[:start] + lines[end:])


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> dict[str, str]:
    top = tmp_path_factory.mktemp("analysis")
    cwd = os.getcwd()
    os.chdir(top)  # the paths the outputs name are relative: the same in every checkout
    try:
        return outputs(top)
    finally:
        os.chdir(cwd)


@pytest.mark.parametrize("name", FILES)
def test_outputs_are_the_expected_bytes(name, written):
    expected = (EXPECTED / name).read_text()
    assert written[name] == expected, f"{name} changed (this file's docstring says how to accept)"


if __name__ == "__main__":
    import tempfile

    with tempfile.TemporaryDirectory() as top:
        os.chdir(top)
        for key, text in outputs(Path(top)).items():
            (EXPECTED / key).write_text(text)
            print(f"wrote {EXPECTED / key}")


def test_summary_and_report_write_the_same_figure_the_same_way():
    import re

    summary = (EXPECTED / "summary.md").read_text()
    report = (EXPECTED / "REPORT.md").read_text()
    # CascadingLockDoor's first locked door: weighted RRT's median is not reached within the
    # budget, so CA-RRT's reduction is a lower bound, and both documents say so alike
    milestone = next(line for line in summary.splitlines() if line.startswith("| ca_rrt | 4 | 4/4"))
    assert milestone.split(" | ")[3:] == ["708.5", "375.9", "783.5", ">=25% |"]
    rows = [line for line in report.splitlines() if "| first locked door (median) |" in line]
    assert len(rows) == 2 and all("| 708.5 | >budget | >=25% [11%, 68%] |" in r for r in rows)
    # a bound always reads >= or <=, and a count always has its thousands grouped
    for text in (summary, report):
        assert not re.search(r"(?<![<>=])[<>]-?\d+%", text)
        assert not re.search(r"(?<![\d,.])\d{4,}(?![\d%])", text)
