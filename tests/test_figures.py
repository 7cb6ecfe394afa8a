"""carrt.analysis.figures and `python -m carrt.figures` on hand-made run records: the files, the
panels, the gaps, the colours."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from test_aggregate import make_run, saturating

from carrt.analysis import figures, summary, tables

ROOT = Path(__file__).resolve().parents[1]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def sweep(tmp_path) -> Path:
    """Two envs; rrt only on dual_hallway, an oracle on both, a planner not in the palette."""
    root = tmp_path / "sweep"
    for seed in range(4):
        make_run(root, "dual_hallway", "weighted_rrt", seed, saturating(600 + 50 * seed, 5), 1000)
        make_run(root, "dual_hallway", "rrt", seed, [0, 100, 400], 1000, reachable=5)
        make_run(root, "dual_hallway", "my_planner", seed, saturating(300 + seed, 5), 1000)
        cld = [0, *range(1, 36), 500 + seed, 700 + seed]
        make_run(root, "cascading_lock_door", "weighted_rrt", seed, cld, 1000, reachable=74)
    make_run(root, "dual_hallway", "oracle", 0, saturating(40, 5), 1000)
    make_run(root, "cascading_lock_door", "oracle", 0, list(range(74)), 1000)
    return root


def lines_by_label(ax) -> dict[str, object]:
    return {line.get_label(): line for line in ax.get_lines()}


def test_figures_are_written_per_env_and_for_all_envs(sweep, tmp_path):
    out = tmp_path / "figures"
    paths = figures.write_figures(tables.load([sweep]), out)
    names = sorted(p.name for p in paths)
    assert names == sorted(
        f"{stem}.{fmt}"
        for stem in ("dual_hallway", "cascading_lock_door", "all_envs")
        for fmt in ("png", "pdf")
    )
    for path in paths:
        data = path.read_bytes()
        assert data[:8] == PNG_MAGIC if path.suffix == ".png" else data[:5] == b"%PDF-"
        assert len(data) > 5000
    assert not list(out.glob("*.tmp"))


def test_a_planner_missing_from_one_env_leaves_a_gap(sweep):
    aggregate = tables.load([sweep])
    colors = figures.planner_colors(sorted(aggregate.curves["planner"].unique()))
    ax = Figure().add_subplot()
    drawn = figures.draw_panel(
        ax, aggregate, "cascading_lock_door", "CARRT/CascadingLockDoor-v0", colors
    )
    assert drawn == ["weighted_rrt", "oracle"]
    labels = lines_by_label(ax)
    assert "weighted_rrt (n=4)" in labels and not any(k.startswith("rrt") for k in labels)
    ax = Figure().add_subplot()
    drawn = figures.draw_panel(ax, aggregate, "dual_hallway", "CARRT/DualHallway-v0", colors)
    assert drawn == ["rrt", "weighted_rrt", "oracle", "my_planner"]


def test_panel_contents_follow_the_paper(sweep):
    aggregate = tables.load([sweep])
    colors = figures.planner_colors(sorted(aggregate.curves["planner"].unique()))
    ax = Figure().add_subplot()
    figures.draw_panel(ax, aggregate, "cascading_lock_door", "CARRT/CascadingLockDoor-v0", colors)
    assert ax.get_xlabel() == "iterations (RRT expansions)"
    assert ax.get_ylabel() == "positions found"
    assert ax.get_title() == "CascadingLockDoor"
    # the reachable total dashed, the first locked door dotted at 37, labelled
    horizontal = {
        line.get_ydata()[0]: line.get_linestyle()
        for line in ax.get_lines()
        if len(set(line.get_ydata())) == 1 and list(line.get_xdata()) == [0, 1]
    }
    assert horizontal[74] == "--" and horizontal[37] == ":"
    assert "first locked door" in [t.get_text() for t in ax.texts]
    # the oracle: a thin line and its saturation as a vertical marker
    oracle = lines_by_label(ax)["oracle (n=1; saturates at 73, median)"]
    assert oracle.get_linewidth() < 1
    vertical = [line for line in ax.get_lines() if list(line.get_xdata()) == [73, 73]]
    assert len(vertical) == 1
    # the median line over a 5th-95th band (a filled area) for weighted_rrt
    assert len(ax.collections) == 1
    assert to_hex(lines_by_label(ax)["weighted_rrt (n=4)"].get_color()) == "#de8f05"


def test_colours_are_fixed_per_planner_across_panels(sweep):
    aggregate = tables.load([sweep])
    colors = figures.planner_colors(sorted(aggregate.curves["planner"].unique()))
    assert colors["weighted_rrt"] == figures.PALETTE["weighted_rrt"]
    assert colors["my_planner"] == figures.EXTRA_COLORS[0]
    fig = figures.all_envs_figure(aggregate, colors)
    seen = {}
    for ax in fig.axes:
        for label, line in lines_by_label(ax).items():
            planner = label.split(" (n=")[0]
            if planner in colors:
                seen.setdefault(planner, set()).add(to_hex(line.get_color()))
    assert seen["weighted_rrt"] == {"#de8f05"}
    assert all(len(c) == 1 for c in seen.values())
    # new planners take the next colours in name order, whatever else is there
    more = figures.planner_colors(["zeta", "alpha", "ca_rrt"])
    assert more == {"ca_rrt": "#0173b2", "alpha": "#d55e00", "zeta": "#56b4e9"}
    assert len(set(figures.planner_colors([f"p{i}" for i in range(12)]).values())) == 12


def test_figures_from_an_aggregate_dir(sweep, tmp_path):
    aggregated = tmp_path / "aggregate"
    summary.write(tables.aggregate([sweep]), aggregated)
    loaded = tables.load([aggregated])
    assert np.array_equal(loaded.curves["p50"], tables.aggregate([sweep]).curves["p50"])
    paths = figures.write_figures(loaded, tmp_path / "figs")
    assert all(p.stat().st_size > 0 for p in paths)


def test_command_line(sweep, tmp_path):
    out = tmp_path / "cli_figures"
    result = subprocess.run(
        [sys.executable, "-m", "carrt.figures", str(sweep), "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert (out / "all_envs.png").stat().st_size > 0 and (out / "dual_hallway.pdf").is_file()
    empty = tmp_path / "empty"
    empty.mkdir()
    result = subprocess.run(
        [sys.executable, "-m", "carrt.figures", str(empty), "--out", str(tmp_path / "none")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2 and str(empty) in result.stderr
    assert "Traceback" not in result.stderr and not (tmp_path / "none").exists()


def test_from_aggregate_reads_what_carrt_aggregate_wrote_beside_the_runs(sweep, tmp_path):
    """make figures: the aggregate written into the sweep dir is read, not recomputed, and
    draws the very figures the runs do."""
    summary.write(tables.aggregate([sweep]), sweep)  # as `carrt.aggregate DIR --out DIR`
    read = tables.load([sweep], from_aggregate=True)
    assert read.runs.empty  # read, not recomputed (a recomputation keeps its runs)
    assert not tables.load([sweep]).runs.empty
    from_runs = figures.write_figures(tables.load([sweep]), tmp_path / "a")
    from_aggregate = figures.write_figures(read, tmp_path / "b")
    assert [p.name for p in from_runs] == [p.name for p in from_aggregate]
    for a, b in zip(from_runs, from_aggregate, strict=True):
        if a.suffix == ".png":
            assert a.read_bytes() == b.read_bytes(), a.name
    # the flag on a dir with no aggregate: the error names the dir
    with pytest.raises(tables.AggregateError, match="curves"):
        tables.load([tmp_path / "a"], from_aggregate=True)
