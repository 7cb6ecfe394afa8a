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
    from carrt.bench import ATARI_SWEEPS, bench_atari_sweep

    bench_atari_sweep(iterations=20)
    out = capsys.readouterr().out
    pairs = 0
    for name in ATARI_SWEEPS:
        params = yaml.safe_load((ROOT / f"experiments/figure/{name}.yaml").read_text())
        params = params["hydra"]["sweeper"]["params"]
        games = {"montezuma": "MontezumaRevenge", "venture": "Venture", "private_eye": "PrivateEye"}
        for game in params["+atari_game"].split(","):
            for planner in params["planner"].split(","):
                assert f"  {games[game]} {planner} " in out, out
                pairs += 1
    assert "  MontezumaRevenge ca_rrt " in out and "  Venture weighted_rrt " in out
    assert out.count("x ALE's 4 frames") == pairs
    assert f"the sweep: {pairs} (game, planner) pairs x 10 seeds x 40000 iterations:" in out
    assert "an hour holds" in out


def test_the_atari_sweeps_benched_are_the_ones_make_atari_runs():
    import re

    from carrt.bench import ATARI_SWEEPS

    makefile = (ROOT / "Makefile").read_text()
    assert re.search(r"^ATARI := (.+)$", makefile, re.M).group(1).split() == list(ATARI_SWEEPS)
