"""Checkpoints of cloned policies: `outputs/models/<hash of demo + bc config>.pt`.

The hash covers what determines the trained weights (the demonstration's content and the
resolved bc config), so a checkpoint is found again by whoever asks for the same policy, and a
changed demonstration or recipe never reuses a stale one. A checkpoint that is missing is
trained on demand, under a file lock, so that parallel sweep workers train it once; one that is
truncated or foreign stops the run with a message naming the file and the fix, and is never
overwritten.
"""

from __future__ import annotations

import hashlib
import io
import json
from pathlib import Path
from typing import Any

import torch
from filelock import FileLock

from carrt.demos.base import Demonstration
from carrt.records import atomic_write

FORMAT = "carrt.bc/1"


class CheckpointError(ValueError):
    pass


def demo_digest(demo: Demonstration) -> str:
    content = {
        "env_id": demo.env_id,
        "instance": demo.instance,
        "env_kwargs": dict(demo.env_kwargs),
        "actions": [int(a) for a in demo.actions],
    }
    return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()


def checkpoint_name(demo: Demonstration, bc: dict[str, Any]) -> str:
    recipe = {k: v for k, v in bc.items() if k != "name"}
    text = json.dumps({"demo": demo_digest(demo), "bc": recipe}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16] + ".pt"


def save_checkpoint(path: Path, payload: dict[str, Any]) -> None:
    buffer = io.BytesIO()
    torch.save(payload, buffer)
    data = buffer.getvalue()
    atomic_write(Path(path), lambda tmp: tmp.write_bytes(data))


def read_checkpoint(path: Path, fix: str) -> dict[str, Any]:
    path = Path(path)
    try:
        payload = torch.load(path, map_location="cpu", weights_only=False)
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no such checkpoint; {fix}") from None
    except Exception as e:  # torch raises several types for a damaged file
        raise CheckpointError(
            f"{path}: not a readable checkpoint ({type(e).__name__}: {e}); it was left as it is: "
            f"move it away and {fix}"
        ) from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        found = payload.get("format") if isinstance(payload, dict) else type(payload).__name__
        raise CheckpointError(
            f"{path}: not a carrt policy checkpoint (format {found!r}, expected {FORMAT!r}); "
            f"it was left as it is: move it away and {fix}"
        )
    return payload


def lock_for(path: Path) -> FileLock:
    return FileLock(str(path) + ".lock")
