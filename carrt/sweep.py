"""Sweeps that survive a failing job.

In a multirun a job that raises records `failed.json` (its overrides, the error and the full
traceback) in its run dir and returns, so that the launcher goes on with the other jobs; once
every job is done, `FailureReport` (a Hydra callback, registered in conf/config.yaml) lists what
failed and where its traceback is, and ends the sweep with a non-zero exit. A job that failed
without a run dir of its own to write into (one that holds another config's run, which is never
touched) is noted in this process (`note_failure`) and listed too.
"""

from __future__ import annotations

import json
import sys
import traceback
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from carrt.records import RUN_JSON, write_json

FAILED = "failed.json"
# failures this process's launcher saw that left no failed.json (see the module's docstring)
_NOTED: list[str] = []


def note_failure(line: str) -> None:
    _NOTED.append(line)


def record_failure(run_dir: Path, overrides: list[str], error: BaseException) -> Path:
    path = Path(run_dir) / FAILED
    write_json(
        path,
        {
            "overrides": list(overrides),
            "error": f"{type(error).__name__}: {error}",
            "traceback": traceback.format_exception(error),
        },
    )
    return path


def clear_failure(run_dir: Path) -> None:
    (Path(run_dir) / FAILED).unlink(missing_ok=True)


def failures(sweep_dir: Path) -> list[tuple[Path, dict[str, Any]]]:
    """Failed jobs under `sweep_dir` that have not completed since."""
    found = []
    for path in sorted(Path(sweep_dir).glob(f"**/{FAILED}")):
        if not (path.parent / RUN_JSON).exists():
            found.append((path, json.loads(path.read_text())))
    return found


class FailureReport(Callback):
    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        failed = failures(Path(config.hydra.sweep.dir))
        refused = list(_NOTED)
        _NOTED.clear()
        if not failed and not refused:
            return
        print(f"\n{len(failed) + len(refused)} job(s) failed:", file=sys.stderr)
        for path, info in failed:
            print(f"  {' '.join(info['overrides'])}: {info['error']}", file=sys.stderr)
            print(f"    traceback: {path}", file=sys.stderr)
        for line in refused:
            print(f"  {line}", file=sys.stderr)
        print(
            "Re-run the same command to retry them: complete runs are not run again.",
            file=sys.stderr,
        )
        sys.exit(1)
