"""The reference scripts' presets of Go-Explore (conf/planner/go_explore_ref_*.yaml): their
values are the scripts' flags, their selection weights the reference selector's formula, their
counting the reference's bookkeeping (uber-research/go-explore, robustified/goexplore_py)."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import hydra
import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from carrt.planners import GoExplore, Problem
from carrt.planners.priors import FixedPrior

ROOT = Path(__file__).resolve().parents[1]
MODELS = tempfile.mkdtemp(prefix="carrt-test-models-")
PRESETS = ("go_explore_ref_montezuma", "go_explore_ref_pitfall", "go_explore_ref_downscaled")


def settings(planner: str) -> dict:
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose(
            config_name="config",
            overrides=["progress=false", f"models_dir={MODELS}", f"planner={planner}"],
        )
    return OmegaConf.to_container(cfg.planner, resolve=True)


def preset(planner: str, **changes) -> GoExplore:
    return hydra.utils.instantiate({**settings(planner), **changes}, _convert_="all")


# Each script's flags (phase1_montezuma.sh 17, phase1_pitfall.sh 17, phase1_downscaled.sh 18),
# over main.py's defaults: seen/chosen/chosen-since-new weight 0 power 0.5, horiz/vert/low/high
# score 0, low_level_weight 1, batch_size 100 (main.py 552, 582-596)
SCRIPTS = {
    "go_explore_ref_montezuma": dict(
        seen=[1.0, 0.5],
        chosen=[0.0, 0.5],
        chosen_since_new=[0.0, 0.5],
        neighbour_weight=0.1,
        vertical_weight=0.0,
        high_score_weight=1.0,
        low_score_weight=0.0,
        low_level_weight=0.1,
    ),  # fmt: skip
    "go_explore_ref_pitfall": dict(
        seen=[1.0, 0.5],
        chosen=[0.0, 0.5],
        chosen_since_new=[0.0, 0.5],
        neighbour_weight=0.0,
        vertical_weight=0.0,
        high_score_weight=0.0,
        low_score_weight=0.0,
        low_level_weight=1.0,
    ),  # fmt: skip
    "go_explore_ref_downscaled": dict(
        seen=[1.0, 0.5],
        chosen=[0.0, 0.5],
        chosen_since_new=[0.0, 0.5],
        neighbour_weight=0.0,
        vertical_weight=0.0,
        high_score_weight=0.0,
        low_score_weight=0.0,
        low_level_weight=1.0,
    ),  # fmt: skip
}
# every script: --reset_cell_on_update, batches of 100, the reference's bookkeeping and DONE
# cell, the reward along the path as the score, no door term (ours)
EVERY_SCRIPT = dict(
    reset_on_update=True, batch=100, counting="reference", done_cell=True, score="reward",
    door_weight=0.0,
)  # fmt: skip


@pytest.mark.parametrize("planner", PRESETS)
def test_each_preset_holds_its_scripts_flags_over_main_pys_defaults(planner):
    got = settings(planner)
    for key, value in {**SCRIPTS[planner], **EVERY_SCRIPT}.items():
        assert got[key] == value, key
    # the domain-knowledge cells hold the level, as Montezuma's and Pitfall's do (main.py
    # 103-116); the downscaled one is a frame, which shows every lock
    assert (got["cell"], got["level_in_cell"]) == (
        ("frame", False) if planner.endswith("downscaled") else ("domain", True)
    )
    text = (ROOT / "conf" / "planner" / f"{planner}.yaml").read_text()
    script = {"montezuma": "phase1_montezuma.sh 17", "pitfall": "phase1_pitfall.sh 17"}.get(
        planner.rsplit("_", 1)[1], "phase1_downscaled.sh 18"
    )
    assert script in text


# A hand-built archive of four cells on a grid (x right, y down), carrying nothing unless said:
#   A (1, 1), level 0: seen 3, chosen 2, chosen since new 1
#   B (2, 1), level 0: seen 1, chosen 0, chosen since new 0
#   C (1, 1), level 0, carrying a key: seen 8, chosen 1, chosen since new 0
#   D (1, 2), level 1: seen 1, chosen 1, chosen since new 1
# Neighbours (the same context and level, randselectors.py get_neighbor): A has B on its right,
# not D below (another level): missing left, up, down (1 horizontal, 2 vertical); B has A on its
# left: missing right, up, down (1, 2); C and D have none: (2, 2) each.
# Objects (the score term's, randselectors.py 206-236): A holds 0 and C holds 1 at (1, 1), so A
# has a cell of its position holding more; B, C and D none: no_higher = [0, 1, 1, 1]; no cell
# of its position holds fewer than A, B or D, C has A: no_lower = [1, 1, 0, 1].
# Levels: the best is D's 1, so A, B and C lie one below.
SEEN, CHOSEN, SINCE_NEW = [3.0, 1.0, 8.0, 1.0], [2.0, 0.0, 1.0, 1.0], [1.0, 0.0, 0.0, 1.0]
MISSING, VERTICAL = [3.0, 3.0, 4.0, 4.0], [2.0, 2.0, 2.0, 2.0]
NO_HIGHER, NO_LOWER, LEVEL = [0.0, 1.0, 1.0, 1.0], [1.0, 1.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0]
# The reference's weight (randselectors.py 240-278, 153-154, 229-236):
#   (horiz * h + vert * v + score_low * no_low + score_high * no_high
#    + the sum over seen, chosen, chosen_since_new of w / (count + 1)^p)
#   * low_level_weight^(max level - level)
R2 = 1 / math.sqrt(2)
HAND = {
    # seen 1/sqrt(count+1) + 0.1 per horizontal neighbour missing + 1 if no_higher, x 0.1 below:
    #   A: (1/2 + 0.1*1 + 0) * 0.1 = 0.06      B: (1/sqrt 2 + 0.1 + 1) * 0.1 = 0.18071068
    #   C: (1/3 + 0.1*2 + 1) * 0.1 = 0.15333   D: 1/sqrt 2 + 0.1*2 + 1 = 1.90710678
    "go_explore_ref_montezuma": [0.06, (R2 + 1.1) * 0.1, (1 / 3 + 1.2) * 0.1, R2 + 1.2],
    # the times seen alone: 1/sqrt(count + 1)
    "go_explore_ref_pitfall": [0.5, R2, 1 / 3, R2],
    "go_explore_ref_downscaled": [0.5, R2, 1 / 3, R2],
    # carrt's variant (conf/planner/go_explore.yaml), for contrast: 0.1/sqrt(seen+1) +
    # 1/sqrt(chosen+1) + 1/sqrt(since_new+1) + 1 per neighbour missing, x 0.01 per level below
    #   A: 0.05 + 1/sqrt 3 + 1/sqrt 2 + 3 = 4.33441   (x 0.01)
    "go_explore": [
        (0.05 + 1 / math.sqrt(3) + R2 + 3) * 0.01,
        (0.1 * R2 + 1 + 1 + 3) * 0.01,
        (0.1 / 3 + R2 + 1 + 4) * 0.01,
        0.1 * R2 + R2 + R2 + 4,
    ],
}


@pytest.mark.parametrize("planner", [*PRESETS, "go_explore"])
def test_each_presets_weights_on_a_hand_built_archive_are_the_reference_formulas(planner):
    w = preset(planner).weights(
        *(np.array(a) for a in (SEEN, CHOSEN, SINCE_NEW, MISSING, LEVEL)),
        doors=0.0,
        vertical=np.array(VERTICAL),
        no_higher=np.array(NO_HIGHER),
        no_lower=np.array(NO_LOWER),
    )
    assert w == pytest.approx(HAND[planner], rel=1e-12)
    # the probabilities of a draw (choose_cell, randselectors.py 355-360): weight over the sum;
    # Montezuma's: D, the cell a level up, 1.907 / 2.301 = 0.83 of the draws
    if planner == "go_explore_ref_montezuma":
        assert w[3] / w.sum() == pytest.approx(1.90710678 / 2.30115079, rel=1e-8)


def run_forward(counting: str, reset_on_update: bool, batch: int = 1, budget: int = 8, steps=8):
    """Montezuma's preset on DualHallway, every action forward: the agent starts on (4, 6)
    facing west, and the first exploration walks to (3, 6), (2, 6), (1, 6), then bumps into the
    west wall, staying in (1, 6). Returns the archive's kept weights and the run's result."""
    from carrt.planners import go_explore

    kept = []

    class Kept(go_explore.ArchiveWeights):
        def __init__(self, planner):
            super().__init__(planner)
            kept.append(self)

    planner = preset(
        "go_explore_ref_montezuma",
        counting=counting,
        reset_on_update=reset_on_update,
        batch=batch,
        explore_steps=steps,
    )
    planner.prior = FixedPrior([0, 0, 1, 0, 0, 0, 0])
    problem = Problem.make("CARRT/DualHallway-v0", 0)
    original = go_explore.ArchiveWeights
    go_explore.ArchiveWeights = Kept
    try:
        result = planner.explore(problem, np.random.default_rng(0), budget, False)
    finally:
        go_explore.ArchiveWeights = original
    return kept[0], result


def test_the_reference_counts_each_cell_once_an_exploration_and_a_new_one_from_one():
    selection, result = run_forward("reference", reset_on_update=False)
    assert [(x, y) for _, x, y in result.discoveries] == [(4, 6), (3, 6), (2, 6), (1, 6)]
    # the chosen cell counts as seen (goexplore.py 923-925); each cell once however often it is
    # stood in: (1, 6) six times (goexplore.py 968-970); a new cell from 1
    assert selection.seen == [1, 1, 1, 1]
    assert selection.chosen == [1, 0, 0, 0]
    assert selection.since_new == [0, 0, 0, 0]  # reset: the exploration found new cells
    # carrt's: the chosen cell is not seen, a new cell starts at 0, every step counts
    carrt, _ = run_forward("carrt", reset_on_update=False)
    assert carrt.seen == [0, 0, 0, 5]
    # the neighbours: a line from (4, 6) to (1, 6), every cell missing up and down; the ends
    # missing one side each
    assert selection.missing == [3, 2, 2, 3] and selection.missing_vertical == [2, 2, 2, 2]
    # and the weights the selection draws from: 1/sqrt(seen + 1) + 0.1 per horizontal neighbour
    # missing + 1 (no cell of its position holds more objects): 1/sqrt 2 + 0.1 + 1, 1/sqrt 2 + 1
    w = np.diff(selection.cumulative(), prepend=0.0)
    assert w == pytest.approx([R2 + 1.1, R2 + 1, R2 + 1, R2 + 1.1], rel=1e-12)


def test_reset_on_update_restarts_every_cell_the_batch_added_or_improved():
    selection, _ = run_forward("reference", reset_on_update=True)
    # the three new cells start again (goexplore.py 1003-1008); the chosen one keeps its counts
    assert selection.seen == [1, 0, 0, 0] and selection.chosen == [1, 0, 0, 0]
    w = np.diff(selection.cumulative(), prepend=0.0)
    assert w == pytest.approx([R2 + 1.1, 1 + 1, 1 + 1, 1 + 1.1], rel=1e-12)


def test_a_batch_draws_its_cells_from_the_weights_it_started_with():
    # three explorations of two steps, all drawn while the start is the only cell
    selection, result = run_forward("reference", reset_on_update=True, batch=3, budget=6, steps=2)
    assert result.extras["episodes"] == 3
    # the start chosen thrice (seen with it); the first found (3, 6) and (2, 6), which reset its
    # chosen-since-new, the others found nothing: 2. The two new cells restart after the batch
    assert selection.chosen == [3, 0, 0] and selection.seen == [3, 0, 0]
    assert selection.since_new == [2, 0, 0]


@pytest.mark.parametrize(
    "env_id, planner",
    [
        ("CARRT/CascadingLockDoor-v0", "go_explore_ref_montezuma"),
        ("MiniGrid-KeyCorridorS3R3-v0", "go_explore_ref_montezuma"),
        ("CARRT/DualHallwayDistractors-v0", "go_explore_ref_downscaled"),
    ],
)
def test_the_presets_kept_weights_are_the_selection_weights_bit_for_bit(env_id, planner):
    """As tests/test_explorers.py checks carrt's variant: at every batch, the kept cumulative is
    the one `weights` over the whole archive gives, with the vertical and score terms."""
    from carrt.planners import go_explore

    planner = preset(planner, batch=4)
    checked = []

    class Checked(go_explore.ArchiveWeights):
        def cumulative(self):
            got = super().cumulative()
            f = lambda xs: np.array(xs, dtype=np.float64)  # noqa: E731
            w = planner.weights(
                *(f(x) for x in (self.seen, self.chosen, self.since_new, self.missing)),
                f(self.level),
                f(self.doors),
                vertical=f(self.missing_vertical),
                no_higher=f(self.no_higher),
                no_lower=f(self.no_lower),
            )
            want = np.cumsum(w * self._live[: len(self.seen)])
            assert np.array_equal(got, want), (got, want)
            checked.append(len(self.seen))
            return got

    original = go_explore.ArchiveWeights
    go_explore.ArchiveWeights = Checked
    try:
        planner.explore(Problem.make(env_id, 0), np.random.default_rng(1), 3000, False)
    finally:
        go_explore.ArchiveWeights = original
    assert max(checked) > 20


def test_bad_reference_options_are_named():
    with pytest.raises(ValueError, match=r"counting='paper'.*'carrt', 'reference'"):
        GoExplore(counting="paper")
    with pytest.raises(ValueError, match=r"score='game'.*'progress', 'reward'"):
        GoExplore(score="game")
    with pytest.raises(ValueError, match=r"cell='pixels'.*'domain', 'frame'"):
        GoExplore(cell="pixels")
    with pytest.raises(ValueError, match="batch=0"):
        GoExplore(batch=0)
    with pytest.raises(ValueError, match="vertical_weight"):
        GoExplore(vertical_weight=-1)


# -- the labels: a row says which Go-Explore it is -----------------------------------------

# What a label may call "published": only a planner whose config is a reference script's
PUBLISHED_WORD = "published"


def reference_backed(line: str) -> bool:
    """Whether a line saying "published" names a preset whose config cites a reference script
    (conf/planner/go_explore_ref_*.yaml, each a phase1_*.sh of uber-research/go-explore)."""
    for name in PRESETS:
        if name in line:
            text = (ROOT / "conf" / "planner" / f"{name}.yaml").read_text()
            return "uber-research/go-explore" in text and "robustified/phase1_" in text
    return False


def test_the_report_puts_the_presets_beside_carrts_variant_and_calls_nothing_else_published(
    tmp_path, monkeypatch
):
    """On hand-made runs of every Go-Explore on one map (carrt's variant, without its door
    weight, the three presets, the oracle): the explorers section and summary.md name each by
    its preset or as carrt's variant, the presets right after it, and no line calls a run
    published unless it names a preset whose config is a reference script's."""
    import sys

    sys.path.insert(0, str(ROOT / "tests"))
    from test_aggregate import make_run

    from carrt.analysis import report, summary, tables

    monkeypatch.chdir(tmp_path)
    runs = Path("runs")
    planners = ["go_explore", *PRESETS]
    for k, planner in enumerate(planners):
        for seed in range(3):
            make_run(runs / "a", "dual_hallway", planner, seed, [0, 200 + 100 * k, 300 + 100 * k])
    for seed in range(3):
        hash_ = f"door_weight=0-{seed}"
        make_run(
            runs / "b", "dual_hallway", "go_explore", seed, [0, 500, 900], variant="door_weight=0",
            config_hash=hash_,
        )  # fmt: skip
    make_run(runs / "a", "dual_hallway", "oracle", 0, [0, 10, 20])
    agg = tables.aggregate([runs], grid=21)
    summary.write(agg, Path("agg"), "python -m carrt.aggregate runs")
    every = tables.read_csv(Path("agg") / tables.SUMMARY_CSV)
    section = report.explorers_table(every)
    rows = [line.split(" | ")[0].lstrip("| ") for line in section if line.startswith("| ")]
    assert rows[2:] == [  # (after the header and its rule)
        "go_explore [door_weight=0]",
        "go_explore",
        *PRESETS,
        "oracle",
    ]
    summary_md = (Path("agg") / "summary.md").read_text()
    for name in PRESETS:
        assert f"| {name} |" in summary_md
    text = "\n".join(section) + summary_md
    said = [line for line in text.splitlines() if PUBLISHED_WORD in line.lower()]
    assert all(reference_backed(line) for line in said), said


@pytest.mark.parametrize("document", ["README.md", "experiments/REPORT.md"])
def test_no_line_calls_a_go_explore_published_that_no_reference_script_backs(document):
    lines = (ROOT / document).read_text().splitlines()
    said = [
        line
        for line in lines
        if PUBLISHED_WORD in line.lower() and ("go_explore" in line or "Go-Explore" in line)
    ]
    assert all(reference_backed(line) for line in said), said
    # and the check itself: a line of carrt's variant called published fails it
    assert not reference_backed("`go_explore [door_weight=0]`: the published selector")


def test_the_reward_along_a_path_pays_each_door_and_object_once_and_never_drops():
    """`score: reward` (the reference's score is the reward accumulated along the path,
    goexplore.py 978): a door opened pays 1, closing it takes nothing back, opening it again pays
    nothing more; an object picked up pays 1, dropping it takes nothing back."""
    from carrt.planners.go_explore import CellAbstraction
    from carrt.state import LOC_CARRIED, STATE_BITS

    dual = Problem.make("CARRT/DualHallway-v0", 0)
    cells = CellAbstraction(dual, "none")
    start = dual.start[3]
    door = CellAbstraction(dual, "all").doors[0]
    opened = list(start)
    opened[door] = start[door] >> STATE_BITS << STATE_BITS  # state 0: open
    opened = tuple(opened)
    assert cells.events(start) == 0 and cells.own_reward(start) == 0
    path = cells.events(start) | cells.events(opened)
    assert cells.reward(path, opened) == 1
    path |= cells.events(start)  # closed again
    assert cells.reward(path, start) == 1  # the state's progress is 0 again, the reward is not
    assert cells.score(start) == 0
    path |= cells.events(opened)  # opened again
    assert cells.reward(path, opened) == 1
    # a key picked up: 1, dropping it takes nothing back; and the objects a cell holds (the
    # score term's order) count it while it is carried
    cascade = Problem.make("CARRT/CascadingLockDoor-v0", 0)
    cells = CellAbstraction(cascade, "none")
    start = cascade.start[3]
    key = next(i for i, obj in enumerate(cascade.sim.objects) if obj.can_pickup())
    carried = list(start)
    carried[key] = LOC_CARRIED << STATE_BITS
    carried = tuple(carried)
    path = cells.events(carried)
    assert cells.reward(path, carried) == 1 and cells.reward(path | cells.events(start), start) == 1
    assert cells.objects(carried, 1, 1) == 1 and cells.objects(start, 1, 1) == 0
