"""Planted bugs (carrt.bugs): placement per instance from the seed, the same behaviour in the
Simulator and in minigrid's own step, exact ground truth, detection by every planner, and bad
input."""

from __future__ import annotations

import functools
import json
import subprocess
import sys

import numpy as np
import pytest
from helpers import ALL_ACTIONS, WALK, bfs, explorer_actions, full_state

from carrt import bugs, records
from carrt.bugs.kinds import Guard, KeySkipDoor
from carrt.planners import RRT, FixedPrior, Frontier, GoExplore, Oracle, Problem
from carrt.planners.naive import NaiveRRT
from carrt.reach import reachable_positions, reachable_positions_bruteforce
from carrt.run import build_problem, config_hash, planner_rng
from carrt.sim import GameCrash, Simulator
from carrt.state import DX, DY, LEFT, PICKUP, RIGHT, TOGGLE

KINDS = bugs.KINDS
PAPER = "CARRT/DualHallway-v0"
STOCK = "MiniGrid-DoorKey-8x8-v0"
ENVS = [PAPER, "CARRT/CascadingLockDoor-v0", STOCK]


def config(env_id: str, kind: str, seed: int = 0, instance: int | None = None) -> dict:
    return {
        "seed": seed,
        "instance": seed if instance is None else instance,
        "env": {"id": env_id, "kwargs": {}, "name": env_id},
        "bug": {"name": kind, "kinds": [] if kind == "none" else [kind]},
    }


def bugged_sim(env_id: str, kind: str, seed: int = 0):
    env = bugs.make_env(config(env_id, kind, seed))
    sim = Simulator(env)
    (bug,) = env.unwrapped.bugs
    bug.bind(sim)
    return env, sim, bug


def path_to(sim: Simulator, bug) -> list[int]:
    """A shortest action sequence that shows the bug (a crash: ends with the crashing pickup)."""
    if bug.kind == "crash":
        x, y, d = sim.env.crash_at
        # (the first state at the crash cell is the goal: no pickup is tried from it)
        at = bfs(sim, lambda env: (*map(int, env.agent_pos), env.agent_dir) == (x, y, d))
        return [*at, PICKUP]
    return bfs(sim, lambda env: bug.shows_env(env), ALL_ACTIONS)


# -- placement ---------------------------------------------------------------------------------


@pytest.mark.parametrize("env_id", ENVS)
@pytest.mark.parametrize("kind", KINDS)
def test_placement_is_per_instance_from_the_seed(env_id, kind):
    placements = [bugged_sim(env_id, kind, seed)[2].tag for seed in range(12)]
    again = [bugged_sim(env_id, kind, seed)[2].tag for seed in range(12)]
    assert placements == again  # the same seed, the same placement
    assert len(set(placements)) >= 4  # instances (and the seed's stream) move it
    # the seed alone moves it on one instance (HS-RRT's: one map, many seeds), where it has
    # more than one place (a map's one locked door opens from the side of its key only)
    one_map = {bugs.plant(_reset(env_id, 5), [kind], seed, env_id)[0].tag for seed in range(12)}
    single = kind == "key_skip" and env_id != PAPER
    assert len(one_map) == 1 if single else len(one_map) >= 2


def _reset(env_id, instance):
    import gymnasium as gym

    env = gym.make(env_id)
    env.reset(seed=instance)
    return env


def test_each_kind_is_made_as_documented():
    env, sim, bug = bugged_sim(PAPER, "wall_gap", 1)
    (x, y) = bug.cells[0]
    assert x in (0, sim.width - 1) or y in (0, sim.height - 1)  # the outer wall
    assert sim.cells[y * sim.width + x].type == "wall"  # looks like a wall
    env, sim, bug = bugged_sim(PAPER, "softlock", 1)
    (x, y) = bug.cells[0]
    guards = [
        sim.cells[(y + DY[d]) * sim.width + x + DX[d]]
        for d in range(4)
        if isinstance(sim.cells[(y + DY[d]) * sim.width + x + DX[d]], Guard)
    ]
    assert guards and all(g.encode() == (1, 0, 0) for g in guards)  # invisible: empty cells
    for env_id in (PAPER, STOCK, "CARRT/CascadingLockDoor-v0"):
        env, sim, bug = bugged_sim(env_id, "key_skip", 1)
        door = env.unwrapped.grid.get(*bug.cells[0])
        assert isinstance(door, KeySkipDoor) and door.is_locked and not door.is_open
    env, sim, bug = bugged_sim(STOCK, "crash", 1)
    assert env.unwrapped.crash_at[:2] == bug.cells[0]


# -- the Simulator and minigrid's step agree on bugged maps ----------------------------------------


def step_both(real, other, sim, action, t) -> bool:
    """One action on minigrid's step (`real`) and on the Simulator (over `other`): the same
    crash, the same state. True when it crashed."""
    try:
        _, _, terminated, _, _ = real.step(action)
        real_crash = False
    except GameCrash:
        real_crash = True
    try:
        ended = sim.step(action)
        sim_crash = False
    except GameCrash:
        sim_crash = True
    assert real_crash == sim_crash, (t, action)
    assert full_state(other) == full_state(real), (t, action)
    if not real_crash:
        assert ended == terminated
    return real_crash


@pytest.mark.parametrize("env_id", [PAPER, STOCK])
@pytest.mark.parametrize("kind", KINDS)
def test_simulator_matches_minigrid_step_through_the_bug(env_id, kind):
    for seed in (0, 1, 2):
        cfg = config(env_id, kind, seed)
        finder = bugs.make_env(cfg)
        sim_finder = Simulator(finder)
        (bug,) = finder.unwrapped.bugs
        bug.bind(sim_finder)
        rng = np.random.default_rng(seed)
        # the bug's own path first, so that the walk surely passes through it, then a random
        # walk on from there
        route = path_to(sim_finder, bug)
        real = bugs.make_env(cfg)
        other = bugs.make_env(cfg)
        sim = Simulator(other)
        crashes = 0
        both = functools.partial(step_both, real, other, sim)
        for t, action in enumerate(route):
            crashes += both(action, t)
        if kind == "crash":
            assert crashes == 1
        else:
            assert bug.shows_env(real.unwrapped)
        for t, action in enumerate(explorer_actions(rng, real, 300)):
            both(action, len(route) + t)


@pytest.mark.parametrize("env_id", [PAPER, STOCK])
def test_a_softlock_is_never_left(env_id):
    env, sim, bug = bugged_sim(env_id, "softlock", 3)
    bfs(sim, lambda e: bug.shows_env(e))
    trap = bug.cells[0]
    rng = np.random.default_rng(0)
    for action in rng.integers(0, 7, 200).tolist():
        try:
            env.step(action)
        except GameCrash:
            pass
        assert tuple(map(int, env.unwrapped.agent_pos)) == trap


def test_key_skip_opens_only_facing_its_heading_without_the_key():
    env, sim, bug = bugged_sim(STOCK, "key_skip", 0)
    door = env.unwrapped.grid.get(*bug.cells[0])
    # face the door from the glitch's side
    approach = (bug.cells[0][0] - DX[bug.heading], bug.cells[0][1] - DY[bug.heading])
    bfs(
        sim,
        lambda e: (*map(int, e.agent_pos), e.agent_dir) == (*approach, bug.heading),
        WALK,
    )
    state = sim.snapshot()
    sim.step(TOGGLE)
    assert door.is_open and door.is_locked and bug.shows(sim.snapshot())
    sim.step(TOGGLE)  # it closes, still locked
    assert not door.is_open and door.is_locked and not bug.shows(sim.snapshot())
    # from any other heading a toggle without the key does nothing to a locked door
    sim.restore(state)
    for turn in (LEFT, RIGHT):
        sim.restore(state)
        sim.step(turn)
        before = sim.snapshot()
        sim.step(TOGGLE)
        assert sim.snapshot() == before


# -- ground truth --------------------------------------------------------------------------------


@pytest.mark.parametrize("env_id", ["MiniGrid-DoorKey-6x6-v0", "MiniGrid-DoorKey-8x8-v0"])
@pytest.mark.parametrize("kind", KINDS)
def test_ground_truth_stays_exact_on_bugged_maps(env_id, kind):
    for seed in (0, 1):
        env = bugs.make_env(config(env_id, kind, seed))
        plain = reachable_positions(_reset(env_id, seed))
        got = reachable_positions(env)
        # the brute-force search steps every action (a crash would stop it): a crash only
        # takes away a step that changes nothing, so its map's positions are the plain map's
        reference = _reset(env_id, seed) if kind == "crash" else env
        assert got == reachable_positions_bruteforce(reference, max_states=2_000_000)
        (bug,) = env.unwrapped.bugs
        if kind == "wall_gap":
            assert got == plain | bug.region  # the gap's region counts as reachable
        else:
            assert got >= plain if kind == "key_skip" else got == plain


def test_ground_truth_of_a_bugged_map_is_not_the_plain_maps():
    # reach's cache must tell the bugged instance from the plain one
    plain = reachable_positions(_reset(PAPER, 4))
    env = bugs.make_env(config(PAPER, "wall_gap", 4))
    assert reachable_positions(env) == plain | env.unwrapped.bugs[0].region != plain


# -- detection ------------------------------------------------------------------------------------


def planners():
    weights = [0.15, 0.15, 0.40, 0.10, 0.05, 0.15, 0.0]
    return [RRT(FixedPrior(weights), name="weighted_rrt"), GoExplore(), Frontier(), Oracle()]


@pytest.mark.parametrize("env_id", [PAPER, STOCK])
@pytest.mark.parametrize("kind", KINDS)
def test_planners_find_bugs_and_their_paths_reach_them(env_id, kind):
    found = 0
    for planner in planners():
        for seed in (0, 1):
            cfg = config(env_id, kind, seed)
            problem = build_problem(cfg)
            result = planner.explore(problem, planner_rng(seed), 20000)
            (entry,) = problem.monitor.report()
            if entry["found_at"] is None:
                assert problem.monitor.pending == 1
                continue
            found += 1
            assert 0 <= entry["found_at"] <= max(result.iterations, entry["found_at"])
            # the path reaches the bug from the start, through the Simulator too
            sim = Simulator(bugs.make_env(cfg))
            (bug,) = sim.env.bugs
            bug.bind(sim)
            actions = entry["actions"]
            if kind == "crash":
                for a in actions[:-1]:
                    sim.step(a)
                with pytest.raises(GameCrash):
                    sim.step(actions[-1])
            else:
                for a in actions:
                    sim.step(a)
                assert bug.shows(sim.snapshot())
    assert found >= 3


def test_the_rrt_finds_bugs_while_seeding_at_iteration_zero():
    from carrt.demos.base import Demonstration
    from carrt.planners import DemonstrationSeeder

    cfg = config(PAPER, "crash", 0)
    problem = build_problem(cfg)
    sim = Simulator(bugs.make_env(cfg))
    (bug,) = sim.env.bugs
    route = path_to(sim, bug)
    demo = Demonstration(env_id=PAPER, instance=0, actions=(*route, LEFT))
    planner = RRT(seeder=DemonstrationSeeder(demo))
    planner.explore(problem, planner_rng(0), 100)
    (entry,) = problem.monitor.report()
    assert entry["found_at"] == 0 and entry["actions"] == route


def test_a_crash_does_not_end_the_run():
    cfg = config(STOCK, "crash", 2)
    problem = build_problem(cfg)
    result = RRT().explore(problem, planner_rng(2), 30000, stop_at_saturation=False)
    assert result.iterations == 30000
    (entry,) = problem.monitor.report()
    assert entry["found_at"] is not None


def test_naive_rrt_finds_the_same_bugs_as_the_fast_loop():
    for kind in KINDS:
        cfg = config(STOCK, kind, 1)
        fast, naive = build_problem(cfg), build_problem(cfg)
        RRT().explore(fast, planner_rng(1), 6000)
        NaiveRRT().explore(naive, planner_rng(1), 6000)
        assert fast.monitor.report() == naive.monitor.report(), kind


def test_without_bugs_the_monitor_is_none_and_the_hash_unchanged():
    cfg = config(PAPER, "none", 3)
    assert build_problem(cfg).monitor is None
    without = {k: v for k, v in cfg.items() if k != "bug"}
    assert config_hash(cfg) == config_hash(without)
    assert config_hash(config(PAPER, "wall_gap", 3)) != config_hash(without)
    # the same run with and without bug=none: the same outcome
    a = RRT().explore(build_problem(cfg), planner_rng(3), 3000)
    b = RRT().explore(build_problem(without), planner_rng(3), 3000)
    assert (a.discoveries, a.iterations, a.tree_size) == (b.discoveries, b.iterations, b.tree_size)


# -- bad input ---------------------------------------------------------------------------------


def run_cli(tmp_path, *overrides):
    return subprocess.run(
        [sys.executable, "-m", "carrt.run", f"hydra.run.dir={tmp_path}/run", *overrides],
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_an_unknown_kind_gets_hydras_list_of_choices(tmp_path):
    done = run_cli(tmp_path, "planner=rrt", "bug=wallgap")
    assert done.returncode != 0
    for name in ("wallgap", *KINDS, "none"):
        assert name in done.stderr
    assert not (tmp_path / "run").exists()


def test_a_bug_that_cannot_be_placed_names_the_map_and_the_kind(tmp_path):
    done = run_cli(
        tmp_path, "planner=rrt", "env=minigrid", "env.id=MiniGrid-Empty-5x5-v0", "bug=key_skip"
    )
    assert done.returncode == 2, done.stderr
    assert "key_skip" in done.stderr and "MiniGrid-Empty-5x5-v0" in done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "run" / records.RUN_JSON).exists()
    assert not (tmp_path / "run" / records.DISCOVERIES).exists()


def test_the_record_lists_every_planted_bug(tmp_path):
    done = run_cli(tmp_path, "planner=weighted_rrt", "bug=softlock", "seed=1", "coverage=false")
    assert done.returncode == 0, done.stderr
    record = json.loads((tmp_path / "run" / records.RUN_JSON).read_text())
    (entry,) = record["bugs"]
    assert {"name", "kind", "found_at", "actions", "description", "cells"} <= set(entry)
    assert entry["kind"] == "softlock"
    if entry["found_at"] is not None:
        assert record["iterations"] == entry["found_at"]  # the run stops once it is found


# -- the analysis -------------------------------------------------------------------------------


def fake_run(path, planner, seed, found):
    record = {k: 0 for k in records.REQUIRED_KEYS}
    record.update(
        schema=records.SCHEMA,
        env_id="CARRT/DualHallway-v0",
        env="dual_hallway",
        planner=planner,
        seed=seed,
        budget=1000,
        bugs=[
            {
                "name": kind,
                "kind": kind,
                "found_at": at,
                "actions": None if at is None else [2] * 5,
                "description": "",
                "cells": [],
            }
            for kind, at in found.items()
        ],
    )
    records.write_json(path / f"{planner}-{seed}" / records.RUN_JSON, record)


def test_time_to_detect_and_detection_curves(tmp_path):
    from carrt.analysis import bugs as analysis

    for seed, at in enumerate([0, 100, 200, 300, None]):
        fake_run(tmp_path, "rrt", seed, {"crash": at, "wall_gap": 50})
    frame = analysis.bugs_frame([tmp_path])
    summary = analysis.summarize(frame, ["planner", "kind"])
    crash = summary[summary.kind == "crash"].iloc[0]
    assert crash.runs == 5 and crash.detected == 4 and crash.detected_share == 0.8
    assert crash.detect_p50 == 200 and np.isinf(crash.detect_p95)  # not found: beyond the budget
    assert crash.repro_steps_p50 == 5
    assert list(summary.kind) == ["wall_gap", "crash"]  # the kinds' order
    curve = analysis.curves(frame)
    crash_curve = curve[curve.kind == "crash"].set_index("iteration").share
    assert crash_curve.loc[0] == 0.2 and crash_curve.iloc[-1] == 0.8
    out = tmp_path / "agg"
    paths = analysis.write([tmp_path], out, tmp_path / "figures")
    assert {p.name for p in paths} == {analysis.SUMMARY, analysis.BY_ENV, "bugs.png", "bugs.pdf"}
    lines = analysis.section(out, tmp_path / "figures", tmp_path / "report")
    text = "\n".join(lines)
    assert "## Finding bugs" in text and "| rrt | crash | 5 | 80% | 200 | 20 | >1,000 | 5 |" in text
    assert (tmp_path / "report" / "figures" / "bugs.png").exists()
    assert analysis.section(tmp_path / "nothing", tmp_path, tmp_path) == []  # no sweep, no section


@pytest.mark.parametrize("env_id", [PAPER, STOCK])
def test_frontier_finds_a_crash_in_a_no_op_by_probing_each_pose(env_id):
    """A crash lives in a pickup the rules call a no-op: Frontier tries those once per pose when
    it hunts bugs (noops=auto with a monitor), and never with noops=never."""
    for seed in (0, 1):
        outcome = {}
        for noops in ("auto", "never"):
            problem = build_problem(config(env_id, "crash", seed))
            Frontier(noops=noops).explore(problem, planner_rng(seed), 20000)
            (entry,) = problem.monitor.report()
            outcome[noops] = entry["found_at"]
        assert outcome["auto"] is not None and outcome["never"] is None


def test_frontier_probes_no_ops_only_when_asked_or_hunting_bugs():
    problem = Problem.make(PAPER, 0)
    plain = Frontier().explore(problem, np.random.default_rng(0), 3000, False)
    never = Frontier(noops="never").explore(problem, np.random.default_rng(0), 3000, False)
    probe = Frontier(noops="probe").explore(problem, np.random.default_rng(0), 3000, False)
    assert plain.discoveries == never.discoveries and plain.tree_size == never.tree_size
    assert probe.tree_size != plain.tree_size  # the probes are steps of their own
    with pytest.raises(ValueError, match=r"noops='sometimes'.*'auto', 'never', 'probe'"):
        Frontier(noops="sometimes")
