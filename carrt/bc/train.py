"""Training a cloned policy on a demonstration (torch, CPU)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import hydra
import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from torch import nn

from carrt.bc.checkpoint import (
    FORMAT,
    SHIP_COMMAND,
    CheckpointError,
    check_shipped,
    checkpoint_name,
    demo_digest,
    is_shipped,
    lock_for,
    read_checkpoint,
    save_checkpoint,
    shipped_path,
    weights_digest,
)
from carrt.bc.dataset import mirror, replay_views
from carrt.demos.base import Demonstration


def as_dict(cfg: Any) -> dict[str, Any]:
    if isinstance(cfg, DictConfig):
        return OmegaConf.to_container(cfg, resolve=True)
    return dict(cfg)


def as_demo(demo: Any) -> Demonstration:
    if isinstance(demo, Demonstration):
        return demo
    return hydra.utils.instantiate(demo)


def build_model(bc: dict[str, Any]) -> nn.Module:
    return hydra.utils.instantiate(bc["model"])


def train(demo: Demonstration, bc: dict[str, Any]) -> dict[str, Any]:
    """Fit the bc config's model to the demonstration; returns the checkpoint payload."""
    start = time.perf_counter()
    views, actions = replay_views(demo)
    outputs = int(bc["model"].get("actions", 7))
    if int(actions.max()) >= outputs:
        raise ValueError(
            f"bc={bc.get('name')} has {outputs} outputs, and demonstration "
            f"{demo.name or demo.env_id!r} plays action {int(actions.max())}: choose a bc config "
            "with one output per action of its game (an Atari game's: bc=cnn_atari)"
        )
    if bc.get("mirror", False) and demo.env_id.startswith("ALE/"):
        raise ValueError(
            f"bc.mirror=true is not valid on {demo.env_id}: the mirror swaps minigrid's left and "
            "right turns, and an Atari game's actions are not those; choose bc.mirror=false"
        )
    if bc.get("mirror", False):
        mv, ma = mirror(views, actions)
        views, actions = np.concatenate([views, mv]), np.concatenate([actions, ma])
    # one thread: with two on a busy 2-core machine a training step is many times slower
    torch.set_num_threads(1)
    torch.manual_seed(int(bc["seed"]))
    generator = torch.Generator().manual_seed(int(bc["seed"]))
    model = build_model(bc)
    optimizer = torch.optim.Adam(
        model.parameters(), lr=float(bc["lr"]), weight_decay=float(bc.get("weight_decay", 0.0))
    )
    x, y = torch.from_numpy(views), torch.from_numpy(actions)
    batch = int(bc["batch_size"])
    losses = []
    model.train()
    for _ in range(int(bc["epochs"])):
        order = torch.randperm(len(y), generator=generator)
        total = 0.0
        for i in range(0, len(y), batch):
            idx = order[i : i + batch]
            loss = nn.functional.cross_entropy(model(x[idx]), y[idx])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += float(loss.detach()) * len(idx)
        losses.append(total / len(y))
    model.eval()
    with torch.inference_mode():
        logits = model(x)
        accuracy = float((logits.argmax(1) == y).float().mean())
        final_loss = float(nn.functional.cross_entropy(logits, y))
    return {
        "format": FORMAT,
        "state_dict": model.state_dict(),
        "bc": bc,
        "demo": {
            "name": demo.name,
            "env_id": demo.env_id,
            "instance": demo.instance,
            "source": demo.source,
            "steps": len(demo.actions),
            "digest": demo_digest(demo),
        },
        "torch": torch.__version__,
        "train_samples": len(y),
        "train_accuracy": accuracy,
        "train_loss": final_loss,
        "epoch_losses": losses,
        "train_seconds": round(time.perf_counter() - start, 2),
    }


def ensure_checkpoint(demo: Demonstration, bc: dict[str, Any], models_dir: Path) -> Path:
    """The checkpoint of (demo, bc): the package's own when it ships one of that name (the same
    on every machine), else the one in `models_dir`, trained first if it does not exist.

    Parallel callers serialize on a file lock: one trains, the others wait and read its file.
    """
    name = checkpoint_name(demo, bc)
    shipped = shipped_path(name)
    if shipped is not None:
        return shipped
    path = Path(models_dir) / name
    path.parent.mkdir(parents=True, exist_ok=True)
    with lock_for(path):
        if not path.exists():
            save_checkpoint(path, train(demo, bc))
    return path


def load_model(path: Path, demo: Demonstration | None = None) -> tuple[nn.Module, dict[str, Any]]:
    """The model of a checkpoint, and its payload with its `weights` digest; a shipped one is
    checked against the package's manifest."""
    shipped = is_shipped(path)
    if shipped:
        fix = f"reinstall carrt, or regenerate the shipped policies with `{SHIP_COMMAND}`"
    else:
        fix = "train it again with `python -m carrt.train demo=<demo> bc=<bc>`"
    payload = read_checkpoint(path, fix)
    payload["weights"] = weights_digest(payload["state_dict"])
    if shipped:
        check_shipped(path, payload["weights"])
    if demo is not None and payload["demo"]["digest"] != demo_digest(demo):
        raise ValueError(
            f"{path}: trained on demonstration {payload['demo']['name']!r} "
            f"({payload['demo']['env_id']} #{payload['demo']['instance']}), not on "
            f"{demo.name!r}; it was left as it is: {fix}"
        )
    model = build_model(payload["bc"])
    try:
        model.load_state_dict(payload["state_dict"])
    except RuntimeError as e:  # weights of another shape than its recipe builds now
        first = str(e).splitlines()[1].strip() if "\n" in str(e) else str(e)
        raise CheckpointError(
            f"{path}: its weights do not fit the network its bc config builds ({first}); "
            f"it was left as it is: {fix}"
        ) from None
    model.eval()
    return model, payload
