"""The analysis of runs without ground truth (Atari, carrt.games): the game tables, summary.md's
part, REPORT.md's section "Real games" and a figure per game, on hand-made records checked by
hand; beside minigrid runs, whose outputs do not move; and one small real sweep of
experiments/figure/atari.yaml through carrt's launcher, through to its report."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from carrt import records
from carrt.analysis import games, report, summary, tables
from carrt.analysis.figures import game_figure, planner_colors, write_figures
from carrt.analysis.runs import read_run

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from helpers import row, write_record  # noqa: E402
from test_aggregate import make_run  # noqa: E402

FRAMESKIP = 4


def make_game_run(
    root: Path,
    game: str,
    planner: str,
    seed: int,
    cells_at: list[int],
    rooms_at: list[int] | None = None,
    budget: int = 1000,
    seeding: int = 0,
    cell: str = "room",
    variant: str = "",
    iterations: int | None = None,
) -> Path:
    """A complete run dir of an Atari game, as carrt.run writes it: a cell found at each
    iteration of `cells_at` (0: the start, or the seeding), a room first reached at each env
    step of `rooms_at` (None: a game without rooms), `seeding` env steps before the first
    iteration."""
    run_dir = root / game / planner / f"seed={seed}"
    rows = [(it, (k, 0)) for k, it in enumerate(sorted(cells_at))]
    records.write_cells(run_dir / records.DISCOVERIES, rows, [[0] * it for it, _ in rows])
    iterations = budget if iterations is None else iterations  # fewer: it ended on its own
    env_steps = iterations + seeding
    return write_record(
        run_dir,
        "atari",
        f"ALE/{game}-v5",
        planner,
        seed,
        budget,
        found=len(cells_at),
        seeded=sum(1 for it in cells_at if it == 0),
        variant=variant,
        reachable_total=None,
        saturated_at=None,
        iterations=iterations,
        env_steps=env_steps,
        wall_s=1.0 + seed,
        peak_rss_mb=90.0,
        config_hash=f"{game}-{planner}-{seed}-{budget}-{variant}",
        config={"env": {"name": "atari", "game": game, "frameskip": FRAMESKIP}},
        game={
            "game": game,
            "cell": cell,
            "frames": FRAMESKIP * env_steps,
            "cells_found": len(cells_at),
            "rooms_found": None if rooms_at is None else len(rooms_at),
            "rooms": [[k, step] for k, step in enumerate(rooms_at or [])],
            "best_score": 100.0 * seed,
            "lives_lost": 3 + seed,
        },
    )


def sweep(root: Path, with_method: bool = True) -> Path:
    """Venture (rooms) with weighted RRT, RRT and (optionally) CA-RRT, and Freeway (no rooms)
    with weighted RRT, over 4 seeds (16 runs), budget 1000 iterations = 4000 frames. On Venture
    CA-RRT's runs find two more cells than weighted RRT's within the same frames on every seed,
    and one more past them: its 50 steps of seeding push its last find beyond the frame
    budget."""
    for seed in range(4):
        base = [0, 100, 300 + 50 * seed, 900]
        make_game_run(root, "Venture", "weighted_rrt", seed, base, rooms_at=[0, 400 + 100 * seed])
        make_game_run(root, "Venture", "rrt", seed, [0, 200], rooms_at=[0])
        if with_method:
            # found at iterations 0 (the rollouts), 10, 20, 100, 300 + 50 seed, 600 and 960:
            # 960 + 50 seeding steps lie past 1000 steps, beyond the frame budget
            cells = [0, 10, 20, *base[1:3], 600, 960]
            rooms = [0, 50, 300]
            make_game_run(root, "Venture", "ca_rrt", seed, cells, rooms_at=rooms, seeding=50)
        make_game_run(root, "Freeway", "weighted_rrt", seed, [0, 500], cell="downscaled")
    return root


def test_cells_and_rooms_within_the_frames_by_hand(tmp_path):
    agg = tables.aggregate([sweep(tmp_path)])
    assert agg.runs.empty and agg.curves.empty and agg.has_games and not agg.has_minigrid
    s = agg.game_summary
    budget = row(s, env_id="ALE/Venture-v5", planner="weighted_rrt", share=1.0)
    assert budget["frames"] == budget["frame_budget"] == 4000 and budget["budget"] == 1000
    assert budget["runs"] == 4 and budget["instances"] == 4
    assert budget["cells_p50"] == 4 and budget["cells_p05"] == 4 and budget["rooms_p50"] == 2
    # at half the budget (2,000 frames = iteration 500): 0, 100 and 300 + 50 seed found (all)
    half = row(s, env_id="ALE/Venture-v5", planner="weighted_rrt", share=0.5)
    assert half["frames"] == 2000 and half["cells_p50"] == 3
    # a room at step 400 + 100 seed (1,600-2,800 frames): reached by seeds 0-1 at 2,000 frames
    assert half["rooms_p50"] == 1.5 and half["rooms_p05"] == pytest.approx(1.0)
    assert half["rooms_p95"] == pytest.approx(2.0)
    quarter = row(s, env_id="ALE/Venture-v5", planner="weighted_rrt", share=0.25)
    assert quarter["frames"] == 1000 and quarter["cells_p50"] == 2  # iterations 0 and 100
    assert budget["best_score_p50"] == 150 and budget["lives_lost_p50"] == 4.5
    assert budget["run_frames_p50"] == 4000 and budget["wall_s_p50"] == 2.5
    # CA-RRT's seeding is charged first: its cell at iteration 960 is at frame 4 * 1010
    ca = row(s, env_id="ALE/Venture-v5", planner="ca_rrt", share=1.0)
    assert ca["cells_p50"] == 6 and ca["run_frames_p50"] == 4200
    runs = agg.game_runs
    one = row(runs, planner="ca_rrt", seed=0)
    assert one["cells_at_budget"] == 6 and one["cells_found"] == 7 and one["frames"] == 4200
    assert row(runs, planner="weighted_rrt", seed=2, game="Venture")["rooms_at_budget"] == 2


def test_cell_frames_charge_the_seeding_first(tmp_path):
    run = read_run(make_game_run(tmp_path, "Venture", "ca_rrt", 0, [0, 5, 7], [0, 3], seeding=50))
    assert run.frameskip == 4 and run.frames == 4 * 1050 and run.frame_budget == 4000
    assert run.cell_frames.tolist() == [200, 220, 228]
    assert run.room_frames.tolist() == [0, 12]  # the game's own step counter: exact
    found = tables.found_by(run, "cells", np.array([0, 200, 219, 4200, 4201]))
    assert found[:4].tolist() == [0, 1, 1, 3] and np.isnan(found[4])  # beyond its frames


def test_a_run_that_ended_on_its_own_is_known_up_to_its_budget(tmp_path):
    """A run that stopped before its budget (Frontier with every pair tried) found all it would
    have: its counts hold at every frame of its budget, as a saturated minigrid run's do; a run
    cut by its budget is known only up to the frames it played."""
    done = read_run(make_game_run(tmp_path, "Venture", "frontier", 0, [0, 5, 7], iterations=400))
    assert done.frames == 4 * 400 < done.known_frames == done.frame_budget == 4000
    found = tables.found_by(done, "cells", np.array([0, 1600, 4000, 4001]))
    assert found[:3].tolist() == [1, 3, 3] and np.isnan(found[3])
    seeded = make_game_run(tmp_path / "s", "Venture", "ca_frontier", 0, [0, 9], iterations=10)
    assert read_run(seeded).known_frames == 4000  # (no seeding: its budget's frames)
    for seed in range(1, 3):
        make_game_run(tmp_path, "Venture", "frontier", seed, [0, 5], iterations=300)
    s = tables.aggregate([tmp_path / "Venture"]).game_summary
    whole = row(s, planner="frontier", share=1.0)
    assert whole["runs"] == 3 and whole["cells_p50"] == 2 and whole["run_frames_p50"] == 1200


def test_a_game_without_rooms_counts_cells_only(tmp_path):
    agg = tables.aggregate([sweep(tmp_path)])
    freeway = agg.game_curves[agg.game_curves["env_id"] == "ALE/Freeway-v5"]
    assert set(freeway["measure"]) == {"cells"}
    s = row(agg.game_summary, env_id="ALE/Freeway-v5", share=1.0)
    assert np.isnan(s["rooms_p50"]) and s["cells_p50"] == 2
    part = agg.game_summary[agg.game_summary["env_id"] == "ALE/Freeway-v5"]
    header = games.coverage_table(part)[0]
    assert "cells in 4,000 frames" in header and "rooms" not in header


def test_curves_are_percentiles_against_frames(tmp_path):
    agg = tables.aggregate([sweep(tmp_path)], grid=11)
    c = agg.game_curves
    wr = c[(c["env_id"] == "ALE/Venture-v5") & (c["planner"] == "weighted_rrt")]
    cells = wr[wr["measure"] == "cells"].set_index("frames")
    # every checkpoint is on the grid, the frame budget last
    assert {1000, 2000, 4000} <= set(cells.index) and cells.index.max() == 4000
    assert cells.loc[0, "p50"] == 1 and cells.loc[4000, "p50"] == 4
    assert (cells["runs"] == 4).all()
    rooms = wr[wr["measure"] == "rooms"].set_index("frames")
    assert rooms.loc[2000, "p50"] == 1.5
    assert (cells["p05"] <= cells["p50"]).all() and (cells["p50"] <= cells["p95"]).all()
    # the same frames for every planner of a game, CA-RRT's extra frames of seeding included
    ca = c[(c["env_id"] == "ALE/Venture-v5") & (c["planner"] == "ca_rrt")]
    assert ca["frames"].max() == 4000


def test_the_method_against_the_baseline_is_paired_by_instance(tmp_path):
    agg = tables.aggregate([sweep(tmp_path)])
    comps = agg.game_comparisons
    cells = row(comps, planner="ca_rrt", measure="cells")
    assert cells["baseline"] == "weighted_rrt" and bool(cells["paired"])
    assert cells["frames"] == 4000 and cells["runs"] == cells["baseline_runs"] == 4
    # two more on every instance: a difference of exactly 2, 50% more, always more
    assert cells["p50"] == 6 and cells["baseline_p50"] == 4 and cells["p50_diff"] == 2
    assert cells["diff_ci_low"] == cells["diff_ci_high"] == 2
    assert cells["gain"] == pytest.approx(0.5) and cells["prob_more"] == 1.0
    assert cells["prob_ci_low"] == cells["prob_ci_high"] == 1.0
    rooms = row(comps, planner="ca_rrt", measure="rooms")
    assert rooms["p50"] == 3 and rooms["baseline_p50"] == 2 and rooms["prob_more"] == 1.0
    # rrt finds fewer: P(more) 0, a negative gain
    rrt = row(comps, planner="rrt", measure="cells")
    assert rrt["p50_diff"] == -2 and rrt["prob_more"] == 0.0 and rrt["gain"] == pytest.approx(-0.5)
    # Freeway has no second planner and no rooms: nothing to compare
    assert not (comps["env_id"] == "ALE/Freeway-v5").any()


def test_minigrid_outputs_do_not_move_beside_games(tmp_path):
    """A minigrid sweep aggregated with Atari runs beside it gives the minigrid frames, files
    and summary.md it gives alone; the games' part follows."""
    alone, both = tmp_path / "alone", tmp_path / "both"
    for root in (alone, both):
        for seed in range(3):
            make_run(root, "dual_hallway", "weighted_rrt", seed, [0, 100 + seed, 300], budget=500)
            make_run(root, "dual_hallway", "ca_rrt", seed, [0, 50, 200 + seed], budget=500)
    sweep(both / "atari")
    a, b = tables.aggregate([alone]), tables.aggregate([both])
    for name in ("curves", "summary", "comparisons", "explorers"):
        x, y = getattr(a, name), getattr(b, name)
        pd.testing.assert_frame_equal(
            x.drop(columns=["run_dir"], errors="ignore"),
            y.drop(columns=["run_dir"], errors="ignore"),
        )
    assert not a.has_games and b.has_games
    text_a, text_b = summary.document(a, "cmd"), summary.document(b, "cmd")
    assert text_b.startswith(text_a) and "# Games without ground truth (16 runs)" in text_b
    assert "## Venture (`ALE/Venture-v5`), cell room" in text_b
    written = summary.write(b, tmp_path / "agg")
    names = {p.name for p in written}
    assert set(tables.OUTPUTS) | set(tables.GAME_OUTPUTS) == names
    assert (tmp_path / "agg" / tables.SUMMARY_CSV).read_text() == a.summary.to_csv(index=False)


def test_an_aggregate_dir_holds_the_kinds_it_was_given(tmp_path):
    """Games alone write the games' files and remove a minigrid aggregate's left in the dir,
    and the other way round: the dir is the aggregate of the runs given."""
    out = tmp_path / "agg"
    for seed in range(2):
        make_run(tmp_path / "mg", "dual_hallway", "weighted_rrt", seed, [0, 10, 20], budget=100)
    summary.write(tables.aggregate([tmp_path / "mg"]), out)
    assert (out / tables.SUMMARY_CSV).exists() and not (out / tables.GAME_SUMMARY_CSV).exists()
    written = summary.write(tables.aggregate([sweep(tmp_path / "atari")]), out)
    assert {p.name for p in written} == {*tables.GAME_OUTPUTS, tables.SUMMARY_MD}
    assert not any((out / name).exists() for name in tables.OUTPUTS if name != tables.SUMMARY_MD)
    text = (out / tables.SUMMARY_MD).read_text()
    assert text.startswith("# carrt aggregate\n\nMade by `python -m carrt.aggregate` from 16 runs")
    summary.write(tables.aggregate([tmp_path / "mg"]), out)
    assert not any((out / name).exists() for name in tables.GAME_OUTPUTS)


def test_from_the_written_aggregate_the_same_tables(tmp_path):
    agg = tables.aggregate([sweep(tmp_path / "runs")])
    summary.write(agg, tmp_path / "agg")
    back = tables.load([tmp_path / "agg"], from_aggregate=True)
    assert back.curves.empty and not back.game_curves.empty
    pd.testing.assert_frame_equal(back.game_curves, agg.game_curves)
    assert len(back.game_summary) == len(agg.game_summary)
    assert list(back.game_comparisons["planner"]) == list(agg.game_comparisons["planner"])


def test_the_report_section_renders_each_game(tmp_path):
    agg = tables.aggregate([sweep(tmp_path / "runs")])
    summary.write(agg, tmp_path / "agg")
    figures = tmp_path / "figures"
    paths = write_figures(agg, figures)
    assert sorted(p.name for p in paths) == [
        "atari_Freeway.pdf",
        "atari_Freeway.png",
        "atari_Venture.pdf",
        "atari_Venture.png",
    ]
    lines = games.section(tmp_path / "agg", figures, tmp_path / "out")
    text = "\n".join(lines)
    assert lines[0] == "## Real games"
    assert "16 runs on 2 Atari 2600 games" in text
    assert (
        "### Venture (`ALE/Venture-v5`), cell room: frame budget 4,000 (1,000 iterations)" in text
    )
    assert "### Freeway (`ALE/Freeway-v5`), cell downscaled" in text
    table = [line for line in lines if line.startswith("| ca_rrt |")]
    # runs, rooms at the three checkpoints, cells at them, best score, lives lost, frames
    assert table == [
        "| ca_rrt | 4 | 2 [2, 2] | 3 [3, 3] | 3 [3, 3] | 4 [4, 4] | 5 [5, 5] | 6 [6, 6] | 150 "
        "| 4.5 | 4,200 |"
    ]
    at = lines.index(table[0])
    header = next(line for line in lines[at::-1] if line.startswith("| planner |"))
    assert header.startswith("| planner | runs | rooms in 1,000 frames | rooms in 2,000 frames |")
    assert "CA-RRT against weighted RRT (95% bootstrap CIs):" in text
    ca = [line for line in lines if line.startswith("- **ca_rrt** vs weighted_rrt, cells")]
    assert ca == [
        "- **ca_rrt** vs weighted_rrt, cells in 4,000 frames (4 runs and 4, paired by instance): "
        "medians 6 and 4, difference +2 [+2, +2], 50% more [50%, 50%]; P(ca_rrt finds more) = "
        "1.00 [1.00, 1.00]"
    ]
    assert "- **rrt** vs weighted_rrt, rooms" in text
    # Freeway: weighted RRT alone, so the section says why there is no comparison
    assert (
        "no comparison on Freeway yet, CA-RRT has no runs on it (planners run: weighted_rrt)"
        in text
    )
    assert "![Venture](figures/atari_Venture.png)" in text
    assert (tmp_path / "out" / "figures" / "atari_Venture.png").exists()


def test_without_ca_rrt_the_section_says_so(tmp_path):
    summary.write(tables.aggregate([sweep(tmp_path / "runs", with_method=False)]), tmp_path / "agg")
    text = "\n".join(games.section(tmp_path / "agg", tmp_path / "none", tmp_path / "out"))
    assert "no comparison on Venture yet, CA-RRT has no runs on it (planners run: rrt, " in text
    assert "- **rrt** vs weighted_rrt, cells" in text and "![" not in text


def test_a_games_only_report_and_a_report_of_both(tmp_path):
    agg = tables.aggregate([sweep(tmp_path / "runs")])
    summary.write(agg, tmp_path / "agg")
    none, out = tmp_path / "none", tmp_path / "out"
    text = report.build(tmp_path / "agg", none, out, "cmd", tmp_path / "runs")
    assert text.startswith("# Real games report\n") and "## What it was made from" in text
    assert "\n## Real games\n" in text and "## Claims" not in text
    # beside minigrid runs: the reproduction report as it is alone, with this section added
    # before the last
    mg = tmp_path / "mg"
    for seed in range(3):
        make_run(mg, "dual_hallway", "weighted_rrt", seed, [0, 100 + seed, 300], budget=500)
        make_run(mg, "dual_hallway", "ca_rrt", seed, [0, 50, 200 + seed], budget=500)
    summary.write(tables.aggregate([mg]), tmp_path / "alone")
    alone = report.build(tmp_path / "alone", none, out, "cmd", mg)
    summary.write(tables.aggregate([mg, tmp_path / "runs"]), tmp_path / "both")
    both = report.build(tmp_path / "both", none, out, "cmd", mg)
    section = "\n".join(games.section(tmp_path / "both", none, out))
    last = "## Where and why we differ"
    before, after = alone.replace(str(tmp_path / "alone"), str(tmp_path / "both")).split(last)
    assert both == before + section + "\n" + last + after


def test_a_games_figure_has_a_panel_per_measure(tmp_path):
    agg = tables.aggregate([sweep(tmp_path)])
    colors = planner_colors(sorted(agg.game_curves["planner"].unique()))
    c = agg.game_curves
    venture = game_figure(c[c["env_id"] == "ALE/Venture-v5"], colors)
    freeway = game_figure(c[c["env_id"] == "ALE/Freeway-v5"], colors)
    axes = [ax for ax in venture.axes if ax.get_ylabel()]
    assert [ax.get_ylabel() for ax in axes] == ["rooms found", "cells found"]
    assert [ax.get_ylabel() for ax in freeway.axes if ax.get_ylabel()] == ["cells found"]
    for ax in axes:
        # a band and a median line per planner, in its colour, to the frame budget
        assert len(ax.lines) == 3 and len(ax.collections) == 3
        assert ax.get_xlim() == (0, 4000)
        ca = next(line for line in ax.lines if line.get_label().startswith("ca_rrt"))
        assert ca.get_label() == "ca_rrt (n=4)" and ca.get_color() == colors["ca_rrt"]
    assert venture.get_suptitle().startswith("Venture (cell room): median line")


def test_the_command_lines_on_games(tmp_path, capsys):
    from carrt.aggregate import main as aggregate_main
    from carrt.figures import main as figures_main
    from carrt.report import main as report_main

    runs = sweep(tmp_path / "runs")
    agg, figs = tmp_path / "agg", tmp_path / "figs"
    assert aggregate_main([str(runs), "--out", str(agg)]) == 0
    out = capsys.readouterr().out
    assert (
        "# Games without ground truth (16 runs)" in out
        and f"wrote {agg / 'games_summary.csv'}" in out
    )
    assert figures_main([str(agg), "--from-aggregate", "--out", str(figs)]) == 0
    assert (figs / "atari_Venture.png").exists() and not (figs / "all_envs.png").exists()
    assert (
        report_main([str(agg), "--out", str(agg), "--figures", str(figs), "--runs", str(runs)]) == 0
    )
    text = (agg / "REPORT.md").read_text()
    assert "## Real games" in text and "![Venture](figures/atari_Venture.png)" in text
    assert "warning" not in capsys.readouterr().err
    # figures looked for where none were drawn: the report shows none, and says why
    nowhere, elsewhere = tmp_path / "nowhere", tmp_path / "elsewhere"
    assert report_main([str(agg), "--out", str(elsewhere), "--figures", str(nowhere)]) == 0
    assert "![" not in (elsewhere / "REPORT.md").read_text()
    err = capsys.readouterr().err
    assert f"warning: no figures dir {nowhere}" in err and "--figures DIR" in err
    assert report_main([str(tmp_path / "nothing"), "--out", str(tmp_path)]) == 2
    assert "games_summary.csv" in capsys.readouterr().err


def sweep_params(name: str) -> dict:
    """experiments/figure/<name>.yaml's swept parameters."""
    text = (ROOT / "experiments" / "figure" / f"{name}.yaml").read_text()
    return yaml.safe_load(text)["hydra"]["sweeper"]["params"]


def test_the_atari_experiment_sweeps_through_the_launcher(tmp_path):
    """experiments/figure/atari.yaml and atari_montezuma.yaml as `make atari` runs them, at a
    tiny budget: every game and planner of them through carrt's launcher, then the aggregate,
    the figures and the report, CA-RRT against weighted RRT on Montezuma in it; the same
    command again runs nothing."""
    command = [sys.executable, "-m", "carrt.paper_sweeps", "atari", "atari_montezuma"]
    command += ["seed=range(2)", "budget=40", "scale=atari-test", "hydra.launcher.n_jobs=2"]
    command += [f"hydra.sweep.dir={tmp_path}/runs"]
    planners = set(sweep_params("atari")["planner"].split(","))
    montezuma_only = set(sweep_params("atari_montezuma")["planner"].split(","))
    jobs = 3 * len(planners) * 2  # games x planners x seeds
    proc = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert f" {jobs} ran, 0 failed" in proc.stdout, proc.stdout[-2000:]
    assert f" {len(montezuma_only) * 2} ran, 0 failed" in proc.stdout, proc.stdout[-2000:]
    dirs = sorted(
        p.parent.relative_to(tmp_path / "runs") for p in tmp_path.glob("runs/**/run.json")
    )
    games_run = {d.parts[0] for d in dirs}
    assert games_run == {"MontezumaRevenge", "Venture", "PrivateEye"}
    assert len(dirs) == jobs + len(montezuma_only) * 2
    agg = tables.aggregate([tmp_path / "runs"])
    s = agg.game_summary[agg.game_summary["share"] == 1]
    everywhere = s[s["game"] != "MontezumaRevenge"]
    assert set(everywhere["planner"]) == planners >= {"rrt", "weighted_rrt"}
    assert set(s[s["game"] == "MontezumaRevenge"]["planner"]) == planners | montezuma_only
    assert (s["frames"] == 160).all() and (s["runs"] == 2).all() and (s["rooms_p50"] >= 1).all()
    plain, seeded = s[~s["planner"].isin(montezuma_only)], s[s["planner"].isin(montezuma_only)]
    assert (plain["cells_p50"] >= 1).all()
    # a seeder's steps (CA-RRT's rollouts, HS-RRT's demonstration) are charged first: its runs
    # play more frames than the budget they are measured within
    assert (seeded["run_frames_p50"] > 160).all()
    assert set(s["cell"]) == {"montezuma", "room"}
    c = agg.game_comparisons
    mine = c[(c["planner"] == "ca_rrt") & (c["baseline"] == "weighted_rrt")]
    # rooms and cells within weighted RRT's frames, CA-RRT's rollouts charged first
    assert list(mine["measure"]) == ["rooms", "cells"] and (mine["frames"] == 160).all()
    assert mine["paired"].all() and (mine["runs"] == 2).all()
    summary.write(agg, tmp_path / "agg")
    paths = write_figures(agg, tmp_path / "figs")
    assert {p.name for p in paths} >= {"atari_MontezumaRevenge.png", "atari_PrivateEye.png"}
    text = report.build(
        tmp_path / "agg", tmp_path / "figs", tmp_path / "out", "cmd", tmp_path / "runs"
    )
    montezuma = text.split("### MontezumaRevenge (`ALE/MontezumaRevenge-v5`), cell montezuma")[1]
    montezuma = montezuma.split("\n### ")[0]
    assert "CA-RRT against weighted RRT (95% bootstrap CIs):" in montezuma
    for measure in ("rooms", "cells"):
        assert f"- **ca_rrt** vs weighted_rrt, {measure} in 160 frames (2 runs and 2, paired" in (
            montezuma
        )
    assert "\n| ca_rrt | 2 |" in montezuma and "\n| hs_rrt | 2 |" in montezuma
    assert "no comparison on Venture yet, CA-RRT has no runs on it" in text
    again = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr[-2000:]
    assert again.stdout.count(" 0 ran, 0 failed") == 2, again.stdout[-2000:]


def test_the_montezuma_sweep_is_atari_s_montezuma_with_its_demonstration():
    """experiments/figure/atari_montezuma.yaml: Montezuma alone, with its demonstration and the
    cloned network over frames, at atari.yaml's seeds and budget and in its dirs' layout, so
    that its runs pair by seed with atari.yaml's weighted RRT."""
    from hydra import compose, initialize_config_dir

    def make(figure, *overrides):
        with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
            return compose(
                config_name="config",
                overrides=[f"+figure={figure}", "scale=smoke", *overrides],
                return_hydra_config=True,
            )

    atari, mine = make("atari"), make("atari_montezuma")
    params = mine.hydra.sweeper.params
    assert params["+atari_game"] == "montezuma"
    assert set(params.planner.split(",")) == {"ca_rrt", "ca_go_explore", "ca_frontier", "hs_rrt"}
    assert params.seed == atari.hydra.sweeper.params.seed and mine.budget == atari.budget
    assert mine.hydra.sweep.dir == "outputs/experiments/smoke/atari_montezuma"
    ca = make("atari_montezuma", "+atari_game=montezuma", "planner=ca_rrt")
    weighted = make("atari", "+atari_game=montezuma", "planner=weighted_rrt")
    assert ca.demo.name == "montezuma" and ca.bc.name == "cnn_atari"
    assert ca.env == weighted.env and ca.cell == weighted.cell and ca.weights == weighted.weights
    assert ca.instance == weighted.instance == 0 and ca.variant == weighted.variant == ""
    assert ca.hydra.sweep.subdir == "MontezumaRevenge/ca_rrt/seed=0"


def test_the_atari_experiment_is_its_games_over_the_shared_base():
    """experiments/figure/atari.yaml: env=atari, its games each with its cell, the hand weights
    over 18 actions, the fixed dirs `make` resumes, and the Makefile's full scale is its own."""
    import re

    from hydra import compose, initialize_config_dir

    def make(*overrides):
        with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
            return compose(
                config_name="config",
                overrides=["+figure=atari", "scale=smoke", *overrides],
                return_hydra_config=True,
            )

    cfg = make()
    assert cfg.env.name == "atari" and cfg.weights.name == "atari" and cfg.figure == "atari"
    assert cfg.hydra.sweep.dir == "outputs/experiments/smoke/atari"
    params = cfg.hydra.sweeper.params
    games_swept = params["+atari_game"].split(",")
    assert games_swept == ["montezuma", "venture", "private_eye"]
    seen = {}
    for name in games_swept:
        c = make(f"+atari_game={name}", "planner=weighted_rrt")
        seen[c.env.game] = c.cell.kind
        assert c.hydra.sweep.subdir == f"{c.env.game}/weighted_rrt/seed=0"
    assert seen == {"MontezumaRevenge": "montezuma", "Venture": "room", "PrivateEye": "room"}
    for name, game in (("pitfall", "Pitfall"), ("freeway", "Freeway")):
        c = make(f"+atari_game={name}")
        assert c.env.game == game and c.cell.kind == "downscaled"
    makefile = (ROOT / "Makefile").read_text()
    budget = re.search(r"^ATARI_BUDGET_full := (\d+)$", makefile, re.M).group(1)
    seeds = re.search(r"^ATARI_SEEDS_full := (.+)$", makefile, re.M).group(1)
    assert int(budget) == cfg.budget and seeds == params.seed
    assert re.search(r"^ATARI_BUDGET_smoke := \d+$", makefile, re.M)
