"""The benchmark's planners section, at a small budget: what it prints, and its rounds repeating
the same runs (it raises if a round's records differ from the first's)."""

from __future__ import annotations

from pathlib import Path

import yaml

from carrt.bench import _planner_configs, bench_planners

ROOT = Path(__file__).resolve().parent.parent


def test_the_planners_section_repeats_its_rounds_and_prints_every_planner(capsys):
    bench_planners(budget=300, rounds=2)
    out = capsys.readouterr().out
    assert "the least of 2 rounds" in out
    for name in _planner_configs():
        assert f"\n  {name} " in out
    assert "a run's slowest round took" in out
    assert "the slowest, " in out


def test_the_atari_sweep_section_prints_every_game_and_planner_and_the_total(capsys):
    from carrt.bench import bench_atari_sweep

    bench_atari_sweep(iterations=20)
    out = capsys.readouterr().out
    sweep = yaml.safe_load((ROOT / "experiments/figure/atari.yaml").read_text())
    planners = sweep["hydra"]["sweeper"]["params"]["planner"].split(",")
    for game in ("MontezumaRevenge", "Venture", "PrivateEye"):
        for planner in planners:
            assert f"  {game} {planner} " in out, out
    pairs = 3 * len(planners)
    assert out.count("x ALE's 4 frames") == pairs
    assert f"the sweep: {pairs} (game, planner) pairs x 10 seeds x 40000 iterations:" in out
    assert "an hour holds" in out
