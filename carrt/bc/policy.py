"""Cached inference of a cloned policy: action probabilities per first-person view."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import torch
from threadpoolctl import threadpool_limits
from torch import nn

from carrt.bc.checkpoint import is_shipped
from carrt.bc.inference import compile_network, on_grid, softmax
from carrt.bc.model import TILE_SIZE, VIEW_SHAPE
from carrt.bc.train import as_demo, as_dict, ensure_checkpoint, load_model
from carrt.view import KIND_DTYPE, atlas, view_size


class ClonedPolicy:
    """A trained network behind a cache of its answers.

    The network only ever sees a view; the cache is keyed by whatever determines that view (the
    caller's key), so each distinct view goes through the network once.

    Views go through the network one at a time, in numpy (`carrt.bc.inference`, several
    times cheaper than torch for one view of the paper's network), so that a view's
    probabilities depend on the view alone. A view asked for by its signature
    (`of_signature`) goes in as its grid of tiles when the network's first layer reads tiles,
    and otherwise as its image. A network that the numpy form does not cover runs in torch,
    also one view at a time. Either way it runs in float64, and its probabilities come rounded
    to a grid (`carrt.bc.inference.on_grid`), so that a view gives the same draws on every CPU.
    """

    def __init__(self, model: nn.Module, meta: dict[str, Any] | None = None):
        self.model = model.eval()
        self.meta = meta or {}
        self.network = compile_network(self.model)
        if self.network is None:
            self.meta["engine"] = "torch"
            self._model64 = copy.deepcopy(self.model).double()
        else:
            self.meta["engine"] = "numpy, by tile" if self.network.reads_tiles else "numpy"
        self.cache: dict[Any, Any] = {}
        # its output count: minigrid's 7, an Atari game's 18 (the last layer's)
        self.n_actions = [m for m in self.model.modules() if isinstance(m, nn.Linear)][
            -1
        ].out_features

    def forget(self) -> None:
        """Know no view, as when just loaded: its cache, and the first layer's rows per tile."""
        self.cache.clear()
        if self.network is not None and self.network.reads_tiles:
            self.network.first.forget()

    def known(self) -> tuple:
        """What the policy knows now, for `recall`: its cache, and its first layer's rows per
        tile."""
        first = self.network.first if self.network is not None else None
        rows = first.known() if first is not None and self.network.reads_tiles else None
        return dict(self.cache), rows

    def recall(self, known: tuple) -> None:
        """Know exactly what it knew when `known` was taken, no more (the benchmark's repeated
        rounds start each from the same point)."""
        cache, rows = known
        self.cache.clear()
        self.cache.update(cache)
        if rows is not None:
            self.network.first.recall(rows)

    def probabilities(self, views: np.ndarray) -> np.ndarray:
        """Uncached: (N, 56, 56, 3) uint8 views -> (N, 7) probabilities, on the grid."""
        views = np.ascontiguousarray(views)
        if self.network is not None:
            return np.array([on_grid(self.network.probabilities(view)) for view in views])
        with torch.inference_mode():
            rows = [self._model64(torch.from_numpy(view[None]))[0] for view in views]
            return np.array([on_grid(softmax(row.double().numpy())) for row in rows])

    def of_view(self, view: bytes) -> list[float]:
        """Uncached: the probabilities of a view given as its image's bytes (56x56x3 uint8, a
        game's `first_person_view()`), on the grid."""
        image = np.frombuffer(view, dtype=np.uint8)
        if image.size != int(np.prod(VIEW_SHAPE)):
            raise ValueError(
                f"a view of {image.size} bytes: the policy reads {VIEW_SHAPE[0]}x{VIEW_SHAPE[1]}"
                f"x{VIEW_SHAPE[2]} images ({int(np.prod(VIEW_SHAPE))} bytes)"
            )
        return self.probabilities(image.reshape(VIEW_SHAPE)[None])[0].tolist()

    def of_signature(self, signature: bytes) -> list[float]:
        """Uncached: the probabilities of the view a `Simulator.view_signature` stands for, on
        the grid."""
        if len(signature) != SIGNATURE_BYTES:
            size = view_size(signature)
            raise ValueError(
                f"a view of {size}x{size} cells (the env's agent_view_size={size}): the policy "
                f"reads {VIEW_SHAPE[0]}x{VIEW_SHAPE[1]} views, {CELLS}x{CELLS} cells of "
                f"{TILE_SIZE} px"
            )
        tiles, network = atlas(TILE_SIZE), self.network
        if network is not None and network.reads_tiles:  # the tile kinds, flat, in image order
            kinds = np.frombuffer(signature, dtype=KIND_DTYPE)
            return on_grid(softmax(network.logits_of_tiles(kinds, tiles.tiles)))
        return self.probabilities(tiles.image(signature)[None])[0].tolist()


CELLS = VIEW_SHAPE[0] // TILE_SIZE  # the view's side in cells: 7
SIGNATURE_BYTES = CELLS * CELLS * np.dtype(KIND_DTYPE).itemsize


# One policy per checkpoint and process: a sweep worker runs many jobs, and the policy's cache of
# views (keyed by view signature, valid on every map) carries over from one to the next.
_LOADED: dict[str, ClonedPolicy] = {}


def loaded() -> list[ClonedPolicy]:
    """Every policy this process has loaded, each once (the CA planners of one checkpoint
    share theirs)."""
    return list(_LOADED.values())


def unload_all() -> None:
    """Forget every policy this process loaded, as a new process knows none: the next
    `load_policy` reads its checkpoint again (the benchmark's cold start)."""
    _LOADED.clear()


def load_policy(demo: Any, bc: Any, models_dir: str | Path = "outputs/models") -> ClonedPolicy:
    """The policy cloned from `demo` with the `bc` recipe: the package's shipped checkpoint
    when it has that one, else the one in `models_dir`, trained on demand when missing. Its
    `meta` names the checkpoint (`checkpoint`, `weights`, `source`) for the run's record."""
    import time

    demo, bc = as_demo(demo), as_dict(bc)
    start = time.perf_counter()
    path = ensure_checkpoint(demo, bc, Path(models_dir))
    key = str(path.resolve())
    if key not in _LOADED:
        model, payload = load_model(path, demo)
        # sweep workers share the cores: one thread each, for torch and for numpy's BLAS (whose
        # threads cost more to wake than the small products of one view take)
        torch.set_num_threads(1)
        threadpool_limits(1, user_api="blas")
        meta = {k: v for k, v in payload.items() if k not in ("state_dict", "epoch_losses")}
        meta["path"] = str(path)
        meta["checkpoint"] = path.stem
        meta["source"] = "shipped" if is_shipped(path) else "models_dir"
        _LOADED[key] = ClonedPolicy(model, meta)
    policy = _LOADED[key]
    policy.meta["load_s"] = round(time.perf_counter() - start, 3)
    return policy
