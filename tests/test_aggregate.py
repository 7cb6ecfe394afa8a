"""carrt.analysis (reading, statistics, tables, summary.md) and `python -m carrt.aggregate` on
hand-made run records: every number checked against a hand count."""

from __future__ import annotations

import math
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from helpers import row, write_record

from carrt import aggregate as agg_cli
from carrt import records
from carrt.analysis import runs, stats, tables

ROOT = Path(__file__).resolve().parents[1]
ENV_IDS = {
    "dual_hallway": "CARRT/DualHallway-v0",
    "cascading_lock_door": "CARRT/CascadingLockDoor-v0",
    "sideways": "CARRT/SidewaysDualHallway-v0",
}


def make_run(
    root: Path,
    env: str,
    planner: str,
    seed: int,
    found_at: list[int],
    budget: int = 1000,
    reachable: int | None = None,
    saturated: bool | None = None,
    **extra,
) -> Path:
    """A complete run dir: one discovery per entry of `found_at` (iteration 0: seeded).

    By default the run saturates iff it found `reachable` positions (default: all of them)."""
    reachable = len(found_at) if reachable is None else reachable
    saturated = len(found_at) >= reachable if saturated is None else saturated
    run_dir = root / env / planner / f"seed={seed}"
    records.write_discoveries(
        run_dir / records.DISCOVERIES, [(it, i, 0) for i, it in enumerate(sorted(found_at))]
    )
    fields = {
        "reachable_total": reachable,
        "saturated_at": max(found_at) if saturated else None,
        "iterations": max(found_at) if saturated else budget,
        "env_steps": 2 * budget,
        "wall_s": 0.5 + seed,
        "peak_rss_mb": 100.0,
        "config_hash": f"{env}-{planner}-{seed}-{budget}",
    }
    found, seeded = len(found_at), sum(1 for it in found_at if it == 0)
    env_id = ENV_IDS.get(env, f"CARRT/{env}-v0")
    return write_record(
        run_dir, env, env_id, planner, seed, budget, found, seeded, **{**fields, **extra}
    )


def saturating(sat: int, positions: int = 3) -> list[int]:
    """Discoveries of a run that saturates at `sat`: seeded at 0, the others spread up to sat."""
    return [0, *np.linspace(sat / (positions - 1), sat, positions - 1).astype(int).tolist()]


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "carrt.aggregate", *map(str, args)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )


@dataclass
class Result:
    returncode: int
    stdout: str
    stderr: str


def main(capsys, *args) -> Result:
    """The command line in-process (the same `main` as `python -m carrt.aggregate`)."""
    code = agg_cli.main([str(a) for a in args])
    out = capsys.readouterr()
    return Result(code, out.out, out.err)


def test_saturation_percentiles_and_table_values_by_hand(tmp_path):
    sats = [100, 200, 400]
    for seed, sat in enumerate(sats):
        make_run(tmp_path, "dual_hallway", "weighted_rrt", seed, saturating(sat), budget=1000)
    s = row(tables.aggregate([tmp_path]).summary, planner="weighted_rrt")
    assert s["runs"] == 3 and s["instances"] == 3
    assert s["sat_p50"] == 200
    assert s["sat_p05"] == pytest.approx(np.percentile(sats, 5))  # 110
    assert s["sat_p95"] == pytest.approx(np.percentile(sats, 95))  # 380
    assert s["saturated"] == 3 and s["saturated_share"] == 1.0
    assert s["found_at_budget_p50"] == 3 and s["reachable_total"] == 3
    assert s["wall_s_p50"] == 1.5  # 0.5, 1.5, 2.5
    assert s["env_steps_p50"] == 2000
    assert s["seeded_p50"] == 1
    assert math.isnan(s["sat_reduction_vs_weighted_rrt"])  # blank for weighted_rrt itself


def test_unsaturated_runs_count_as_inf_in_percentiles(tmp_path):
    # 3 saturated runs (100, 200, 300) and 2 that never saturate within the budget
    for seed, sat in enumerate([100, 200, 300]):
        make_run(tmp_path, "dual_hallway", "rrt", seed, saturating(sat))
    for seed in (3, 4):
        make_run(tmp_path, "dual_hallway", "rrt", seed, [0, 50], reachable=3)
    s = row(tables.aggregate([tmp_path]).summary, planner="rrt")
    assert s["saturated"] == 3 and s["saturated_share"] == pytest.approx(0.6)
    # linear percentiles of [100, 200, 300, inf, inf]: p05 interpolates 100..200, p50 is the
    # 3rd value exactly, p95 falls between the two unsaturated runs
    assert s["sat_p05"] == pytest.approx(120)
    assert s["sat_p50"] == 300
    assert s["sat_p95"] == math.inf
    assert s["found_at_budget_p50"] == 3


def test_percentiles_match_numpy_on_finite_values():
    rng = np.random.default_rng(1)
    values = rng.integers(0, 20000, 37).astype(float)
    qs = [0, 5, 12.5, 50, 95, 100]
    assert stats.percentiles(values, qs) == pytest.approx(np.percentile(values, qs))
    with_inf = np.append(values, [np.inf] * 5)
    finite_part = stats.percentiles(with_inf, [5, 50])
    big = np.where(np.isinf(with_inf), 1e12, with_inf)
    assert finite_part == pytest.approx(np.percentile(big, [5, 50]))
    assert stats.percentiles(with_inf, [99])[0] == math.inf
    assert np.all(np.isinf(stats.percentiles([np.inf, np.inf])))


def test_curve_at_grid_points_equals_the_hand_count(tmp_path):
    make_run(tmp_path, "dual_hallway", "rrt", 0, [0, 50, 100], budget=400)  # saturates at 100
    make_run(tmp_path, "dual_hallway", "rrt", 1, [0, 150, 200], budget=400)
    make_run(tmp_path, "dual_hallway", "rrt", 2, [0, 250, 400], budget=400)
    curves = tables.aggregate([tmp_path], grid=5).curves
    assert list(curves.columns) == tables.CURVE_COLUMNS
    assert curves["iteration"].tolist() == [0, 100, 200, 300, 400]
    # positions found at t = discoveries with iteration <= t, per run
    by_hand = {0: [1, 1, 1], 100: [3, 1, 1], 200: [3, 3, 1], 300: [3, 3, 2], 400: [3, 3, 3]}
    for t, counts in by_hand.items():
        c = row(curves, iteration=t)
        p05, p50, p95 = np.percentile(counts, [5, 50, 95])
        assert (c["p05"], c["p50"], c["p95"]) == pytest.approx((p05, p50, p95)), t
        assert c["runs"] == 3 and c["reachable_total"] == 3
        assert c["env"] == "dual_hallway" and c["env_id"] == "CARRT/DualHallway-v0"


def test_saturated_runs_stay_flat_and_unsaturated_ones_end_at_their_budget(tmp_path):
    # a saturated run that stopped at 100 (budget 400) and an unsaturated one with budget 200
    make_run(tmp_path, "dual_hallway", "rrt", 0, [0, 50, 100], budget=400)
    make_run(tmp_path, "dual_hallway", "rrt", 1, [0, 150], budget=200, reachable=3)
    curves = tables.aggregate([tmp_path], grid=5).curves
    assert row(curves, iteration=200)["runs"] == 2
    assert row(curves, iteration=200)["p50"] == 2.5  # median of 3 and 2
    late = row(curves, iteration=400)
    assert late["runs"] == 1 and late["p50"] == 3  # only the saturated run is known there


def test_grid_includes_every_budget(tmp_path):
    make_run(tmp_path, "dual_hallway", "rrt", 0, [0, 10], budget=1000, reachable=5)
    make_run(tmp_path, "dual_hallway", "weighted_rrt", 0, [0, 10], budget=700, reachable=5)
    curves = tables.aggregate([tmp_path], grid=4).curves
    grid = sorted(curves["iteration"].unique())
    assert grid == [0, 333, 667, 700, 1000]
    assert stats.make_grid([20000], 201).tolist() == list(range(0, 20001, 100))


def test_reduction_against_weighted_rrt_by_hand(tmp_path):
    for seed, sat in enumerate([1000, 2000, 3000]):
        make_run(tmp_path, "dual_hallway", "weighted_rrt", seed, saturating(sat), budget=5000)
    for seed, sat in enumerate([500, 1000, 1500]):
        make_run(tmp_path, "dual_hallway", "ca_rrt", seed, saturating(sat), budget=5000)
    make_run(tmp_path, "sideways", "ca_rrt", 0, saturating(100), budget=5000)  # no baseline
    summary = tables.aggregate([tmp_path]).summary
    assert row(summary, env="dual_hallway", planner="ca_rrt")[
        "sat_reduction_vs_weighted_rrt"
    ] == pytest.approx(1 - 1000 / 2000)
    assert math.isnan(
        row(summary, env="sideways", planner="ca_rrt")["sat_reduction_vs_weighted_rrt"]
    )
    # the paper's order: weighted_rrt before ca_rrt, dual_hallway before sideways
    assert summary[["env", "planner"]].values.tolist() == [
        ["dual_hallway", "weighted_rrt"],
        ["dual_hallway", "ca_rrt"],
        ["sideways", "ca_rrt"],
    ]


def test_bootstrap_ci_contains_the_true_difference_for_separated_data():
    rng = np.random.default_rng(7)
    fast = 1000 + rng.integers(-50, 50, 30)
    slow = 5000 + rng.integers(-50, 50, 30)
    out = stats.bootstrap_comparison(fast, slow)
    assert out["diff_ci_low"] <= -4000 <= out["diff_ci_high"]
    assert out["diff_ci_high"] - out["diff_ci_low"] < 200
    assert out["prob_a_first"] == 1.0 and out["prob_ci_low"] == 1.0
    assert out["reduction"] == pytest.approx(1 - np.median(fast) / np.median(slow))
    assert out["reduction_ci_low"] <= 0.8 <= out["reduction_ci_high"]
    assert stats.bootstrap_comparison(slow, fast)["prob_a_first"] == 0.0
    # fixed seed: the same intervals every time
    assert stats.bootstrap_comparison(fast, slow) == out
    # ties count half
    assert stats.probability_first(np.array([1.0, 2.0]), np.array([2.0])) == 0.75


def test_comparisons_against_weighted_rrt_name_their_runs(tmp_path):
    for seed in range(8):
        make_run(tmp_path, "dual_hallway", "weighted_rrt", seed, saturating(4000 + seed), 9000)
    for seed in range(6):
        make_run(tmp_path, "dual_hallway", "ca_rrt", seed, saturating(1000 + seed), 9000)
    make_run(tmp_path, "dual_hallway", "ca_rrt", 6, [0, 5], 9000, reachable=3)  # unsaturated
    a = tables.aggregate([tmp_path])
    c = row(a.comparisons, planner="ca_rrt", metric="saturation")
    assert (c["runs"], c["baseline_runs"], c["not_reached"]) == (7, 8, 1)
    assert c["censored_at"] == 9001 and c["median_censored"] == "none"
    assert c["p50"] == 1003 and c["baseline_p50"] == 4003.5
    assert c["diff_ci_low"] <= c["p50_diff"] == -3000.5 <= c["diff_ci_high"]
    # 6 of ca_rrt's 7 runs beat every weighted_rrt run; the unsaturated one beats none
    assert c["prob_first"] == pytest.approx(6 / 7)
    assert "weighted_rrt" not in a.comparisons["planner"].tolist()


def test_each_cloned_explorer_is_compared_with_its_explorer_pair_by_pair(tmp_path):
    """Does behaviour cloning help a strong explorer (issue #13): ca_frontier against frontier
    and ca_go_explore against go_explore, on the same instances, written to explorers.csv and
    summary.md and shown in the report."""
    from carrt.analysis import report, summary

    for seed in range(6):
        make_run(tmp_path, "dual_hallway", "frontier", seed, saturating(600 + 10 * seed), 9000)
        make_run(tmp_path, "dual_hallway", "ca_frontier", seed, saturating(400 + seed), 9000)
        make_run(tmp_path, "dual_hallway", "go_explore", seed, saturating(8000 - seed), 9000)
        make_run(tmp_path, "dual_hallway", "weighted_rrt", seed, saturating(5000 + seed), 9000)
    make_run(tmp_path, "dual_hallway", "ca_go_explore", 0, [0, 5], 9000, reachable=3)  # unsaturated
    for seed in range(1, 6):
        make_run(tmp_path, "dual_hallway", "ca_go_explore", seed, saturating(6000 + seed), 9000)
    a = tables.aggregate([tmp_path])
    frontier = row(a.explorers, planner="ca_frontier")
    assert frontier["baseline"] == "frontier" and frontier["paired"]
    assert frontier["p50"] == 402.5 and frontier["baseline_p50"] == 625
    assert frontier["reduction"] == pytest.approx(1 - 402.5 / 625)
    assert frontier["prob_first"] == 1.0
    go = row(a.explorers, planner="ca_go_explore")
    assert go["baseline"] == "go_explore" and go["not_reached"] == 1
    # instance 0: ca_go_explore never saturates, go_explore does: 5 of 6 pairs won
    assert go["prob_first"] == pytest.approx(5 / 6)
    # the comparisons with the baseline are left as they were
    assert set(a.comparisons["baseline"]) == {"weighted_rrt"}
    summary.write(a, tmp_path / "agg")
    text = (tmp_path / "agg" / "summary.md").read_text()
    assert "**ca_frontier** (6 runs) vs frontier (6 runs)" in text
    assert tables.read_csv(tmp_path / "agg" / tables.EXPLORERS_CSV).shape[0] == 2
    built = report.build(tmp_path / "agg", tmp_path / "none", tmp_path / "out", "cmd")
    reduction = f"{1 - 402.5 / 625:.0%}"
    assert f"| dual_hallway | ca_frontier vs frontier | 402.5 vs 625 | {reduction} [" in built
    # medians 6003.5 and 7997.5, as summary.md and the report write them alike
    assert "| dual_hallway | ca_go_explore vs go_explore | 6,003.5 vs 7,997.5 |" in built
    # half of a side unsaturated: its median averages the censoring value in, a bound
    for seed in range(3):
        make_run(tmp_path, "sideways", "frontier", seed, saturating(600 + seed), 9000)
        make_run(tmp_path, "sideways", "ca_frontier", seed, saturating(400 + seed), 9000)
    make_run(tmp_path, "sideways", "frontier", 3, [0, 5], 9000, reachable=3)
    make_run(tmp_path, "sideways", "ca_frontier", 3, [0, 5], 9000, reachable=3)
    make_run(tmp_path, "sideways", "frontier", 4, [0, 5], 9000, reachable=3)
    make_run(tmp_path, "sideways", "frontier", 5, [0, 5], 9000, reachable=3)
    for seed in (4, 5):
        make_run(tmp_path, "sideways", "ca_frontier", seed, saturating(450 + seed), 9000)
    summary.write(tables.aggregate([tmp_path]), tmp_path / "agg")
    built = report.build(tmp_path / "agg", tmp_path / "none", tmp_path / "out", "cmd")
    # frontier: 600, 601, 602 and three never (9001): median (602 + 9001) / 2, a bound
    assert "| sideways | ca_frontier vs frontier | 428 vs >=4,801.5 |" in built


def test_cascading_lock_door_first_locked_door_milestone(tmp_path):
    # reaches its 37th position at iteration 900 (room 1 holds 36), never saturates (74)
    found = [0] + list(range(1, 36)) + [900, 950]
    make_run(tmp_path, "cascading_lock_door", "weighted_rrt", 0, found, 2000, reachable=74)
    make_run(tmp_path, "cascading_lock_door", "weighted_rrt", 1, found[:36], 2000, reachable=74)
    s = row(tables.aggregate([tmp_path]).summary, planner="weighted_rrt")
    assert s["milestone"] == "first locked door" and s["milestone_position"] == 37
    assert s["reached"] == 1 and s["reached_share"] == 0.5
    # every percentile above the 0th interpolates towards the run that never got there
    assert s["milestone_p05"] == s["milestone_p50"] == math.inf
    assert stats.percentiles([900, math.inf], [0])[0] == 900
    assert s["saturated"] == 0


def test_incomplete_run_dir_is_skipped_and_named(tmp_path, capsys):
    make_run(tmp_path, "dual_hallway", "rrt", 0, [0, 10, 20])
    killed = tmp_path / "dual_hallway" / "rrt" / "seed=1"
    records.write_discoveries(killed / records.DISCOVERIES, [(0, 1, 1)])
    hydra_only = tmp_path / "dual_hallway" / "rrt" / "seed=2"
    (hydra_only / ".hydra").mkdir(parents=True)
    with pytest.warns(runs.IncompleteRunWarning, match="seed=1") as caught:
        a = tables.aggregate([tmp_path])
    assert "seed=2" in str(caught[0].message)
    assert len(a.runs) == 1 and a.skipped == [killed.resolve(), hydra_only.resolve()]
    result = main(capsys, tmp_path)
    assert result.returncode == 0, result.stderr
    assert str(killed.resolve()) in result.stderr and "Traceback" not in result.stderr


def test_future_or_foreign_schema_is_one_clear_error(tmp_path, capsys):
    make_run(tmp_path, "dual_hallway", "rrt", 0, [0, 10, 20])
    future = make_run(tmp_path, "dual_hallway", "rrt", 1, [0, 10, 20], schema="carrt.run/99")
    with pytest.raises(records.RecordError, match="newer"):
        tables.aggregate([tmp_path])
    result = cli(tmp_path, "--out", tmp_path / "out")
    assert result.returncode == 2
    assert str(future / records.RUN_JSON) in result.stderr and "newer" in result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()

    foreign = tmp_path / "foreign"
    make_run(foreign, "dual_hallway", "rrt", 0, [0, 10, 20], schema="someone.else/1")
    result = main(capsys, foreign)
    assert result.returncode == 2 and "not a carrt run record" in result.stderr


def test_no_runs_is_an_error_and_writes_nothing(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(runs.AggregateError, match=str(empty)):
        tables.aggregate([empty])
    result = main(capsys, empty)
    assert result.returncode == 2 and str(empty) in result.stderr
    assert "Traceback" not in result.stderr and list(empty.iterdir()) == []
    missing = main(capsys, tmp_path / "nowhere")
    assert missing.returncode == 2 and "nowhere" in missing.stderr
    assert main(capsys, empty, "--grid", "1").returncode == 2


def test_writes_the_files_atomically_without_touching_the_runs(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    for seed, sat in enumerate([300, 600, 900]):
        make_run(sweep, "dual_hallway", "weighted_rrt", seed, saturating(sat))
        make_run(sweep, "dual_hallway", "ca_rrt", seed, saturating(sat // 4))
    make_run(sweep, "dual_hallway", "rrt", 0, [0, 5], reachable=3)
    before = {p: p.read_bytes() for p in sweep.rglob("*") if p.is_file()}
    result = main(capsys, sweep)  # no --out: next to the inputs, in the first DIR
    assert result.returncode == 0, result.stderr
    for name in tables.OUTPUTS:
        assert (sweep / name).stat().st_size > 0
    assert {p: p.read_bytes() for p in before} == before
    assert not [p for p in sweep.rglob("*.tmp")]
    md = (sweep / tables.SUMMARY_MD).read_text()
    for text in ("5th pct", "95th pct", "median", "3 (3)", ">1,000", "75%", "ca_rrt** (3 runs)"):
        assert text in md, text
    assert "P(ca_rrt saturates first) = 1.00" in md
    summary = pd.read_csv(sweep / tables.SUMMARY_CSV)
    assert row(summary, planner="rrt")["sat_p50"] == math.inf
    assert row(summary, planner="ca_rrt")["sat_reduction_vs_weighted_rrt"] == pytest.approx(
        1 - 150 / 600
    )
    curves = pd.read_parquet(sweep / tables.CURVES)
    assert list(curves.columns) == tables.CURVE_COLUMNS
    # again into --out, from two dirs: the second run of the same output replaces it whole
    out = tmp_path / "out"
    result = main(
        capsys, sweep / "dual_hallway" / "ca_rrt", sweep / "dual_hallway" / "rrt", "--out", out
    )
    assert result.returncode == 0, result.stderr
    assert len(pd.read_csv(out / tables.SUMMARY_CSV)) == 2


def test_the_same_run_twice_counts_once(tmp_path):
    make_run(tmp_path / "a", "dual_hallway", "rrt", 0, [0, 10, 20])
    make_run(tmp_path / "b", "dual_hallway", "rrt", 0, [0, 10, 20])
    with pytest.warns(UserWarning, match="counted once"):
        a = tables.aggregate([tmp_path / "a", tmp_path / "b"])
    assert len(a.runs) == 1
    # overlapping dirs find each run dir once
    assert len(tables.aggregate([tmp_path / "a", tmp_path / "a" / "dual_hallway"]).runs) == 1


def test_inconsistent_discoveries_are_a_clear_error(tmp_path):
    run_dir = make_run(tmp_path, "dual_hallway", "rrt", 0, [0, 10, 20])
    records.write_discoveries(run_dir / records.DISCOVERIES, [(0, 0, 0)])
    with pytest.raises(records.RecordError, match="positions_found=3"):
        tables.aggregate([tmp_path])
    (run_dir / records.DISCOVERIES).unlink()
    with pytest.raises(records.RecordError, match="missing"):
        tables.aggregate([tmp_path])


def test_planners_keeps_the_runs_of_those_planners_only(tmp_path, capsys):
    """`--planners` (make paper): the paper's planners' runs, where a full sweep filed every
    planner's beside them; a planner with no runs is one line naming those there."""
    for planner in ("rrt", "weighted_rrt", "oracle"):
        for seed in range(3):
            make_run(tmp_path / "runs", "dual_hallway", planner, seed, saturating(100 + seed))
    kept = tables.aggregate([tmp_path / "runs"], planners=["rrt", "weighted_rrt"])
    assert sorted(set(kept.summary["planner"])) == ["rrt", "weighted_rrt"]
    assert len(kept.runs) == 6
    result = main(capsys, tmp_path / "runs", "--out", tmp_path / "out", "--planners", "rrt,ca_rrt")
    assert result.returncode == 2 and "ca_rrt" in result.stderr and "oracle" in result.stderr
    assert not (tmp_path / "out").exists()
