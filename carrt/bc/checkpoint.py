"""Checkpoints of cloned policies: `<hash of demo + bc config>.pt`.

The hash covers what determines the trained weights (the demonstration's content and the
resolved bc config), so a checkpoint is found again by whoever asks for the same policy, and a
changed demonstration or recipe never reuses a stale one.

The policies the experiments use ship with the package (`carrt/bc/data/`, made by
`python -m carrt.bc.ship`), because training is where the machine shows through: torch on
another CPU gives other last bits in the weights, and so other draws. A shipped checkpoint is
used whenever its name is the one asked for, before anything in `models_dir`, and only if its
weights hash to what `data/manifest.json` says. Any other checkpoint is looked up in
`models_dir` (`outputs/models/`) and trained on demand when missing, under a file lock, so that
parallel sweep workers train it once; one that is truncated or foreign stops the run with a
message naming the file and the fix, and is never overwritten.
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
SHIPPED_DIR = Path(__file__).resolve().parent / "data"
MANIFEST = SHIPPED_DIR / "manifest.json"
SHIP_COMMAND = "python -m carrt.bc.ship"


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


def weights_digest(state_dict: dict[str, torch.Tensor]) -> str:
    """A hash of the weights alone (names, dtypes, shapes and bytes), which, unlike the file's
    bytes, does not depend on how torch.save lays the file out."""
    digest = hashlib.sha256()
    for key in sorted(state_dict):
        tensor = state_dict[key].detach().cpu().contiguous()
        digest.update(f"{key}|{tensor.dtype}|{tuple(tensor.shape)}|".encode())
        digest.update(tensor.numpy().tobytes())
    return digest.hexdigest()[:16]


def shipped_manifest() -> dict[str, dict[str, Any]]:
    """name -> what the shipped checkpoint of that name holds (demo, bc, weights digest)."""
    if not MANIFEST.exists():
        return {}
    return json.loads(MANIFEST.read_text())


def shipped_path(name: str) -> Path | None:
    """The shipped checkpoint of that name, if the package has one."""
    path = SHIPPED_DIR / name
    return path if path.is_file() else None


def is_shipped(path: Path) -> bool:
    return Path(path).resolve().parent == SHIPPED_DIR


def check_shipped(path: Path, weights: str) -> None:
    """A shipped checkpoint's weights must be the ones its manifest names."""
    entry = shipped_manifest().get(Path(path).name)
    expected = None if entry is None else entry.get("weights")
    if expected != weights:
        said = "has no entry for it" if entry is None else f"says {expected}"
        raise CheckpointError(
            f"{path}: its weights hash to {weights}, but {MANIFEST} {said}; the package's "
            f"policies are damaged or half-regenerated: reinstall carrt, or regenerate them "
            f"with `{SHIP_COMMAND}`"
        )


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
