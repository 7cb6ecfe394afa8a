"""Cached inference of a cloned policy: action probabilities per first-person view."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from carrt.bc.train import as_demo, as_dict, ensure_checkpoint, load_model


class ClonedPolicy:
    """A trained network behind a cache of its answers.

    The network only ever sees a view; the cache is keyed by whatever determines that view (the
    caller's key), so each distinct view goes through the network once.
    """

    def __init__(self, model: nn.Module, meta: dict[str, Any] | None = None):
        self.model = model.eval()
        self.meta = meta or {}
        self.cache: dict[Any, np.ndarray] = {}
        self.hits = 0
        self.misses = 0
        self.inference_s = 0.0

    def probabilities(self, views: np.ndarray) -> np.ndarray:
        """Uncached: (N, 56, 56, 3) uint8 views -> (N, 7) probabilities (float64)."""
        with torch.inference_mode():
            logits = self.model(torch.from_numpy(np.ascontiguousarray(views)))
            return torch.softmax(logits.double(), dim=1).numpy()

    def reset_stats(self) -> None:
        self.hits = self.misses = 0
        self.inference_s = 0.0


# One policy per checkpoint and process: a sweep worker runs many jobs, and the policy's cache of
# views (keyed by view signature, valid on every map) carries over from one to the next.
_LOADED: dict[str, ClonedPolicy] = {}


def load_policy(demo: Any, bc: Any, models_dir: str | Path = "outputs/models") -> ClonedPolicy:
    """The policy cloned from `demo` with the `bc` recipe, trained on demand when missing."""
    import time

    demo, bc = as_demo(demo), as_dict(bc)
    start = time.perf_counter()
    path = ensure_checkpoint(demo, bc, Path(models_dir))
    key = str(path.resolve())
    if key not in _LOADED:
        model, payload = load_model(path, demo)
        torch.set_num_threads(1)  # sweep workers share the cores: one thread each
        meta = {k: v for k, v in payload.items() if k not in ("state_dict", "epoch_losses")}
        meta["path"] = str(path)
        _LOADED[key] = ClonedPolicy(model, meta)
    policy = _LOADED[key]
    policy.meta["load_s"] = round(time.perf_counter() - start, 3)
    return policy
