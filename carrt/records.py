"""The run record: what one exploration run leaves in its run dir, written atomically.

A run dir holds `run.json` (the record, versioned by `schema`), `discoveries.parquet` (one row
per newly found position) and `coverage.png`. Every file is written to a temporary name in the
same directory and renamed into place, and `run.json` is written last: a run dir that holds a
`run.json` is complete, and no reader ever sees half a file.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

SCHEMA = "carrt.run/1"
SCHEMA_NAME, SCHEMA_VERSION = SCHEMA.split("/")
RUN_JSON = "run.json"
DISCOVERIES = "discoveries.parquet"
COVERAGE = "coverage.png"
REQUIRED_KEYS = (
    "schema",
    "env_id",
    "instance",
    "planner",
    "seed",
    "budget",
    "reachable_total",
    "positions_seeded",
    "positions_found",
    "saturated_at",
    "iterations",
    "env_steps",
    "wall_s",
    "peak_rss_mb",
    "versions",
    "config_hash",
)


# what a run's outcome holds (carrt.planners.ExplorationResult), copied into its record
OUTCOME_KEYS = (
    "positions_seeded",
    "positions_found",
    "saturated_at",
    "iterations",
    "env_steps",
    "tree_size",
)


def make_record(
    *,
    config: dict[str, Any],
    env_id: str,
    instance: int,
    reachable_total: int,
    result: Any,
    wall_s: float,
    peak_rss_mb: float,
    versions: dict[str, str],
    config_hash: str,
    regions: dict[str, dict[str, Any]] | None = None,
    bugs: list[dict[str, Any]] | None = None,
    game: dict[str, Any] | None = None,
    code: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The record of one run: what made it (its resolved config and its hash), what it found
    (`result`'s OUTCOME_KEYS and extras, and per region of the map its total, how many of it
    were found and when it saturated), what it cost, and its planted bugs (`bugs`: one entry
    per bug, `carrt.bugs.Monitor.report`: name, kind, where, `found_at`, `actions`; empty
    without bugs), and the code that made it (`code`: `carrt.provenance.code_trees`, the git
    trees of the code and configs as the work tree held them). A run on a game without ground
    truth (Atari, carrt.games) has `reachable_total` None and, in `game`, its frames, cells and
    rooms found, best score and lives lost; a minigrid run's record has no `game` key."""
    return {
        "schema": SCHEMA,
        "env_id": env_id,
        "env": config["env"]["name"],
        "instance": instance,
        "planner": config["planner"]["name"],
        "variant": config.get("variant") or "",
        "seed": config["seed"],
        "budget": config["budget"],
        "stop_at_saturation": bool(config["stop_at_saturation"]),
        "reachable_total": reachable_total,
        **{key: getattr(result, key) for key in OUTCOME_KEYS},
        "regions": regions or {},
        "wall_s": round(wall_s, 4),
        "peak_rss_mb": round(peak_rss_mb, 1),
        "versions": versions,
        "code": code or {"trees": None, "why": "not recorded"},
        "config_hash": config_hash,
        "config": config,
        "extras": result.extras,
        "bugs": list(bugs or []),
        **({"game": game} if game else {}),
    }


_UMASK = os.umask(0)
os.umask(_UMASK)


class RecordError(ValueError):
    """A run record that cannot be read: missing, truncated, foreign or of a future schema."""


def _temporary(path: Path) -> tuple[int, str]:
    """A new file beside `path` (its dir made if need be), open: its descriptor and name."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes it private; results are for sharing
    except BaseException:
        os.close(fd)
        Path(tmp).unlink(missing_ok=True)
        raise
    return fd, tmp


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Call write(tmp) on a temporary file beside `path`, then rename it onto `path`."""
    path = Path(path)
    fd, tmp = _temporary(path)
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """`atomic_write` of bytes at hand, through the temporary file's own descriptor: what every
    job of a sweep writes, without opening the file a second time by its name."""
    path = Path(path)
    fd, tmp = _temporary(path)
    try:
        with open(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: Path, data: dict[str, Any]) -> None:
    text = json.dumps(data, indent=2, sort_keys=True) + "\n"
    atomic_write_bytes(path, text.encode())


# A planner's keys that only a game beyond minigrid reads (`${carrt.on_game:null,...}`: null on
# minigrid). A config holding one as null is the config from before the key: its hash
# (carrt.run.config_hash) and its recipe (carrt.analysis.tables.recipe) leave it out.
GAME_ONLY_PLANNER_KEYS = ("hold",)

DISCOVERY_COLUMNS = ("iteration", "x", "y")


def discoveries_frame(rows: list[tuple[int, int, int]]):
    import pandas as pd

    return pd.DataFrame(rows, columns=list(DISCOVERY_COLUMNS)).astype("int64")


def write_discoveries(path: Path, rows: list[tuple[int, int, int]]) -> None:
    # straight through pyarrow: pandas would add its own cost and metadata to every run
    import numpy as np
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = np.asarray(rows, dtype=np.int64).reshape(-1, len(DISCOVERY_COLUMNS))
    frame = pa.table({name: table[:, i] for i, name in enumerate(DISCOVERY_COLUMNS)})
    buffer = pa.BufferOutputStream()  # in memory: pyarrow's own file opening costs more
    pq.write_table(frame, buffer)
    data = buffer.getvalue().to_pybytes()
    atomic_write_bytes(path, data)


CELL_COLUMNS = ("iteration", "cell")


def cell_text(cell: Any) -> str:
    """A cell as text: a tuple of ints as its numbers, a downscaled frame's bytes in hex."""
    if isinstance(cell, bytes):
        return cell.hex()
    if isinstance(cell, tuple):
        return ",".join(str(int(v)) for v in cell)
    return str(cell)


def write_cells(
    path: Path, rows: list[tuple[int, Any]], paths: list[list[int]] | None = None
) -> None:
    """A game's discoveries (carrt.games): one row per new cell, its iteration, the cell as
    text (`cell_text`) and the actions from the start to its first state (`path`, for the
    replay); the analysis reads their iterations as it reads positions'."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns = {
        "iteration": pa.array([int(i) for i, _ in rows], type=pa.int64()),
        "cell": pa.array([cell_text(c) for _, c in rows], type=pa.string()),
    }
    if paths is not None:
        columns["path"] = pa.array(paths, type=pa.list_(pa.int16()))
    frame = pa.table(columns)
    buffer = pa.BufferOutputStream()
    pq.write_table(frame, buffer)
    data = buffer.getvalue().to_pybytes()
    atomic_write_bytes(path, data)


def read_record(run_dir: Path) -> dict[str, Any]:
    """The run record of a complete run dir; RecordError naming the file if it is not one."""
    path = Path(run_dir) / RUN_JSON
    try:
        record = json.loads(path.read_text())
    except FileNotFoundError as e:
        raise RecordError(f"{path}: no run record (the run did not finish)") from e
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise RecordError(f"{path}: not a readable run record ({e})") from e
    schema = record.get("schema") if isinstance(record, dict) else None
    if not isinstance(schema, str) or "/" not in schema:
        raise RecordError(f"{path}: not a carrt run record (no schema key)")
    name, version = schema.split("/", 1)
    if name != SCHEMA_NAME:
        raise RecordError(f"{path}: schema {schema!r} is not a carrt run record ({SCHEMA!r})")
    if not version.isdigit() or int(version) > int(SCHEMA_VERSION):
        raise RecordError(
            f"{path}: schema {schema!r} is newer than this carrt reads ({SCHEMA!r}); "
            "upgrade carrt to read it"
        )
    missing = [k for k in REQUIRED_KEYS if k not in record]
    if missing:
        raise RecordError(f"{path}: run record lacks {missing}")
    return record


def read_discoveries(run_dir: Path):
    """The run's discoveries as a pandas DataFrame (iteration, x, y; int64)."""
    import pandas as pd

    return pd.read_parquet(Path(run_dir) / DISCOVERIES)
