"""Behaviour cloning: the paper's network, its dataset, training, the shipped policies
(`carrt/bc/data/`, `python -m carrt.bc.ship`) and cached inference."""

from carrt.bc.model import PaperCNN
from carrt.bc.policy import ClonedPolicy, load_policy
from carrt.bc.train import ensure_checkpoint, load_model, train

__all__ = ["ClonedPolicy", "PaperCNN", "ensure_checkpoint", "load_model", "load_policy", "train"]
