"""`make bench`: costs measured side by side in one run, printed as ratios.

These machines are shared and noisy: absolute times drift between runs, ratios measured in the
same run hold. Each section times its contenders interleaved, in rounds, and reports the median
(the planners section, each run's fastest round: `bench_planners`).

    python -m carrt.bench                  # every section
    python -m carrt.bench --only sim       # one section (see --help for them all)

Timings only: the parameter studies behind the configs' choices (how far CA-RRT's rollouts
reach) are `python -m carrt.studies`.
"""

from __future__ import annotations

import argparse
import copy
import gc
import math
import statistics
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

from carrt.planners import Problem
from carrt.sim import Simulator


def _time_per_call(fn: Callable[[int], None], n: int) -> float:
    start = time.perf_counter()
    fn(n)
    return (time.perf_counter() - start) / n


def interleaved(contenders: dict[str, tuple[Callable[[int], None], int]], rounds: int = 5):
    """Median seconds per call of each contender, timed round-robin so drift hits all alike."""
    samples: dict[str, list[float]] = {name: [] for name in contenders}
    for _ in range(rounds):
        for name, (fn, n) in contenders.items():
            samples[name].append(_time_per_call(fn, n))
    return {name: statistics.median(s) for name, s in samples.items()}


def _tree_states(sim: Simulator, n: int, rng: np.random.Generator) -> list:
    """States as an RRT tree holds them: reached by random expansions from earlier states."""
    states = [sim.snapshot()]
    seen = set(states)
    while len(states) < n:
        sim.restore(states[int(rng.integers(len(states)))])
        sim.step(int(rng.integers(7)))
        s = sim.snapshot()
        if s not in seen:
            seen.add(s)
            states.append(s)
    return states


def bench_sim(env_id: str = "CARRT/DualHallway-v0", seed: int = 0) -> None:
    env = gym.make(env_id).unwrapped
    env.reset(seed=seed)
    sim = Simulator(env)
    rng = np.random.default_rng(0)
    states = _tree_states(sim, 2000, rng)
    picks = [states[i] for i in rng.integers(len(states), size=20000)]
    actions = [int(a) for a in rng.integers(7, size=20000)]

    def simulator(n: int) -> None:
        for state, action in zip(picks[:n], actions[:n], strict=True):
            sim.restore(state)
            sim.step(action)
            sim.snapshot()

    # minigrid's own step (with its observation) from wherever the env is
    ref = gym.make(env_id).unwrapped
    ref.reset(seed=seed)

    def minigrid_step(n: int) -> None:
        for action in actions[:n]:
            ref.step(action)

    # the straightforward restore: deep-copy a saved env, then step it
    saved = copy.deepcopy(ref)

    def deepcopy_restore(n: int) -> None:
        for action in actions[:n]:
            e = copy.deepcopy(saved)
            e.step(action)

    t = interleaved(
        {
            "Simulator restore+step+snapshot": (simulator, 20000),
            "minigrid env.step": (minigrid_step, 2000),
            "copy.deepcopy restore + env.step": (deepcopy_restore, 300),
        }
    )
    base = t["Simulator restore+step+snapshot"]
    print(f"\n== simulator on {env_id} (instance {seed}) ==")
    for name, sec in t.items():
        print(f"  {name:36s} {sec * 1e6:9.2f} us   {sec / base:8.1f}x the Simulator")


def _planner_configs() -> dict[str, object]:
    """Every planner of conf/planner that runs on any map, built from the composed config.

    HS-RRT runs on its demonstration's map only (CA-RRT is here too, and its cold start, every
    view new to the process, has a section of its own).
    """
    from pathlib import Path

    import hydra

    conf = Path(__file__).resolve().parents[1] / "conf" / "planner"
    planners = {}
    for path in sorted(conf.glob("*.yaml")):
        if path.stem == "hs_rrt":
            continue
        cfg = compose([f"planner={path.stem}"])
        planners[path.stem] = hydra.utils.instantiate(cfg.planner, _convert_="all")
    return planners


def bench_planners(
    env_id: str = "CARRT/DualHallway-v0", budget: int = 20000, rounds: int = 3
) -> None:
    """Iterations per second of each planner at the full budget (no stop at saturation), and the
    fast RRT beside the straightforward one (deepcopy per node, minigrid's own step) on the same
    instance and random stream, so that both do exactly the same expansions; one core.

    Every planner is timed as a sweep of it alone runs it: each timed run is on a map new to
    the process, after the planner has run on three other maps. Each planner has maps of its
    own, so that no planner meets a map another has run (the cloned policies share their cache
    of views, and a map's Problem its first-person view's tables). A planner with a cloned
    policy then pays for the views its cache has not met on that map (printed beside it), as it
    does in a sweep, and not for the process's first views (the ca_rrt section times those).
    Such a planner is timed once more on its maps, met before: what those views cost it.

    The timed pass runs `rounds` times, each from the same point: the maps made anew (their
    tables empty), the policies and the process's occlusion patterns knowing exactly what they
    knew after the warm-ups, so that every round repeats the same runs with the same views to
    meet (checked: the same records). A shared machine's noise only ever adds time, and comes
    in bursts that a single pass cannot tell from a planner's cost; so a run counts by the least
    of its rounds' times, and a planner by the median of those over its six maps."""
    from carrt import view
    from carrt.bc import policy as policy_module
    from carrt.planners.naive import NaiveRRT

    def timed(planner, prob: Problem, n_iter: int, rng_seed: int = 0):
        start = time.perf_counter()
        result = planner.explore(
            prob, np.random.default_rng(rng_seed), n_iter, stop_at_saturation=False
        )
        return time.perf_counter() - start, result

    planners = _planner_configs()
    weighted = planners["weighted_rrt"]
    naive = NaiveRRT(weighted.prior.weights)
    seeds = (0, 1, 2)  # the like-for-like and "x oracle" instances
    probs = {s: Problem.make(env_id, s) for s in seeds}
    # per planner, the three maps it runs before it is timed and the six it is timed on, once
    # each, new to the process: its own, from instance 1000 on
    warm_up = {name: [1000 + 10 * k + i for i in range(3)] for k, name in enumerate(planners)}
    timed_on = {name: [1003 + 10 * k + i for i in range(6)] for k, name in enumerate(planners)}
    # as carrt.run does before its first run: what exists now (torch, the policies, the
    # problems) out of the collector's sight, so that a full collection during a run walks
    # what the run made, not the whole process
    gc.freeze()

    # like for like: same expansions, so the ratio is the cost of an expansion
    like_iters = min(3000, budget)
    fast_t, naive_t = [], []
    for s in seeds:
        tf, rf = timed(weighted, probs[s], like_iters, s)
        tn, rn = timed(naive, probs[s], like_iters, s)
        if rf.discoveries != rn.discoveries:
            raise AssertionError("the fast and the straightforward RRT diverged")
        fast_t.append(tf)
        naive_t.append(tn)
    fast, slow = statistics.median(fast_t), statistics.median(naive_t)
    print(f"\n== weighted RRT on {env_id}, {like_iters} iterations, same expansions, one core ==")
    print(f"  carrt (Simulator)              {like_iters / fast:12,.0f} iterations/s")
    print(f"  straightforward (deepcopy)     {like_iters / slow:12,.0f} iterations/s")
    print(f"  ratio                          {slow / fast:12.1f}x")

    print(
        f"\n== planners on {env_id}, budget {budget} (full budget), each run on a map new to the "
        f"process after three others (instances 1000 on), the least of {rounds} rounds; the "
        "median of six maps =="
    )
    for name, planner in planners.items():
        for s in warm_up[name]:
            timed(planner, Problem.make(env_id, s), budget, s)
    policies = [(policy, policy.known()) for policy in policy_module.loaded()]
    patterns = view.known_patterns()
    cloned: list[str] = []
    walls: dict[str, list[list[float]]] = {name: [[] for _ in range(6)] for name in planners}
    again: dict[str, list[list[float]]] = {name: [[] for _ in range(6)] for name in planners}
    results: dict[str, list] = {}  # each planner's records, the first round's
    for r in range(rounds):
        for policy, known in policies:
            policy.recall(known)
        view.recall_patterns(patterns)
        maps = {s: Problem.make(env_id, s) for name in planners for s in timed_on[name]}
        gc.freeze()
        round_results: dict[str, list] = {name: [] for name in planners}
        for k in range(6):  # interleaved over planners, so that drift hits them alike
            for name, planner in planners.items():
                t, result = timed(planner, maps[timed_on[name][k]], budget, timed_on[name][k])
                walls[name][k].append(t)
                round_results[name].append(result)
        if r == 0:
            results = round_results
            cloned = [n for n, runs in results.items() if "bc_view_cache_misses" in runs[0].extras]
        elif any(
            (a.discoveries, a.env_steps, a.extras.get("bc_view_cache_misses"))
            != (b.discoveries, b.env_steps, b.extras.get("bc_view_cache_misses"))
            for name in planners
            for a, b in zip(results[name], round_results[name], strict=True)
        ):
            raise AssertionError(f"round {r + 1} did not repeat the first round's runs")
        # and the planners with a cloned policy once more on their maps, now met before: every
        # view of them known to the policy (what the first pass paid for them, beside it)
        for k in range(6):
            for name in cloned:
                s = timed_on[name][k]
                again[name][k].append(timed(planners[name], maps[s], budget, s)[0])
    # "x oracle": the median saturation iteration (stopping there) over the oracle's, same
    # instances and streams
    saturation = {
        name: statistics.median(
            math.inf if r.saturated_at is None else r.saturated_at
            for r in (planner.explore(probs[s], np.random.default_rng(s), budget) for s in seeds)
        )
        for name, planner in planners.items()
    }
    goal = 100_000  # iterations/s every planner keeps at the full budget (issue #13)
    below = []
    wall_of = {name: statistics.median(min(ts) for ts in walls[name]) for name in planners}
    iters_of = {
        name: statistics.median(r.iterations for r in runs) for name, runs in results.items()
    }
    rates = {name: iters_of[name] / wall_of[name] for name in planners if name != "oracle"}
    # the machine's speed drifts between runs of the bench; a planner's rate as a share of
    # weighted RRT's, measured alongside it, drifts less
    base = rates["weighted_rrt"]
    for name, runs in results.items():
        wall, iters = wall_of[name], iters_of[name]
        ratio = saturation[name] / saturation["oracle"]
        if name == "oracle":
            steps = statistics.median(r.env_steps for r in runs)
            print(
                f"  {name:17s} {wall:8.3f} s per instance "
                f"({iters:.0f} expansions, {steps:,.0f} search steps)"
            )
            continue
        rate = rates[name]
        views = [
            r.extras["bc_view_cache_misses"] for r in runs if "bc_view_cache_misses" in r.extras
        ]
        print(
            f"  {name:17s} {rate:9,.0f} iterations/s   ({wall:.3f} s per run, "
            f"{rate / base:4.2f}x weighted RRT's rate)   {ratio:6.1f}x oracle"
            + (f"   {statistics.median(views):4.0f} views through the network" if views else "")
        )
        if name in cloned:
            met = statistics.median(min(ts) for ts in again[name])
            print(f"  {'':17s} {iters / met:9,.0f} on the maps met before")
        if rate < goal:
            below.append(name)
    # how much the rounds differed: a run's slowest round over its fastest, the median of all
    spread = statistics.median(max(ts) / min(ts) for name in planners for ts in walls[name])
    print(f"  a run's slowest round took {spread:.2f}x its fastest (the median over all runs)")
    print(
        f"  every planner at >= {goal:,} iterations/s: "
        + ("yes" if not below else f"no ({', '.join(below)} below)")
    )
    slowest = min(rates, key=rates.get)
    print(
        f"  the slowest, {slowest}, at {rates[slowest] / base:.2f}x weighted RRT's rate "
        f"(weighted RRT {base:,.0f} iterations/s in this run)"
    )


def compose(overrides: list[str]):
    from pathlib import Path

    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    conf = str(Path(__file__).resolve().parents[1] / "conf")
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        return hydra_compose(config_name="config", overrides=overrides)


def bench_ca_rrt(env_id: str = "CARRT/DualHallway-v0", budget: int = 20000) -> None:
    """CA-RRT's wall-clock against weighted RRT's, same instances, same run, one core.

    Both run the full budget (no stop at saturation), so the ratio is the cost of an iteration,
    seeding included. Three states of the policy's view cache:
    "cold", the first run of a process, every view new to the policy (and every occlusion
    pattern new to the process); "warm", a second map in the same process; "sweep", the mean of
    the next ten maps, as a sweep worker runs them. Weighted RRT runs between every two CA-RRT
    runs, so that drift hits both alike. Drawing the tiles, once per process, is timed apart.
    """
    import hydra

    from carrt import view
    from carrt.bc import policy as policy_module

    def timed(planner, instance: int, rng_seed: int):
        prob = Problem.make(env_id, instance)
        gc.freeze()  # as carrt.run does before a run
        start = time.perf_counter()
        result = planner.explore(prob, np.random.default_rng(rng_seed), budget, False)
        return time.perf_counter() - start, result

    cfg = compose(["planner=ca_rrt", f"env.id={env_id}"])
    weighted = hydra.utils.instantiate(compose(["planner=weighted_rrt"]).planner, _convert_="all")
    policy_module.unload_all()  # a new process: the checkpoint is read again
    ca = hydra.utils.instantiate(cfg.planner, _convert_="all")  # trains if missing
    seeds = (0, 1, 2, 3, 4)
    ratios: dict[str, list[float]] = {"cold": [], "warm": [], "sweep": []}
    walls: dict[str, list[float]] = {"weighted_rrt": [], "cold": [], "warm": [], "sweep": []}
    misses: dict[str, list[int]] = {"cold": [], "warm": [], "sweep": []}
    for s in seeds:
        ca.prior.policy.forget()  # a new process: nothing known
        view.forget()
        maps = [("cold", s), ("warm", s + 100)] + [("sweep", s + 200 + 10 * k) for k in range(10)]
        sweep_wall = sweep_weighted = 0.0
        for name, instance in maps:
            w_wall, _ = timed(weighted, instance, instance)
            c_wall, result = timed(ca, instance, instance)
            misses[name].append(result.extras["bc_view_cache_misses"])
            if name == "sweep":
                sweep_wall, sweep_weighted = sweep_wall + c_wall, sweep_weighted + w_wall
                continue
            walls["weighted_rrt"].append(w_wall)
            walls[name].append(c_wall)
            ratios[name].append(c_wall / w_wall)
        walls["sweep"].append(sweep_wall / 10)
        ratios["sweep"].append(sweep_wall / sweep_weighted)
    print(
        f"\n== CA-RRT vs weighted RRT on {env_id}, budget {budget} (full), "
        f"medians over instances {seeds[0]}-{seeds[-1]}, one core =="
    )
    print(f"  weighted_rrt   {statistics.median(walls['weighted_rrt']):8.3f} s per run")
    for name in ("cold", "warm", "sweep"):
        print(
            f"  ca_rrt {name:6s}  {statistics.median(walls[name]):8.3f} s per run   "
            f"{statistics.median(ratios[name]):5.2f}x weighted RRT   "
            f"{statistics.median(misses[name]):5.0f} views through the network"
        )
    view.forget(tiles=True)
    start = time.perf_counter()
    kinds = len(view.atlas(8).tiles)
    drawing = time.perf_counter() - start
    print(
        f"  and once per process, before its first view: drawing the {kinds} kinds of tile "
        f"met, {drawing * 1e3:.0f} ms ({drawing / statistics.median(walls['weighted_rrt']):.2f} "
        "weighted-RRT runs)"
    )


def bench_views(env_id: str = "CARRT/DualHallway-v0") -> None:
    """What one view costs CA-RRT, against one weighted-RRT iteration, measured side by side:
    its signature (which keys the caches); the cloned network on it as CA-RRT runs it (numpy,
    from the signature's tile numbers, softmax and grid included); and, for comparison, its
    image and the network on the image: in numpy, and in torch (one view, and per view in a
    batch of 32), one thread."""
    import hydra
    import torch
    from threadpoolctl import threadpool_limits

    from carrt.bc import PaperCNN
    from carrt.bc.inference import compile_network, on_grid, softmax
    from carrt.view import atlas, kinds_of

    torch.set_num_threads(1)
    threadpool_limits(1, user_api="blas")
    net = PaperCNN().eval()
    engine = compile_network(net)
    problem = Problem.make(env_id, 0)
    sim = problem.sim
    weighted = hydra.utils.instantiate(compose(["planner=weighted_rrt"]).planner, _convert_="all")
    states = _tree_states(sim, 400, np.random.default_rng(0))
    view = sim.first_person_view()
    one, batch = (torch.from_numpy(view[None]), torch.from_numpy(np.stack([view] * 32)))

    sign = sim.fpv.signer()  # as CA-RRT's prior asks it, given the state

    def signature(n: int) -> None:  # new states, as CA-RRT meets them
        for i in range(n):
            sim.restore(states[i % len(states)])
            sign(states[i % len(states)])

    def render(n: int) -> None:
        for i in range(n):
            sim.restore(states[i % len(states)])
            sim.first_person_view()

    signatures = []
    for state in states:
        sim.restore(state)
        signatures.append(sim.view_signature())
    signatures = list(dict.fromkeys(signatures))  # distinct, in order met
    tiles = atlas(8)

    def from_signature(n: int) -> None:  # distinct views, as the cache misses meet them
        for i in range(n):
            kinds = kinds_of(signatures[i % len(signatures)])
            on_grid(softmax(engine.logits_of_tiles(kinds, tiles.tiles)))

    def numpy_network(n: int) -> None:
        for _ in range(n):
            engine.probabilities(view)

    def network(n: int) -> None:
        with torch.inference_mode():
            for _ in range(n):
                net(one)

    def network_batched(n: int) -> None:
        with torch.inference_mode():
            for _ in range(n // 32):
                net(batch)

    def rrt_iteration(n: int) -> None:
        weighted.explore(problem, np.random.default_rng(0), n, stop_at_saturation=False)

    t = interleaved(
        {
            "weighted RRT iteration": (rrt_iteration, 20000),
            "view signature": (signature, 2000),
            "network from the signature": (from_signature, 500),
            "render a view (tile 8)": (render, 1000),
            "network, numpy, on the image": (numpy_network, 500),
            "network, torch, one view": (network, 200),
            "network, torch, per view in 32": (network_batched, 640),
        },
        rounds=3,
    )
    base = t["weighted RRT iteration"]
    print(f"\n== what a view costs, on {env_id}, one core ==")
    for name, sec in t.items():
        print(f"  {name:31s} {sec * 1e6:9.1f} us   {sec / base:7.1f}x a weighted RRT iteration")
    print(f"  ({len(signatures)} distinct views in {len(states)} states; a view new to CA-RRT's")
    print("   policy costs its signature and the network from the signature)")


def _sweep(sweep_dir, seeds: int, *overrides: str) -> float:
    """Wall seconds of one weighted-RRT sweep on DualHallway, as a user runs it."""
    import subprocess
    import sys

    args = [sys.executable, "-m", "carrt.run", "planner=weighted_rrt", "env=dual_hallway", "-m"]
    args += [f"seed=range({seeds})", f"hydra.sweep.dir={sweep_dir}", *overrides]
    start = time.perf_counter()
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def _mean_wall(sweep_dir) -> float:
    import json
    from pathlib import Path

    walls = [json.loads(p.read_text())["wall_s"] for p in Path(sweep_dir).glob("**/run.json")]
    return statistics.mean(walls)


def bench_sweep(workers: int = 2, small: int = 100, large: int = 400, rounds: int = 2) -> None:
    """What a sweep costs beyond its runs: the marginal wall per job against the runs' own.
    Each sweep runs `rounds` times from an empty dir, alternating; the fastest of each counts."""
    import tempfile
    from pathlib import Path

    from carrt.coverage import draw_run
    from carrt.run import build_problem, explore, resolved

    print(f"== sweep: weighted RRT on DualHallway, budget 20000, {workers} workers ==")
    root = Path(tempfile.mkdtemp(prefix="carrt-bench-sweep-"))
    n_jobs = f"hydra.launcher.n_jobs={workers}"
    # (sweep wall, its runs' mean wall_s, its dir) per round; the fastest round of each counts
    sweeps: dict[int, list[tuple[float, float, Path]]] = {small: [], large: []}
    for i in range(rounds):
        for n in (small, large):
            wall = _sweep(root / f"{n}-{i}", n, n_jobs)
            sweeps[n].append((wall, _mean_wall(root / f"{n}-{i}"), root / f"{n}-{i}"))
    (wall_small, run_small, _), (wall_large, run_large, large_dir) = (
        min(sweeps[small]),
        min(sweeps[large]),
    )
    reissue = _sweep(large_dir, large, n_jobs)
    run_wall = (small * run_small + large * run_large) / (small + large)
    marginal = (wall_large - wall_small) / (large - small)
    fixed = wall_small - small * marginal
    per_run = run_wall / workers
    print(
        f"{small} jobs {wall_small:.1f} s, {large} jobs {wall_large:.1f} s: marginal wall per "
        f"job {1000 * marginal:.1f} ms against the runs' own {1000 * per_run:.1f} ms "
        f"(mean wall_s {1000 * run_wall:.1f} ms / {workers} workers)"
    )
    print(
        f"  overhead per job: {marginal / per_run - 1:+.0%} of a run (goal <= +25%); "
        f"fixed start of a sweep: {fixed:.1f} s (goal <= 5 s)"
    )
    print(
        f"  re-issuing the complete {large}-job sweep: {reissue:.1f} s "
        f"({reissue / wall_large:.2f} of running it), "
        f"{1000 * reissue / large:.1f} ms a job, the start included"
    )
    joblib = _sweep(root / "joblib", small, n_jobs, "hydra/launcher=joblib", "hydra/sweeper=basic")
    print(
        f"  the same {small} jobs through Hydra's joblib launcher and basic sweeper: "
        f"{joblib:.1f} s ({joblib / wall_small:.1f}x carrt's launcher)"
    )
    # coverage.png, which a sweep leaves to `python -m carrt.coverage` (coverage=auto)
    from hydra import compose, initialize_config_dir

    conf = Path(__file__).resolve().parent.parent / "conf"
    with initialize_config_dir(config_dir=str(conf), version_base="1.3"):
        cfg = resolved(compose("config", overrides=["planner=weighted_rrt", "seed=1"]))
    problem, result, wall = explore(cfg)
    record = {"planner": "weighted_rrt", "iterations": result.iterations}
    record["positions_found"] = result.positions_found
    draws = []
    for _ in range(3):
        start = time.perf_counter()
        draw_run(root, build_problem(cfg), record, result.discoveries)
        draws.append(time.perf_counter() - start)
    print(
        f"  coverage.png of one run: {statistics.median(draws) / run_wall:.2f} of a run's "
        "wall (why sweeps draw it on demand)"
    )


def bench_bugs(env_id: str = "CARRT/DualHallway-v0", budget: int = 20000, rounds: int = 5) -> None:
    """What detecting planted bugs costs (issue #14's goal: at most 10% of weighted RRT's
    iterations per second): weighted RRT on the same bugged instances, with the monitor checking
    every new node and without one, to the full budget (no stop once found), so that both do
    the same expansions. (A crash bug is left out: without a monitor nothing would record it;
    its try/except around the step is in both.) One core."""
    from carrt.bugs import Monitor, make_env

    weighted = _planner_configs()["weighted_rrt"]
    kinds = ["wall_gap", "softlock", "key_skip"]
    seeds = (0, 1, 2)
    made = []
    for s in seeds:
        cfg = {"seed": s, "instance": s, "env": {"id": env_id, "kwargs": {}}}
        env = make_env({**cfg, "bug": {"name": "bench", "kinds": kinds}})
        sim = Simulator(env)
        made.append((s, sim, sim.snapshot(), list(env.unwrapped.bugs)))
    found: list[int] = []
    # the worst case: as many bugs that never show, each checked on every new node all run long
    from carrt.bugs import Bug

    never = [Bug(k, k, "never shows", [(-1, -1)], region=frozenset({(-1, -1)})) for k in kinds[:2]]

    def runs(monitored: bool, pending: bool = False):
        def run(n: int) -> None:
            for _ in range(n):
                for s, sim, start, bugs in made:
                    watched = [*never, bugs[2]] if pending else bugs
                    monitor = Monitor(watched, sim) if monitored else None
                    problem = Problem(sim=sim, env_id=env_id, instance=s, start=start)
                    problem.monitor = monitor
                    weighted.explore(
                        problem, np.random.default_rng(s), budget, stop_at_saturation=False
                    )
                    if monitor is not None and not pending:
                        found.append(len(bugs) - monitor.pending)

        return run

    times = interleaved(
        {
            "without": (runs(False), 1),
            "with": (runs(True), 1),
            "never found": (runs(True, pending=True), 1),
        },
        rounds,
    )
    per_run = budget * len(seeds)
    print(
        f"\n== bug detection: weighted RRT on {env_id} with {', '.join(kinds)} planted, "
        f"budget {budget} (full), {len(seeds)} instances, median of {rounds} rounds, one core =="
    )
    print(f"  without detection              {per_run / times['without']:12,.0f} iterations/s")
    print(f"  with detection (the monitor)   {per_run / times['with']:12,.0f} iterations/s")
    print(
        f"  ratio                          {times['with'] / times['without']:12.3f}x "
        f"(goal: at most 1.10x; bugs found {statistics.median(found):.0f} of {len(kinds)} "
        "a run, median)"
    )
    print(
        f"  worst case: bugs never found   {per_run / times['never found']:12,.0f} iterations/s"
        f"   ratio {times['never found'] / times['without']:.3f}x"
    )


def bench_collector(env_id: str = "CARRT/DualHallway-v0", budget: int = 20000) -> None:
    """What Python's cyclic garbage collector would cost a run: each planner's explore as it
    runs (the collector paused, `carrt.planners.base.collector_paused`) against the same
    explore with the collector running, on maps met before, the same map and stream back to
    back (in turn first), in five rounds over three maps: the median of the fifteen pairs'
    ratios, which drift cancels out of."""
    planners = {
        name: planner
        for name, planner in _planner_configs().items()
        if name in ("weighted_rrt", "frontier", "go_explore", "ca_frontier", "ca_go_explore")
    }
    maps = {
        name: [Problem.make(env_id, 6000 + 10 * k + i) for i in range(3)]
        for k, name in enumerate(planners)
    }
    gc.freeze()

    def run(planner, prob, seed: int, paused: bool) -> float:
        explore = type(planner).explore if paused else type(planner).explore.__wrapped__
        start = time.perf_counter()
        explore(planner, prob, np.random.default_rng(seed), budget, stop_at_saturation=False)
        return time.perf_counter() - start

    for name, planner in planners.items():  # every map and view met once
        for i, prob in enumerate(maps[name]):
            run(planner, prob, i, True)
    ratios: dict[str, list[float]] = {name: [] for name in planners}
    rates: dict[str, list[float]] = {name: [] for name in planners}
    for r in range(5):
        for name, planner in planners.items():
            for i, prob in enumerate(maps[name]):
                order = (True, False) if (r + i) % 2 == 0 else (False, True)
                wall = {paused: run(planner, prob, i, paused) for paused in order}
                ratios[name].append(wall[True] / wall[False])
                rates[name].append(budget / wall[True])
    print(
        f"\n== the cyclic garbage collector paused during a run or running, {env_id}, "
        f"budget {budget}, maps met before, 15 pairs each =="
    )
    for name in planners:
        ratio = statistics.median(ratios[name])
        print(
            f"  {name:17s} paused {statistics.median(rates[name]):9,.0f} iterations/s   "
            f"paused/running wall {ratio:5.2f}x (pairs {min(ratios[name]):.2f}-"
            f"{max(ratios[name]):.2f}x)"
        )


# One process's share of `bench_compiled`: each planner on its own maps, three to warm up and
# three timed, as `bench_planners` times them; prints seconds per timed run, per planner.
_COMPILED_WORKER = """
import gc, json, sys, time
import numpy as np, hydra
from carrt.bench import compose
from carrt.planners import Problem
names, budget = sys.argv[1].split(","), int(sys.argv[2])
planners = {n: hydra.utils.instantiate(compose([f"planner={n}"]).planner, _convert_="all")
            for n in names}
maps = {n: [Problem.make("CARRT/DualHallway-v0", 5000 + 10 * k + i) for i in range(6)]
        for k, n in enumerate(names)}
gc.freeze()
out = {}
for n, planner in planners.items():
    walls = []
    for i, prob in enumerate(maps[n]):
        start = time.perf_counter()
        planner.explore(prob, np.random.default_rng(i), budget, stop_at_saturation=False)
        walls.append(time.perf_counter() - start)
    out[n] = sorted(walls[3:])[1]
print(json.dumps(out))
"""


def bench_compiled(budget: int = 20000, rounds: int = 3) -> None:
    """The hot modules compiled (carrt.compiled) against the same modules as Python: the same
    planners on the same maps and streams, in alternating processes (CARRT_COMPILED=1 and 0),
    the median of `rounds` each. Skipped unless the modules are built."""
    import json
    import os
    import subprocess
    import sys

    from carrt import compiled

    print(f"\n== the hot modules compiled against as Python, DualHallway, budget {budget} ==")
    if not compiled.built():
        print("  skipped: the hot modules are not built (make compiled)")
        return
    names = ["weighted_rrt", "frontier", "go_explore", "ca_rrt", "ca_frontier", "ca_go_explore"]
    times: dict[str, dict[str, list[float]]] = {"1": {}, "0": {}}
    for _ in range(rounds):
        for mode in ("1", "0"):
            done = subprocess.run(
                [sys.executable, "-c", _COMPILED_WORKER, ",".join(names), str(budget)],
                env={**os.environ, compiled.ENV: "require" if mode == "1" else "0"},
                capture_output=True,
                text=True,
                check=True,
            )
            for name, wall in json.loads(done.stdout.splitlines()[-1]).items():
                times[mode].setdefault(name, []).append(wall)
    for name in names:
        fast, slow = (statistics.median(times[m][name]) for m in ("1", "0"))
        print(
            f"  {name:17s} compiled {budget / fast:9,.0f} iterations/s   as Python "
            f"{budget / slow:9,.0f}   {slow / fast:4.2f}x"
        )


def bench_atari(game: str = "MontezumaRevenge", iterations: int = 2000, rounds: int = 3) -> None:
    """An Atari game's cost per iteration over ALE's own floor, measured side by side: the raw
    ALE (4 frames of `act`; restore, 4 frames, clone: what any restoring search pays), the
    contract's restore + step + snapshot (carrt.games.atari), and RRT, weighted RRT and
    Go-Explore (carrt's variant and the Montezuma preset, on Montezuma) and Frontier through the
    contract (whole runs of `iterations`, per iteration)."""
    from omegaconf import OmegaConf

    from carrt.games.atari import ALE_STATE, AtariGame, make_problem
    from carrt.games.cells import CellSpec
    from carrt.games.weights import GameWeights
    from carrt.planners import RRT

    env_id = f"ALE/{game}-v5"
    cell = CellSpec("montezuma", "montezuma") if game == "MontezumaRevenge" else None
    cell = cell or CellSpec("downscaled", "downscaled")
    sim = AtariGame(env_id, cell)
    ale = sim.ale
    rng = np.random.default_rng(0)
    # emulator states as a tree holds them: reached by random actions from earlier ones
    states = [sim.snapshot()]
    while len(states) < 200:
        sim.restore(states[int(rng.integers(len(states)))])
        if not sim.step(int(rng.integers(sim.n_actions))):
            states.append(sim.snapshot())
    raw = [s[ALE_STATE] for s in states]
    picks = rng.integers(len(states), size=iterations).tolist()
    acts = [sim.actions[a] for a in rng.integers(sim.n_actions, size=iterations).tolist()]

    def frames_only(n: int) -> None:
        for i in range(n):
            if i % 100 == 0:  # now and then, so that no game ends on the way
                ale.restoreState(raw[picks[i % iterations]])
            for _ in range(4):
                ale.act(acts[i % iterations])

    def floor(n: int) -> None:
        for i in range(n):
            ale.restoreState(raw[picks[i % iterations]])
            for _ in range(4):
                ale.act(acts[i % iterations])
            ale.cloneState()

    def contract(n: int) -> None:
        for i in range(n):
            sim.restore(states[picks[i % iterations]])
            sim.step(int(rng.integers(sim.n_actions)))
            sim.snapshot()

    env = {
        "id": env_id,
        "frameskip": 4,
        "repeat_action_probability": 0.0,
        "full_action_space": True,
        "max_frames_per_episode": 108000,
        "life_loss": "ends",
    }
    cell_cfg = {"name": cell.name, "kind": cell.kind}
    planners = {
        "rrt": lambda: RRT(GameWeights([1.0] * 18), name="rrt"),
        "weighted_rrt": lambda: RRT(
            GameWeights(
                [0.04, 0.06, 0.10, 0.17, 0.17, 0.10]
                + [0.03] * 4
                + [0.02, 0.08, 0.08, 0.02]
                + [0.01] * 4
            ),
            name="weighted_rrt",
        ),
    }

    def composed(*overrides: str) -> Callable[[], object]:
        """A planner as `carrt.run` builds it from its config on this game."""
        import hydra

        from carrt.run import game_planner_config, resolved

        cfg = compose(["env=atari", f"env.game={game}", f"cell={cell.name}", *overrides])
        planner = game_planner_config(OmegaConf.create(resolved(cfg)["planner"]))
        return lambda: hydra.utils.instantiate(planner, _convert_="all")

    # Go-Explore: carrt's variant (the hand weights over the 18 actions) and the Montezuma
    # preset, each an exploration of 100 steps from a restored cell, cloning the states kept
    if game == "MontezumaRevenge":  # (their cell: Montezuma's domain knowledge)
        planners["go_explore"] = composed("planner=go_explore", "weights=atari")
        planners["go_explore_ref_montezuma"] = composed("planner=go_explore_ref_montezuma")
    # Frontier: a restore per pair, its action held until the cell changes, a clone per new cell
    planners["frontier"] = composed("planner=frontier")

    def planner_run(make: Callable[[], object]) -> Callable[[int], None]:
        problem = make_problem(env, cell_cfg, 0)  # built once: a run starts from its start

        def go(n: int) -> None:
            make().explore(problem, np.random.default_rng(0), n)

        return go

    contenders = {
        "ALE: 4 frames of act": (frames_only, iterations),
        "ALE floor: restore + 4 frames + clone": (floor, iterations),
        "AtariGame restore + step + snapshot": (contract, iterations),
        **{f"{name} (a whole run)": (planner_run(m), iterations) for name, m in planners.items()},
    }
    t = interleaved(contenders, rounds)
    base = t["ALE floor: restore + 4 frames + clone"]
    print(f"atari: {game}, {iterations} iterations, median of {rounds} rounds, interleaved")
    for name, sec in t.items():
        print(f"  {name:40s} {sec * 1e6:9.1f} us/iteration   {sec / base:5.2f}x ALE's floor")


# The Atari experiment's sweeps (the Makefile's ATARI): atari.yaml's planners on every game, and
# atari_montezuma.yaml's, which need Montezuma's demonstration
ATARI_SWEEPS = ("atari", "atari_montezuma")


def bench_atari_sweep(iterations: int = 20000, cores: int = 2) -> None:
    """What the Atari experiment (ATARI_SWEEPS: experiments/figure/atari.yaml and
    atari_montezuma.yaml) costs, for sizing it: per game and planner each sweep lists, one run
    of `iterations` (carrt.run's, composed as the sweep composes it) and the CPU time it took
    per iteration (time.process_time: the core's share the run had, which other processes on
    the machine inflate less than its wall time; a seeder's steps, CA-RRT's rollouts, count in
    it), beside the CPU time of ALE's own 4 frames in the same process; then the whole
    experiment at those costs (each sweep's seeds x its budget, per game and planner) on
    `cores` cores, and how many (game, planner) pairs an hour holds."""
    from pathlib import Path

    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from carrt.games.atari import AtariGame
    from carrt.games.cells import CellSpec
    from carrt.run import explore

    # the sweeps' own lists, as Hydra's config holds them
    conf = str(Path(__file__).resolve().parents[1] / "conf")
    sweeps = []
    for name in ATARI_SWEEPS:
        with initialize_config_dir(config_dir=conf, version_base="1.3"):
            figure = hydra_compose(
                config_name="config", overrides=[f"+figure={name}"], return_hydra_config=True
            )
        params = figure.hydra.sweeper.params
        parsed = OverridesParser.create().parse_overrides([f"seed={params['seed']}"])[0]
        sweeps.append(
            (
                name,
                str(params["+atari_game"]).split(","),
                str(params["planner"]).split(","),
                len(list(parsed.sweep_iterator())),
                int(figure.budget),
            )
        )

    ale = AtariGame("ALE/MontezumaRevenge-v5", CellSpec("montezuma", "montezuma")).ale
    start = time.process_time()
    for i in range(iterations):
        if i % 100 == 0:
            ale.reset_game()
        for _ in range(4):
            ale.act(ale.getLegalActionSet()[i % 18])
    frames = (time.process_time() - start) / iterations
    files = " and ".join(f"experiments/figure/{name}.yaml" for name in ATARI_SWEEPS)
    print(
        f"atari sweep ({files}): one run of {iterations} iterations per game and planner, "
        "CPU time per iteration"
    )
    print(f"  {'ALE: 4 frames of act (MontezumaRevenge)':44s} {frames * 1e3:6.3f} ms")
    costs, runs = [], []  # per pair: CPU s per iteration; iterations of the whole sweep
    for name, games, planners, seeds, budget in sweeps:
        for game in games:
            for planner in planners:
                cfg = compose(
                    [f"+figure={name}", f"+atari_game={game}", f"planner={planner}"]
                    + [f"budget={iterations}", "progress=false"]
                )
                start = time.process_time()
                explore(cfg)
                sec = (time.process_time() - start) / iterations
                costs.append(sec)
                runs.append(seeds * budget)
                label = f"{cfg.env.game} {planner}"
                print(f"  {label:44s} {sec * 1e3:6.3f} ms   {sec / frames:5.2f}x ALE's 4 frames")
    total = sum(c * n for c, n in zip(costs, runs, strict=True))
    shapes = sorted({(seeds, budget) for *_, seeds, budget in sweeps})
    size = ", ".join(f"{seeds} seeds x {budget} iterations" for seeds, budget in shapes)
    print(
        f"  the sweep: {len(costs)} (game, planner) pairs x {size}: "
        f"{total:,.0f} CPU s, {total / cores / 60:.1f} min on {cores} cores"
    )
    mean = statistics.mean(costs)
    pair = mean * statistics.mean(runs)
    print(
        f"  a pair costs {pair / cores / 60:.1f} min on {cores} cores at the mean cost "
        f"({mean * 1e3:.3f} ms/iteration): an hour holds {3600 * cores / pair:.1f} pairs"
    )


SECTIONS: dict[str, Callable[[], None]] = {
    "atari": bench_atari,
    "atari_sweep": bench_atari_sweep,
    "sim": bench_sim,
    "planners": bench_planners,
    "ca_rrt": bench_ca_rrt,
    "views": bench_views,
    "sweep": bench_sweep,
    "bugs": bench_bugs,
    "compiled": bench_compiled,
    "collector": bench_collector,
}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--only", choices=sorted(SECTIONS), action="append", help="run one section")
    args = parser.parse_args(argv)
    from carrt import compiled

    print(f"carrt: {compiled.summary()} (python -m carrt.compiled status)")
    for name in args.only or list(SECTIONS):
        SECTIONS[name]()


if __name__ == "__main__":
    main()
