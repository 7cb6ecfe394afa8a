"""Sweeps that survive a failing job.

In a multirun a job that raises records `failed.json` (its overrides, the error and the full
traceback) in its run dir and returns, so that the launcher goes on with the other jobs; once
every job is done, `FailureReport` (a Hydra callback, registered in conf/config.yaml) lists what
failed and where its traceback is, and ends the sweep with a non-zero exit.

carrt's launchers note every failure in this process as they report it (`note_failure`), and
the report lists those: they include jobs that could write no failed.json (a run dir holding
another config's run is never touched; a worker killed mid-job writes nothing) and jobs whose
run dirs lie outside the sweep dir (an experiment config may set its own). With Hydra's own
launchers the report reads the failed.json files under the sweep dir.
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
# failures this process's launcher reported (see the module's docstring), and whether a carrt
# launcher ran here at all: then what it reported is the whole list (a failed.json of an earlier
# sweep under the same dir is not this sweep's)
_NOTED: list[str] = []
_LAUNCHED = [False]


def launched() -> None:
    _LAUNCHED[0] = True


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
        noted = list(_NOTED)
        _NOTED.clear()
        if _LAUNCHED[0]:
            lines = noted
        else:
            lines = [
                f"{' '.join(info['overrides'])}: {info['error']}\n    traceback: {path}"
                for path, info in failures(Path(config.hydra.sweep.dir))
            ]
        if not lines:
            return
        print(f"\n{len(lines)} job(s) failed:", file=sys.stderr)
        for line in lines:
            print(f"  {line}", file=sys.stderr)
        print(
            "Re-run the same command to retry them: complete runs are not run again.",
            file=sys.stderr,
        )
        sys.exit(1)
