"""One exploration run -> one run dir. The Hydra entry point of every experiment.

    python -m carrt.run                                   # the defaults (conf/config.yaml)
    python -m carrt.run planner=rrt env=sideways seed=3
    python -m carrt.run -m planner=rrt,weighted_rrt env=sideways seed='range(100)'

Compose, instantiate, run, record: the planner is built from `conf/planner/*.yaml`, the env from
`conf/env/*.yaml`, and the record is written into Hydra's run dir (see `carrt.records`).
"""

from __future__ import annotations

import gc
import hashlib
import importlib
import json
import os
import platform
import resource
import sys
import time
from importlib import metadata
from pathlib import Path
from typing import Any

import gymnasium as gym
import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from hydra.errors import InstantiationException
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

import carrt.envs  # noqa: F401  (registers the paper's ids)
from carrt import records
from carrt.coverage import save_coverage
from carrt.planners.base import ExplorationResult, Problem
from carrt.reach import reachable_positions
from carrt.sim import Simulator
from carrt.sweep import clear_failure, record_failure

PACKAGES = ("carrt", "minigrid", "gymnasium", "numpy", "torch", "hydra-core", "pandas")
# Independent streams from one seed: the map instance is minigrid's own seeding of `instance`;
# the planner draws from this spawn of the seed.
PLANNER_STREAM = 1


def planner_rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(PLANNER_STREAM,)))


def versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def config_hash(cfg: DictConfig) -> str:
    """Hash of the resolved config: equal hashes <=> the same run."""
    data = OmegaConf.to_container(cfg, resolve=True)
    data.pop("progress", None)  # how a run reports itself does not change it
    text = json.dumps(data, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _positive_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
        raise ValueError(f"{name}={value!r} is not valid: it must be a positive integer")
    return value


def _non_negative_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError(f"{name}={value!r} is not valid: it must be a non-negative integer")
    return value


def build_problem(cfg: DictConfig) -> Problem:
    # Imported here, not only at the top: a joblib worker receives `main` pickled by value from
    # `__main__` and never runs this module's imports, and the import registers the paper's ids.
    # (import_module, not an import statement, so that no linter takes it for a duplicate.)
    importlib.import_module("carrt.envs")
    instance = _non_negative_int("instance", cfg.instance)
    env = gym.make(cfg.env.id, **OmegaConf.to_container(cfg.env.kwargs, resolve=True))
    env.reset(seed=instance)
    sim = Simulator(env)
    return Problem(
        sim=sim, env_id=cfg.env.id, instance=instance, reachable=reachable_positions(env)
    )


def explore(
    cfg: DictConfig, show_progress: bool = False
) -> tuple[Problem, ExplorationResult, float]:
    """Build the problem and the planner from `cfg` and run it; returns its wall time too."""
    budget = _positive_int("budget", cfg.budget)
    seed = _non_negative_int("seed", cfg.seed)
    problem = build_problem(cfg)
    planner = hydra.utils.instantiate(cfg.planner, _convert_="all")
    bar = None
    if show_progress:
        from tqdm import tqdm

        bar = tqdm(total=budget, unit="it", desc=f"{planner.name} {cfg.env.name}", leave=False)

    def progress(done: int, found: int) -> None:
        bar.n = done
        bar.set_postfix(found=f"{found}/{len(problem.reachable)}", refresh=False)
        bar.refresh()

    # What exists now (torch, the policy, the problem) lives as long as the run: out of the
    # collector's sight, a full collection during the run costs milliseconds, not ~0.25 s.
    gc.freeze()
    start = time.perf_counter()
    try:
        result = planner.explore(
            problem,
            planner_rng(seed),
            budget,
            stop_at_saturation=bool(cfg.stop_at_saturation),
            progress=progress if bar is not None else None,
        )
    finally:
        if bar is not None:
            bar.close()
    return problem, result, time.perf_counter() - start


def existing_record(cfg: DictConfig, run_dir: Path) -> dict[str, Any] | None:
    """The record of this very run if `run_dir` already holds it complete (resume), else None.

    A complete run dir of another config is never overwritten: that is an error.
    """
    if not (run_dir / records.RUN_JSON).exists():
        return None
    record = records.read_record(run_dir)
    if record["config_hash"] != config_hash(cfg):
        raise ValueError(
            f"{run_dir} already holds a complete run of another config (config_hash "
            f"{record['config_hash']}, this one {config_hash(cfg)}); it is left as it is: "
            "choose another hydra.run.dir / hydra.sweep.dir"
        )
    return record


def run(cfg: DictConfig, run_dir: Path, show_progress: bool = False) -> dict[str, Any]:
    """One exploration run, recorded in `run_dir`; returns the record.

    A run whose complete record is already in `run_dir` is not run again (so re-issuing an
    interrupted sweep continues where it stopped); its record is returned with `resumed`.
    """
    done = existing_record(cfg, run_dir)
    if done is not None:
        return {**done, "resumed": True}
    # temporary files of a job killed mid-write (SIGKILL leaves no chance to remove them)
    for leftover in run_dir.glob(".*.tmp") if run_dir.is_dir() else ():
        leftover.unlink(missing_ok=True)
    problem, result, wall = explore(cfg, show_progress)
    planner_name = cfg.planner.name
    record = {
        "schema": records.SCHEMA,
        "env_id": problem.env_id,
        "env": cfg.env.name,
        "instance": problem.instance,
        "planner": planner_name,
        "seed": cfg.seed,
        "budget": cfg.budget,
        "stop_at_saturation": bool(cfg.stop_at_saturation),
        "reachable_total": len(problem.reachable),
        "positions_seeded": result.positions_seeded,
        "positions_found": result.positions_found,
        "saturated_at": result.saturated_at,
        "iterations": result.iterations,
        "env_steps": result.env_steps,
        "tree_size": result.tree_size,
        "wall_s": round(wall, 4),
        # the process's peak so far: in a reused joblib worker it covers its earlier jobs too
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "versions": versions(),
        "config_hash": config_hash(cfg),
        "config": OmegaConf.to_container(cfg, resolve=True),
        "extras": result.extras,
    }
    run_dir.mkdir(parents=True, exist_ok=True)
    records.write_discoveries(run_dir / records.DISCOVERIES, result.discoveries)
    save_coverage(
        run_dir / records.COVERAGE,
        _start_view(problem),
        result.discoveries,
        problem.reachable,
        max(result.iterations, 1),
        f"{planner_name} on {problem.env_id} #{problem.instance}: "
        f"{result.positions_found}/{len(problem.reachable)} in {result.iterations} iterations",
    )
    records.write_json(run_dir / records.RUN_JSON, record)  # last: marks the dir complete
    return record


def _start_view(problem: Problem):
    """The env at its start state, for drawing the map."""
    problem.sim.restore(problem.start)
    return problem.sim.env


def summary_line(record: dict[str, Any], run_dir: Path) -> str:
    if record.get("resumed"):
        return f"complete already, not run again: {run_dir / records.RUN_JSON}"
    sat = record["saturated_at"]
    saturated = f"saturated at iteration {sat}" if sat is not None else "not saturated"
    return (
        f"{record['planner']} on {record['env_id']} instance {record['instance']} seed "
        f"{record['seed']}: {record['positions_found']}/{record['reachable_total']} positions, "
        f"{saturated} (budget {record['budget']}), {record['env_steps']} env steps, "
        f"{record['wall_s']:.2f} s -> {run_dir / records.COVERAGE}"
    )


def _root_message(error: BaseException) -> str:
    """The message of the error that started it all (Hydra wraps errors raised while building)."""
    while error.__cause__ is not None or (
        isinstance(error, InstantiationException) and error.__context__ is not None
    ):
        error = error.__cause__ or error.__context__
    return str(error)


@hydra.main(version_base="1.3", config_path="../conf", config_name="config")
def main(cfg: DictConfig) -> None:
    hydra_cfg = HydraConfig.get()
    run_dir = Path(hydra_cfg.runtime.output_dir)
    single = hydra_cfg.mode == RunMode.RUN
    interactive = single and bool(cfg.progress) and sys.stderr.isatty()
    try:
        record = run(cfg, run_dir, show_progress=interactive)
        clear_failure(run_dir)
    except Exception as e:
        if not single:
            # one failing job must not stop the others: record it, report it, go on
            # (carrt.sweep.FailureReport lists the failures and exits non-zero at the end)
            path = record_failure(run_dir, list(hydra_cfg.overrides.task), e)
            print(
                f"FAILED {' '.join(hydra_cfg.overrides.task)}: {_root_message(e)} ({path})",
                file=sys.stderr,
                flush=True,
            )
            return
        if not isinstance(e, ValueError | InstantiationException):
            raise
        # bad input: one clear message, no traceback, and nothing written
        print(f"carrt.run: error: {_root_message(e)}", file=sys.stderr)
        sys.exit(2)
    # one write of the whole line: parallel workers share the pipe, and a single write below
    # PIPE_BUF never interleaves with another
    sys.stdout.flush()
    os.write(sys.stdout.fileno(), (summary_line(record, run_dir) + "\n").encode())


if __name__ == "__main__":
    main()
