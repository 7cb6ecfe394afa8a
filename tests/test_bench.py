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
