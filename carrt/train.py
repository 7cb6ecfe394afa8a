"""Train a cloned policy: `python -m carrt.train demo=dual_hallway bc=cnn`.

Writes `outputs/models/<hash of demo + bc config>.pt` (see `carrt.bc.checkpoint`) and prints
its training accuracy and loss. An existing checkpoint of the same demo and recipe is kept, not
retrained: it is the same policy.
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from carrt.bc.train import as_demo, as_dict, ensure_checkpoint, load_model


@hydra.main(version_base="1.3", config_path="../conf", config_name="config")
def main(cfg: DictConfig) -> None:
    demo, bc = as_demo(cfg.demo), as_dict(cfg.bc)
    path = ensure_checkpoint(demo, bc, Path(cfg.models_dir))
    _, meta = load_model(path, demo)
    print(
        f"{bc['name']} on {demo.name or demo.env_id} ({meta['train_samples']} samples): "
        f"accuracy {meta['train_accuracy']:.3f}, loss {meta['train_loss']:.3f}, "
        f"trained in {meta['train_seconds']} s -> {path}"
    )


if __name__ == "__main__":
    main()
