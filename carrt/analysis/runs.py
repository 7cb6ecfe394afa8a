"""Reading run dirs: every complete run under some dirs, its record and its discoveries.

The bottom of `carrt.analysis`: it imports `carrt.records` only. A run dir is complete when it
holds `run.json` (see `carrt.records`); a dir with discoveries or Hydra's `.hydra` but no
`run.json` is a run that did not finish, skipped with a warning. A run on a game without ground
truth (Atari, carrt.games: `reachable_total` None) is read alike, with the frames at which it
found each cell and room (`Run.cell_frames`, `Run.room_frames`), what its tables count.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from carrt import records

RecordError = records.RecordError

# Positions the paper marks on an env's curve, by env_id prefix: (count, label). On
# CascadingLockDoor the first locked door is the 37th position (Sec. V-B, Figure 5), and
# reaching it is the paper's headline there ("reached the second room").
MILESTONES = {"CARRT/CascadingLockDoor": (37, "first locked door")}


class AggregateError(ValueError):
    """Nothing to aggregate, or a bad argument: the message names the bad value."""


class IncompleteRunWarning(UserWarning):
    """Run dirs without a run.json (a run that did not finish) were skipped."""


def milestone(env_id: str) -> tuple[int, str] | None:
    """(position count, label) of the env's milestone, or None."""
    for prefix, mark in MILESTONES.items():
        if env_id.startswith(prefix):
            return mark
    return None


@dataclass
class Run:
    """One complete run: its dir, its record and the sorted iterations of its discoveries."""

    dir: Path
    record: dict[str, Any]
    found_at: np.ndarray  # iteration of every discovery, sorted (0: seeded)

    @property
    def env(self) -> str:
        # `env` is not in records.REQUIRED_KEYS; carrt.run writes it, others may not
        return str(self.record.get("env") or self.record["env_id"])

    @property
    def variant(self) -> str:
        """What the run's experiment varied besides env and planner (config `variant`); "" for
        the paper's figures and records from before the key."""
        return str(self.record.get("variant") or "")

    @property
    def regions(self) -> dict[str, float]:
        """Per region of the map (the record's `regions`, e.g. Distractors' hallways without
        their distractor doors): the iteration it saturated at, +inf if it did not."""
        out = {}
        for name, region in (self.record.get("regions") or {}).items():
            sat = region.get("saturated_at")
            out[name] = math.inf if sat is None else float(sat)
        return out

    @property
    def saturation(self) -> float:
        """The saturation iteration; +inf for a run that did not saturate within its budget."""
        sat = self.record["saturated_at"]
        return math.inf if sat is None else float(sat)

    @property
    def has_ground_truth(self) -> bool:
        """Whether the run's game has ground truth (minigrid: the reachable positions), and so
        a saturation; a game without it (Atari, carrt.games) is measured by its coverage."""
        return self.record["reachable_total"] is not None

    @property
    def game(self) -> dict[str, Any]:
        """The record's `game` entry (frames, cells and rooms found, ...); {} on minigrid."""
        return self.record.get("game") or {}

    @property
    def frameskip(self) -> int:
        """Frames per env step: the record's frames over its env steps (carrt.run's
        game_outcomes counts both), else the config's; 1 on minigrid, whose step is a frame."""
        steps, frames = int(self.record["env_steps"]), self.game.get("frames")
        if steps > 0 and frames is not None:
            return int(frames) // steps
        env = (self.record.get("config") or {}).get("env") or {}
        return int(env.get("frameskip", 1))

    @property
    def frames(self) -> int:
        """Every frame the run played, its seeding's with its iterations'."""
        return self.frameskip * int(self.record["env_steps"])

    @property
    def frame_budget(self) -> int:
        """The budget in frames: one action of `frameskip` frames per iteration."""
        return self.frameskip * int(self.record["budget"])

    @property
    def known_frames(self) -> int:
        """The frames up to which the run's finds are known: those it played, or, where it
        ended on its own before its budget (iterations short of it), its whole frame budget
        with the steps that are not iterations charged first (`cell_frames`)."""
        record = self.record
        if int(record["iterations"]) >= int(record["budget"]):
            return self.frames
        seeded = max(0, int(record["env_steps"]) - int(record["iterations"]))
        return max(self.frames, self.frameskip * (int(record["budget"]) + seeded))

    @property
    def cell_frames(self) -> np.ndarray:
        """The frame at which each cell was found, sorted. A discovery's record holds its
        iteration; the steps that are not iterations (a seeder's rollouts, a replayed
        demonstration) are charged before the first, so that a find is never drawn at fewer
        frames than the run had paid for it (exact when they all come first, as seeders' do)."""
        seeded = max(0, int(self.record["env_steps"]) - int(self.record["iterations"]))
        return self.frameskip * (self.found_at + seeded)

    @property
    def room_frames(self) -> np.ndarray | None:
        """The frame at which each room was first reached (the record's env step of each, from
        the game's own counter), sorted; None for a game without rooms."""
        if self.game.get("rooms_found") is None:
            return None
        steps = sorted(int(step) for _, step in self.game.get("rooms") or [])
        return self.frameskip * np.asarray(steps, dtype=np.int64)

    @property
    def milestone_at(self) -> float:
        """The iteration of the env's milestone position; +inf if not reached, NaN if none."""
        mark = milestone(self.record["env_id"])
        if mark is None:
            return math.nan
        return float(self.found_at[mark[0] - 1]) if len(self.found_at) >= mark[0] else math.inf


def find_run_dirs(dirs: Iterable[Path]) -> tuple[list[Path], list[Path]]:
    """(complete, incomplete) run dirs under `dirs`, recursively, each once, sorted.

    Complete: holds run.json. Incomplete: holds discoveries.parquet or Hydra's .hydra but no
    run.json (a run still going, or killed)."""
    complete: set[Path] = set()
    incomplete: set[Path] = set()
    for top in dirs:
        top = Path(top)
        if not top.is_dir():
            raise AggregateError(f"{top}: no such directory (expected a run dir or a sweep dir)")
        for here, subdirs, files in os.walk(top):
            path = Path(here).resolve()
            if records.RUN_JSON in files:
                complete.add(path)
                subdirs.clear()  # a run dir holds no other runs
                continue
            if records.DISCOVERIES in files or ".hydra" in subdirs:
                incomplete.add(path)
            subdirs[:] = sorted(d for d in subdirs if not d.startswith("."))
    return sorted(complete), sorted(incomplete - complete)


def read_run(run_dir: Path) -> Run:
    """A complete run; RecordError naming the file if its record or discoveries are unreadable."""
    record = records.read_record(run_dir)
    path = Path(run_dir) / records.DISCOVERIES
    try:
        frame = records.read_discoveries(run_dir)
    except FileNotFoundError as e:
        raise RecordError(f"{path}: missing, yet {records.RUN_JSON} marks the run complete") from e
    except Exception as e:  # pyarrow raises several types for a damaged file
        raise RecordError(f"{path}: not a readable discoveries table ({e})") from e
    if "iteration" not in frame.columns:
        raise RecordError(f"{path}: no 'iteration' column (columns: {list(frame.columns)})")
    if len(frame) != record["positions_found"]:
        raise RecordError(
            f"{path}: {len(frame)} discoveries, but {Path(run_dir) / records.RUN_JSON} says "
            f"positions_found={record['positions_found']}"
        )
    found_at = np.sort(frame["iteration"].to_numpy(dtype=np.int64))
    return Run(Path(run_dir), record, found_at)


def read_runs(dirs: Sequence[Path]) -> tuple[list[Run], list[Path]]:
    """Every complete run under `dirs` (duplicates of one config dropped) and the skipped dirs."""
    complete, incomplete = find_run_dirs(dirs)
    if incomplete:
        names = "\n  ".join(str(d) for d in incomplete)
        warnings.warn(
            f"skipped {len(incomplete)} incomplete run dir(s) (no {records.RUN_JSON}: the run "
            f"did not finish):\n  {names}",
            IncompleteRunWarning,
            stacklevel=2,
        )
    runs, seen = [], {}
    for run_dir in complete:
        run = read_run(run_dir)
        key = run.record["config_hash"]
        if key in seen:
            # equal config hashes are the same run (carrt.run.config_hash): counting it twice
            # would weigh it twice in every percentile
            warnings.warn(
                f"{run_dir} repeats the run in {seen[key]} (config_hash {key}); counted once",
                UserWarning,
                stacklevel=2,
            )
            continue
        seen[key] = run_dir
        runs.append(run)
    if not runs:
        where = ", ".join(str(d) for d in dirs)
        raise AggregateError(f"no complete run dirs (with {records.RUN_JSON}) under {where}")
    return runs, incomplete
