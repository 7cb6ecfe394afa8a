"""CA-Go-Explore on Atari (planner=ca_go_explore, env=atari): the cloned policy's rollouts are the
archive's first cells and its smoothed probabilities draw each new action of an exploration, on
Montezuma's Revenge with the shipped demonstration's policy. Go-Explore's game loop snapshots
only the states it keeps, so the view the prior reads is handed to it (`draw_view`): read from
the screen after a step, and kept with each archived state for the restore that starts an
exploration from it. Each view handed must be the view of the state the game stands at, the
same seed must give the same record, and every found cell's path must replay."""

from __future__ import annotations

from pathlib import Path

import hydra
import numpy as np
import pytest
from helpers import comparable_game_run, run_readme_ca_command
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from carrt import records
from carrt.games.atari import make_problem
from carrt.planners.priors import ClonedPrior, StateClonedPrior
from carrt.run import build_problem, game_planner_config, resolved, run

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
BUDGET = 1000  # iterations: 4,000 frames, beside the rollouts' own


def cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(
            config_name="config",
            overrides=[
                "env=atari",
                "planner=ca_go_explore",
                "demo=montezuma",
                "bc=cnn_atari",
                "weights=atari",
                f"budget={BUDGET}",
                "progress=false",
                *overrides,
            ],
        )


def built(c: dict):
    return hydra.utils.instantiate(
        game_planner_config(OmegaConf.create(c["planner"])), _convert_="all"
    )


def test_drawing_by_view_is_drawing_at_the_state():
    """`draw_view` and `draw_cloned_view` (the functions `start` binds, and the methods) give
    what `draw` and `draw_cloned` give at the state whose view they are handed, before and past
    the switch, and count each look-up as the state's look-up counts."""
    c = resolved(cfg())
    problem = build_problem(c)
    game = problem.sim
    ours = built(c).prior
    theirs = ClonedPrior(ours.policy, ours.smoothing, ours.fallback.weights)
    ours.start(problem)
    theirs.start(problem)
    switch = int(ours.views_until)
    methods = [
        getattr(ClonedPrior, name).__get__(ours) for name in ("draw_view", "draw_cloned_view")
    ]
    rng = np.random.default_rng(0)
    drawn = set()
    for k in range(80):
        game.step(int(rng.integers(game.n_actions)))
        state = game.snapshot()
        view = game.first_person_view().tobytes()
        for iteration in (0, k, switch - 1, switch + k):
            u = float(rng.random())
            want = theirs.draw(None, state, iteration, u)
            want_cloned = theirs.draw_cloned(None, state, iteration, u)
            for draw, cloned in ((ours.draw_view, ours.draw_cloned_view), methods):
                assert draw(view, iteration, u) == want
                assert cloned(view, iteration, u) == want_cloned
            drawn.add(want)
    assert len(drawn) > 2
    # a look-up each, per state (past the switch, a draw reads none): ours 4 + 4 + 4 + 2,
    # theirs 2 + 2 + 2 + 1
    assert ours.hits + ours.misses + ours.shared_hits == 80 * 14
    assert theirs.hits + theirs.misses + theirs.shared_hits == 80 * 7


def test_the_readmes_command_runs(tmp_path):
    """The CA section's ca_go_explore command (README, "CA-RRT and HS-RRT on Montezuma's
    Revenge"), at a small budget."""
    record = run_readme_ca_command("ca_go_explore", tmp_path)
    assert record["planner"] == "ca_go_explore" and record["iterations"] == 200
    assert record["game"]["cells_found"] >= record["positions_seeded"] > 1


def test_it_runs_on_atari_with_the_references_explorer_and_the_games_weights():
    c = resolved(cfg())
    planner = c["planner"]
    assert (planner["explore_steps"], planner["repeat_prob"]) == (100, 0.95)
    assert planner["fallback"] == c["weights"]["per_action"] and len(planner["fallback"]) == 18
    ours = resolved(cfg("planner=go_explore"))["planner"]
    assert (ours["explore_steps"], ours["repeat_prob"]) == (100, 0.95)


def test_a_run_is_its_seeds_and_its_rollouts_are_its_first_cells(tmp_path):
    a = run(cfg(), tmp_path / "a")
    run(cfg(), tmp_path / "b")
    assert comparable_game_run(tmp_path / "a") == comparable_game_run(tmp_path / "b")
    assert a["iterations"] == BUDGET < a["env_steps"]  # the rollouts' steps count apart
    assert a["game"]["frames"] == 4 * a["env_steps"]
    extras = a["extras"]
    assert (extras["rollouts"], extras["rollout_steps"], extras["rollout_prior"]) == (
        8,
        400,
        "cloned",
    )
    # every cell the rollouts reached is found at iteration 0, the start's too
    rows = records.read_discoveries(tmp_path / "a")
    at_zero = int((rows["iteration"] == 0).sum())
    assert a["positions_seeded"] == extras["rollout_positions"] == at_zero > 1
    assert a["game"]["cells_found"] == a["positions_found"] >= a["tree_size"] > at_zero / 2
    assert extras["bc_checkpoint_source"] == "shipped"
    # the prior read views: every look-up a hit, a cached view or the network's
    looked_up = sum(extras[k] for k in ("bc_view_cache_hits", "bc_view_cache_misses"))
    assert extras["bc_view_cache_hits"] > 0 and looked_up + extras.get(
        "bc_view_cache_shared_hits", 0
    ) > len(rows)
    # and no restored state's screen was drawn again for it: the loop hands the views in
    assert extras["bc_view_frames"] == 0
    other = run(cfg("seed=1"), tmp_path / "c")
    assert comparable_game_run(tmp_path / "c")[1] != comparable_game_run(tmp_path / "a")[1]
    assert other["config_hash"] != a["config_hash"]


def test_every_found_cell_replays_through_gymnasium(tmp_path):
    from carrt.replay import main as replay_main

    record = run(cfg(), tmp_path / "run")
    assert record["game"]["cells_found"] > record["positions_seeded"]  # the loop's finds too
    assert replay_main([str(tmp_path / "run"), "--cell", "all"]) == 0


def test_each_view_the_prior_is_handed_is_the_view_of_the_state_the_game_stands_at():
    """The game's own steps are followed (the actions since the start of the state the game was
    last restored to); every view the prior is handed, the rollouts' and the explorations',
    is compared with the view a fresh game shows at the end of the same actions from the reset.
    Views handed right after a restore (an exploration's first draw, from its cell's kept view)
    are all compared."""
    c = resolved(cfg())
    explorer = hydra.utils.instantiate(
        game_planner_config(OmegaConf.create(c["planner"])), _convert_="all"
    )
    assert isinstance(explorer.prior, StateClonedPrior)
    problem = build_problem(c)
    game, prior = problem.sim, explorer.prior
    paths = {id(problem.start): (problem.start, ())}  # per snapshot: it, and its actions
    now: list = [[], False]  # the actions to where the game stands; whether it was restored
    handed: list[tuple[tuple[int, ...], bytes, bool]] = []
    step, restore, snapshot = game.step, game.restore, game.snapshot

    def stepping(action):
        now[0].append(action)
        now[1] = False
        return step(action)

    def restoring(state):
        now[:] = [list(paths[id(state)][1]), True]
        return restore(state)

    def snapshotting():
        state = snapshot()
        paths[id(state)] = (state, tuple(now[0]))
        return state

    game.step, game.restore, game.snapshot = stepping, restoring, snapshotting
    start = prior.start

    def start_watching(problem):  # the run's draws are bound at its start (ClonedPrior)
        start(problem)
        for name in ("draw_view", "draw_cloned_view"):
            bound = getattr(prior, name)

            def watched(view, iteration, u, bound=bound):
                handed.append((tuple(now[0]), view, now[1]))
                return bound(view, iteration, u)

            setattr(prior, name, watched)

    prior.start = start_watching
    result = explorer.explore(problem, np.random.default_rng(0), BUDGET)
    restored = [h for h in handed if h[2] and h[0]]  # a cell's kept view (not the start's)
    assert result.iterations == BUDGET and len(restored) > 5 and len(handed) > 100
    fresh = make_problem(c["env"], c["cell"], 0).sim
    reset = fresh.snapshot()
    sample = restored[:25] + handed[:: max(1, len(handed) // 25)]
    for actions, view, _ in sample:
        fresh.restore(reset)
        for action in actions:
            fresh.step(action)
        assert fresh.first_person_view().tobytes() == view, len(actions)


def test_a_run_leaves_no_cycles():
    """As Go-Explore's on Atari (tests/test_go_explore_atari.py): with the collector off before
    and after, the run (its rollouts' offers too) leaves nothing that only a collection frees."""
    import gc

    c = resolved(cfg("budget=300"))
    explorer = built(c)
    problem = build_problem(c)
    gc.collect()  # what composing the config left
    gc.disable()
    try:
        result = explorer.explore(problem, np.random.default_rng(0), 300)
        assert result.positions_seeded > 1
        del result
        assert gc.collect() == 0
    finally:
        gc.enable()


@pytest.mark.parametrize(
    ("overrides", "words"),
    [
        # a game the view cannot find the player in
        (["env.game=Venture", "cell=room"], ["Venture", "view", "Montezuma"]),
        # a minigrid policy on an Atari game
        (["demo=dual_hallway", "bc=cnn"], ["7 actions", "18", "cnn_atari"]),
        # a frame cell under a domain-knowledge planner
        (["cell=downscaled"], ["cell=downscaled", "ca_go_explore", "cell=montezuma"]),
    ],
    ids=lambda v: " ".join(v) if isinstance(v, list) else None,
)
def test_what_it_cannot_take_on_atari_is_one_line(tmp_path, overrides, words):
    from hydra.errors import InstantiationException

    from carrt.run import root_message

    with pytest.raises((ValueError, InstantiationException)) as e:
        run(cfg("budget=20", *overrides), tmp_path / "run")
    message = root_message(e.value)  # what the command line prints
    assert "\n" not in message and all(w in message for w in words), message
    assert not (tmp_path / "run").exists()
