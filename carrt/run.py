"""One exploration run -> one run dir. The Hydra entry point of every experiment.

    python -m carrt.run                                   # the defaults (conf/config.yaml)
    python -m carrt.run planner=rrt env=sideways seed=3
    python -m carrt.run planner=rrt,weighted_rrt env=sideways -m seed='range(100)'

Compose, instantiate, run, record: the planner is built from `conf/planner/*.yaml`, the env from
`conf/env/*.yaml`, and the record is written into Hydra's run dir (see `carrt.records`). A run
reads its config as the resolved plain container (`resolved`), which is what its record holds
and its hash covers, so that a sweep's launcher (`carrt.jobs`) can hand a run its config
without building a DictConfig per job.
"""

from __future__ import annotations

import contextlib
import gc
import hashlib
import inspect
import json
import os
import platform
import resource
import sys
import time
from collections.abc import Mapping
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

from carrt import bugs, compiled, provenance, records, schema
from carrt.checkpoint import FILE as CHECKPOINT_FILE
from carrt.checkpoint import Checkpoint, Interrupted
from carrt.checks import integer
from carrt.cli import hydra_argv
from carrt.coverage import draw_curve, draw_run
from carrt.games.contract import check_supports
from carrt.planners.base import ExplorationResult, Problem
from carrt.reach import reachable_positions
from carrt.sim import Simulator
from carrt.sweep import clear_failure, record_failure

schema.register()  # (also at Hydra's plugin scan: every process that composes has it)
PACKAGES = ("carrt", "minigrid", "gymnasium", "numpy", "torch", "hydra-core", "pandas")
# Independent streams from one seed: the map instance is minigrid's own seeding of `instance`;
# the planner draws from this spawn of the seed.
PLANNER_STREAM = 1
# How a run reports itself does not change it: these keys are not part of its hash.
UNHASHED = ("progress", "coverage", "checkpoint_every_s")
# `bug=none` (no bugs) is hashed as a config from before bugs existed: every earlier run keeps
# its hash, and a complete sweep stays complete.
NO_BUG = "none"
COVERAGE_CHOICES = ("auto", True, False)


def planner_rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(PLANNER_STREAM,)))


_FROZEN = False  # whether this process has frozen its long-lived objects (see explore)
_VERSIONS: dict[str, str] = {}  # once per process (a plain dict: launchers pickle `main`)


def versions() -> dict[str, str]:
    if not _VERSIONS:
        _VERSIONS["python"] = platform.python_version()
        for name in PACKAGES:
            try:
                _VERSIONS[name] = metadata.version(name)
            except metadata.PackageNotFoundError:
                _VERSIONS[name] = "not installed"
        # what ran compiled (carrt.compiled): the same records either way, not the same wall_s
        _VERSIONS["carrt_compiled"] = compiled.summary()
    return dict(_VERSIONS)


def resolved(cfg: DictConfig | Mapping[str, Any]) -> dict[str, Any]:
    """The run's config as a plain container, every interpolation resolved."""
    if isinstance(cfg, DictConfig):
        return OmegaConf.to_container(cfg, resolve=True)
    return dict(cfg)


def config_hash(cfg: DictConfig | Mapping[str, Any]) -> str:
    """Hash of the resolved config: equal hashes <=> the same run."""
    data = {k: v for k, v in resolved(cfg).items() if k not in UNHASHED}
    if not bugs.kinds_of(data):
        data.pop("bug", None)
    _drop_no_cell(data)
    text = json.dumps(data, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _drop_no_cell(data: dict[str, Any]) -> None:
    """A config without a cell (every minigrid run: its cell is the agent's position) is hashed
    as a config from before cells existed (`carrt.games`), so that every earlier run keeps its
    hash; so is a planner's key that only a game reads, null on minigrid (Frontier's `hold`)."""
    if data.get("cell", 0) is None:
        data.pop("cell")
    planner = data.get("planner")
    if isinstance(planner, dict) and any(
        k in planner and planner[k] is None for k in records.GAME_ONLY_PLANNER_KEYS
    ):  # a copy: the caller's config is left as it is
        data["planner"] = {
            k: v
            for k, v in planner.items()
            if not (k in records.GAME_ONLY_PLANNER_KEYS and v is None)
        }


# The ground truth of the maps a process has met: the planners of a sweep share a map.
_REACHABLE: dict[tuple[str, str, int], frozenset[tuple[int, int]]] = {}
_REACHABLE_KEPT = 64


def _reachable(env: gym.Env, env_id: str, kwargs: dict, instance: int) -> frozenset:
    key = (env_id, json.dumps(kwargs, sort_keys=True, default=str), instance)
    if key not in _REACHABLE:
        if len(_REACHABLE) >= _REACHABLE_KEPT:
            _REACHABLE.pop(next(iter(_REACHABLE)))
        _REACHABLE[key] = reachable_positions(env)
    return _REACHABLE[key]


# The planners' configs a process has built planners from: instantiate copies what it is given,
# so that the DictConfig of a config a worker meets again is made once.
_PLANNER_CONFIGS: dict[str, DictConfig] = {}
# Hydra's conversion of nested configs, held by the config itself: instantiate merges any keyword
# argument into its copy of the config, a second copy and a merge for every planner built.
_CONVERT = {"_convert_": "all"}


def _planner_config(planner: Mapping[str, Any]) -> DictConfig:
    """The planner's config as `hydra.utils.instantiate(config)` builds it with
    `_convert_="all"` (plain dicts and lists for its nested configs)."""
    if isinstance(planner, DictConfig):
        return OmegaConf.merge(planner, _CONVERT)
    key = json.dumps(planner, sort_keys=True, default=str)
    if key not in _PLANNER_CONFIGS:
        if len(_PLANNER_CONFIGS) >= _REACHABLE_KEPT:
            _PLANNER_CONFIGS.pop(next(iter(_PLANNER_CONFIGS)))
        _PLANNER_CONFIGS[key] = OmegaConf.create({**planner, **_CONVERT})
    return _PLANNER_CONFIGS[key]


def build_problem(cfg: DictConfig | Mapping[str, Any]) -> Problem:
    cfg = resolved(cfg)
    instance = integer("instance", cfg["instance"], minimum=0)
    env_id, kwargs = cfg["env"]["id"], cfg["env"]["kwargs"]
    if is_game(cfg):
        return _game_problem(cfg, instance)
    if cfg.get("cell") is not None:
        raise ValueError(
            f"cell={cfg['cell'].get('name')} is not valid on env={cfg['env']['name']}: cells are "
            "an Atari game's (env=atari); a minigrid game's cell is the agent's position"
        )
    if bugs.kinds_of(cfg):
        return _bugged_problem(cfg, env_id, kwargs, instance)
    return Problem.make(
        env_id,
        instance,
        ground_truth=lambda env: _reachable(env, env_id, kwargs, instance),
        **kwargs,
    )


def is_game(cfg: Mapping[str, Any]) -> bool:
    """Whether the config's env is an Atari game (carrt/games/conf/env/atari.yaml: its schema's
    `game` key) rather than a minigrid map."""
    return "game" in cfg["env"]


def _game_problem(cfg: dict[str, Any], instance: int) -> Problem:
    """An Atari game's problem (carrt.games.atari); planted bugs are minigrid's only."""
    from carrt.games.atari import make_problem

    if bugs.kinds_of(cfg):
        raise ValueError(
            f"bug={cfg['bug']['name']} is not valid on env={cfg['env']['name']}: planted bugs are "
            "minigrid's; choose bug=none"
        )
    return make_problem(cfg["env"], cfg.get("cell"), instance)


FIXED_PRIOR = "carrt.planners.FixedPrior"


def game_planner_config(planner: DictConfig) -> DictConfig:
    """A planner's config for a game beyond minigrid: its fixed action weights built as
    `carrt.games.weights.GameWeights` (one per action of the game; minigrid's `FixedPrior`
    validates its 7). The record keeps the config as composed."""
    prior = planner.get("prior") if isinstance(planner, DictConfig) else None
    if not isinstance(prior, DictConfig) or prior.get("_target_") != FIXED_PRIOR:
        return planner
    planner = planner.copy()
    planner.prior._target_ = "carrt.games.weights.GameWeights"
    return planner


def check_planner(planner: Any, problem: Problem) -> None:
    """One line (a ValueError) when the planner cannot run on the problem's game: its kind, its
    ground truth, its position (carrt.games.contract), or sticky actions under a planner that
    restores states."""
    game = problem.sim
    check_supports(planner, game, problem.reachable is not None)
    name = getattr(planner, "name", type(planner).__name__)
    sticky = getattr(game, "repeat_action_probability", 0.0)
    if sticky and getattr(planner, "restores", True):
        raise ValueError(
            f"env.repeat_action_probability={sticky} is not valid under planner {name}, which "
            "restores states: the ALE state does not hold the last action that sticky actions "
            "repeat, so a restored state does not step as it did; choose 0.0"
        )
    if getattr(planner, "needs_position", False) and not getattr(game, "has_position", True):
        from carrt.games.atari import GAMES

        raise ValueError(
            f"planner {name} samples positions, and carrt knows no player position of "
            f"{problem.env_id}: it runs on env.game= {', '.join(GAMES)}"
        )


def game_outcomes(problem: Problem, result: ExplorationResult) -> dict[str, Any]:
    """What an Atari run's record holds beside a minigrid run's: the frames, the cells found,
    the rooms found (where the game has a room byte), the best score and the lives lost."""
    game = problem.sim
    if getattr(game, "kind", "minigrid") == "minigrid":
        return {}
    rooms = sorted(game.rooms.items(), key=lambda kv: (kv[1], str(kv[0])))
    return {
        "game": game.name,
        "cell": game.cell_spec.name,
        "frames": result.env_steps * game.frameskip,
        "cells_found": result.positions_found,
        "rooms_found": len(rooms) if game.has_rooms else None,
        # each room with the env step that first reached it (Montezuma's: [level, room])
        "rooms": [[list(r) if isinstance(r, tuple) else r, step] for r, step in rooms],
        "best_score": game.best_score,
        "lives_lost": game.lives_lost,
    }


def region_outcomes(problem: Problem, discoveries: list[tuple[int, int, int]]) -> dict:
    """Per region the map names (`regions()` of the env, e.g. Distractors' hallways without
    the distractor doors): its reachable total, how many of it were found, and the iteration
    at which the last was (None while some are missing)."""
    env = getattr(problem.sim, "env", None)
    named = getattr(env.unwrapped, "regions", None) if env is not None else None
    out = {}
    for name, cells in (named() if callable(named) else {}).items():
        target = frozenset(cells) & problem.reachable
        found_at = [it for it, x, y in discoveries if (x, y) in target]
        out[name] = {
            "total": len(target),
            "found": len(found_at),
            "saturated_at": max(found_at) if len(found_at) == len(target) and target else None,
        }
    return out


def _bugged_problem(cfg: dict[str, Any], env_id: str, kwargs: dict, instance: int) -> Problem:
    """The problem with the config's bugs planted (carrt.bugs.make_env, as the replay builds
    it), its ground truth searched on the bugged map, and their monitor."""
    integer("seed", cfg["seed"], minimum=0)
    try:
        env = bugs.make_env(cfg)
    except bugs.BugPlacementError:
        raise
    except Exception:
        Simulator.make(env_id, instance, **kwargs)  # bad env input: the Simulator's message
        raise
    sim = Simulator(env)
    key = json.dumps({"kwargs": kwargs, "bug": cfg["bug"], "seed": cfg["seed"]}, sort_keys=True)
    reachable = _reachable(env, env_id, json.loads(key), instance)
    monitor = bugs.Monitor(list(sim.env.bugs), sim)
    return Problem(sim=sim, env_id=env_id, instance=instance, reachable=reachable, monitor=monitor)


def explore(
    cfg: DictConfig | Mapping[str, Any],
    show_progress: bool = False,
    checkpoint: Checkpoint | None = None,
) -> tuple[Problem, ExplorationResult, float]:
    """Build the problem and the planner from `cfg` and run it; returns its wall time too (a
    resumed run's: the sum of its parts). With a `checkpoint`, a planner whose loop can resume
    on the problem (`resumable(problem)`) saves its search there and resumes from it
    (carrt.checkpoint); any other runs as it always has."""
    cfg = resolved(cfg)
    budget = integer("budget", cfg["budget"], minimum=1)
    seed = integer("seed", cfg["seed"], minimum=0)
    problem = build_problem(cfg)
    planner_cfg = _planner_config(cfg["planner"])
    if problem.reachable is None:
        planner_cfg = game_planner_config(planner_cfg)
    planner = hydra.utils.instantiate(planner_cfg)  # its _convert_ is in the config
    check_planner(planner, problem)
    bar = None
    if show_progress:
        from tqdm import tqdm

        bar = tqdm(
            total=budget, unit="it", desc=f"{planner.name} {cfg['env']['name']}", leave=False
        )

    def progress(done: int, found: int) -> None:
        bar.n = done
        total = "" if problem.reachable is None else f"/{len(problem.reachable)}"
        bar.set_postfix(found=f"{found}{total}", refresh=False)
        bar.refresh()

    # What exists now (torch, the policy, the problem) lives as long as the process's runs: out
    # of the collector's sight, a full collection during a run is cheap. Once per process: what
    # a worker's later jobs make is collected as usual (frozen, it could never be).
    global _FROZEN
    if not _FROZEN:
        gc.freeze()
        _FROZEN = True
    resumable = getattr(planner, "resumable", None)
    saves = {}
    if (
        checkpoint is not None
        and resumable is not None
        and takes_checkpoint(type(planner))
        and resumable(problem)
    ):
        saves = {"checkpoint": checkpoint}
    start = time.perf_counter()
    try:
        # signals ask a resumable run for a save, then a stop; any other stops as it always has
        with checkpoint.signals() if saves else contextlib.nullcontext():
            result = planner.explore(
                problem,
                planner_rng(seed),
                budget,
                stop_at_saturation=bool(cfg["stop_at_saturation"]),
                progress=progress if bar is not None else None,
                **saves,
            )
    finally:
        if bar is not None:
            bar.close()
    before = checkpoint.wall_before if saves else 0.0
    return problem, result, before + time.perf_counter() - start


# per planner class, whether its `explore` takes `checkpoint=` (a plain dict: launchers pickle
# `main` with what it refers to, and a cached function pickles by a name a worker lacks)
_TAKES_CHECKPOINT: dict[type, bool] = {}


def takes_checkpoint(kind: type) -> bool:
    """Whether a planner class's `explore` takes `checkpoint=`: a subclass of a resumable
    planner whose own `explore` does not (a planner of yours) runs as it did, saving nothing."""
    if kind not in _TAKES_CHECKPOINT:
        try:
            takes = "checkpoint" in inspect.signature(kind.explore).parameters
        except (TypeError, ValueError):  # no signature to read
            takes = False
        _TAKES_CHECKPOINT[kind] = takes
    return _TAKES_CHECKPOINT[kind]


def existing_record(
    cfg: DictConfig | Mapping[str, Any], run_dir: Path, digest: str | None = None
) -> dict[str, Any] | None:
    """The record of this very run if `run_dir` already holds it complete (resume), else None.

    A complete run dir of another config is never overwritten: that is an error.
    """
    if not (run_dir / records.RUN_JSON).exists():
        return None
    record = records.read_record(run_dir)
    digest = digest or config_hash(cfg)
    if record["config_hash"] != digest:
        raise ValueError(
            f"{run_dir} already holds a complete run of another config (config_hash "
            f"{record['config_hash']}, this one {digest}); it is left as it is: "
            "choose another hydra.run.dir / hydra.sweep.dir"
        )
    return record


def draws_coverage(cfg: Mapping[str, Any], multirun: bool) -> bool:
    """`coverage`: auto (single runs draw coverage.png, sweeps leave it to carrt.coverage)."""
    choice = cfg.get("coverage", "auto")
    if choice not in COVERAGE_CHOICES:
        raise ValueError(
            f"coverage={choice!r} is not valid: choose auto, true or false "
            "(auto: a single run draws coverage.png, a sweep does not)"
        )
    return not multirun if choice == "auto" else bool(choice)


def run(
    cfg: DictConfig | Mapping[str, Any],
    run_dir: Path,
    show_progress: bool = False,
    multirun: bool = False,
) -> dict[str, Any]:
    """One exploration run, recorded in `run_dir`; returns the record.

    A run whose complete record is already in `run_dir` is not run again (so re-issuing an
    interrupted sweep continues where it stopped); its record is returned with `resumed`.
    """
    run_dir = Path(run_dir)
    cfg = resolved(cfg)
    digest = config_hash(cfg)
    done = existing_record(cfg, run_dir, digest)
    if done is not None:
        return {**done, "resumed": True}
    coverage = draws_coverage(cfg, multirun)
    # temporary files of a job killed mid-write (SIGKILL leaves no chance to remove them), in
    # the run dir and in the `.hydra/` dir a sweep's job writes before the run
    for where in (run_dir, run_dir / ".hydra"):
        for leftover in where.glob(".*.tmp") if where.is_dir() else ():
            leftover.unlink(missing_ok=True)
    code = provenance.code_trees()
    checkpoint = Checkpoint(
        run_dir / CHECKPOINT_FILE,
        {"config_hash": digest, "code": code},
        cfg.get("checkpoint_every_s"),
    )
    problem, result, wall = explore(cfg, show_progress, checkpoint)
    record = records.make_record(
        config=cfg,
        env_id=problem.env_id,
        instance=problem.instance,
        reachable_total=len(problem.reachable) if problem.reachable is not None else None,
        result=result,
        wall_s=wall,
        # the process's peak so far: in a reused worker it covers its earlier jobs too
        peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        versions=versions(),
        config_hash=digest,
        regions=region_outcomes(problem, result.discoveries),
        bugs=problem.monitor.report() if problem.monitor is not None else [],
        game=game_outcomes(problem, result),
        code=code,
    )
    run_dir.mkdir(parents=True, exist_ok=True)
    if problem.reachable is None:  # a game's cells (carrt.games)
        paths = [problem.path_of(c) for _, c in result.discoveries]
        records.write_cells(run_dir / records.DISCOVERIES, result.discoveries, paths)
        if coverage:
            draw_curve(run_dir, record, result.discoveries)
    else:
        records.write_discoveries(run_dir / records.DISCOVERIES, result.discoveries)
        if coverage:
            draw_run(run_dir, problem, record, result.discoveries)
    records.write_json(run_dir / records.RUN_JSON, record)  # last: marks the dir complete
    checkpoint.remove()  # the run is complete: nothing to resume
    return record


def summary_line(record: dict[str, Any], run_dir: Path) -> str:
    if record.get("resumed"):
        return f"complete already, not run again: {run_dir / records.RUN_JSON}"
    if record.get("game"):
        return game_summary_line(record, run_dir)
    sat = record["saturated_at"]
    saturated = f"saturated at iteration {sat}" if sat is not None else "not saturated"
    picture = run_dir / records.COVERAGE
    planted = record.get("bugs") or []
    found = [b["name"] for b in planted if b["found_at"] is not None]
    bugs_found = (
        f"bugs found {len(found)}/{len(planted)} ({', '.join(found) or 'none'}; replay: "
        f"python -m carrt.replay {run_dir}), "
        if planted
        else ""
    )
    return (
        f"{record['planner']} on {record['env_id']} instance {record['instance']} seed "
        f"{record['seed']}: {record['positions_found']}/{record['reachable_total']} positions, "
        f"{saturated} (budget {record['budget']}), {bugs_found}{record['env_steps']} env steps, "
        f"{record['wall_s']:.2f} s -> {picture if picture.exists() else run_dir}"
    )


def game_summary_line(record: dict[str, Any], run_dir: Path) -> str:
    g = record["game"]
    rooms = f"{g['rooms_found']} rooms, " if g["rooms_found"] is not None else ""
    picture = run_dir / records.COVERAGE
    return (
        f"{record['planner']} on {record['env_id']} seed {record['seed']}: "
        f"{g['cells_found']} cells ({g['cell']}), {rooms}best score {g['best_score']:g}, "
        f"{g['lives_lost']} lives lost, {record['iterations']} iterations ({g['frames']} frames), "
        f"{record['wall_s']:.2f} s -> {picture if picture.exists() else run_dir}"
    )


def root_message(error: BaseException) -> str:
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
        record = run(cfg, run_dir, show_progress=interactive, multirun=not single)
        clear_failure(run_dir)
    except Interrupted as stop:
        again = "" if not single else f" hydra.run.dir={run_dir}"
        print(
            f"carrt.run: {stop}; to resume it, run the same command again{again}",
            file=sys.stderr,
            flush=True,
        )
        sys.exit(128 + stop.signum)
    except Exception as e:
        if not single:
            # one failing job must not stop the others: record it, report it, go on
            # (carrt.sweep.FailureReport lists the failures and exits non-zero at the end)
            path = record_failure(run_dir, list(hydra_cfg.overrides.task), e)
            print(
                f"FAILED {' '.join(hydra_cfg.overrides.task)}: {root_message(e)} ({path})",
                file=sys.stderr,
                flush=True,
            )
            return
        if not isinstance(e, ValueError | InstantiationException):
            raise
        # bad input: one clear message, no traceback, and nothing written
        print(f"carrt.run: error: {root_message(e)}", file=sys.stderr)
        sys.exit(2)
    # one write of the whole line: parallel workers share the pipe, and a single write below
    # PIPE_BUF never interleaves with another
    sys.stdout.flush()
    os.write(sys.stdout.fileno(), (summary_line(record, run_dir) + "\n").encode())


if __name__ == "__main__":
    sys.argv[1:] = hydra_argv(sys.argv[1:])
    main()
