"""The benchmark's planners section, at a small budget: what it prints, and its rounds repeating
the same runs (it raises if a round's records differ from the first's)."""

from __future__ import annotations

from carrt.bench import _planner_configs, bench_planners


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
    for game in ("MontezumaRevenge", "Venture", "PrivateEye"):
        for planner in ("rrt", "weighted_rrt"):
            assert f"  {game} {planner} " in out, out
    assert out.count("x ALE's 4 frames") == 6
    assert "the sweep: 6 (game, planner) pairs x 10 seeds x 40000 iterations:" in out
    assert "an hour holds" in out
