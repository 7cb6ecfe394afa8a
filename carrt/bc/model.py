"""The paper's behaviour-cloning network (Sec. IV-B, "Experiment Setup").

"A convolutional layer, followed by a residual block, repeated, followed by two fully-connected
layers both with 16 output nodes, and a final layer with an output size of 7 [...] A dropout
layer is used with a dropout rate of 10%." Input: minigrid's first-person view at tile size 8,
56 x 56 x 3.

The paper gives no kernel sizes, strides or channel counts. We choose (conf/bc/cnn.yaml):

- the first convolution reads one map cell per output: kernel and stride 8, the size of a tile,
  so the 56 x 56 view becomes a 7 x 7 map of cells, as minigrid's own symbolic observation is;
- the second convolution 3 x 3, stride 1, so the rest of the network works on that 7 x 7 map;
- 8 and 16 channels; residual blocks of two 3 x 3 convolutions; ReLU throughout; the dropout
  before the first fully-connected layer, where most of the parameters are.

Every view new to CA-RRT goes through the network on a CPU, inside the planning loop, so its
cost is the planner's cost: this shape needs several times fewer multiply-adds a view than
3 x 3 stride-2 convolutions over the pixels (`kernels: [3, 3]`, `strides: [2, 2]`, still
available), and its first layer reads each tile on its own, so that CA-RRT computes it once
per kind of tile and never draws the image (carrt/bc/inference.py). Whether it guides as well
is a measurement, not a property of the shape: `python -m carrt.studies --only policies`
prints how far the rollouts of both shapes reach, for several training seeds (README, "The
paper's experiments"). An odd kernel is padded to keep the size ("same"); a kernel equal to
its stride is not padded.

On an Atari game (conf/bc/cnn_atari.yaml) the same network reads the frame's 56 x 56 window
around the player (carrt.games.atari.view_window) and has one output per action of the ALE's
full action space, 18; that file says what we chose where the paper gives nothing for frames.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import nn

from carrt.state import N_ACTIONS

VIEW_SHAPE = (56, 56, 3)
TILE_SIZE = 8  # minigrid's pixels per cell in that view: 7 x 7 cells


def padding_for(kernel: int, stride: int) -> int:
    if kernel % 2 == 1:
        return kernel // 2
    if kernel == stride:
        return 0
    raise ValueError(
        f"kernel={kernel} with stride={stride}: use an odd kernel (padded to keep the size) "
        "or a kernel equal to its stride (cells read whole, unpadded)"
    )


class ResidualBlock(nn.Module):
    def __init__(self, channels: int):
        super().__init__()
        self.conv1 = nn.Conv2d(channels, channels, 3, padding=1)
        self.conv2 = nn.Conv2d(channels, channels, 3, padding=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.relu(x + self.conv2(torch.relu(self.conv1(x))))


class PaperCNN(nn.Module):
    """Views (N, 56, 56, 3) uint8 -> action logits (N, actions): minigrid's 7 by default, an
    Atari game's 18 (conf/bc/cnn_atari.yaml)."""

    def __init__(
        self,
        channels: Sequence[int] = (8, 16),
        hidden: int = 16,
        dropout: float = 0.1,
        kernels: Sequence[int] = (8, 3),
        strides: Sequence[int] = (8, 1),
        actions: int = N_ACTIONS,
    ):
        super().__init__()
        (c1, c2), (k1, k2), (s1, s2) = channels, kernels, strides
        self.features = nn.Sequential(
            nn.Conv2d(3, c1, k1, stride=s1, padding=padding_for(k1, s1)),  # conv
            nn.ReLU(),
            ResidualBlock(c1),  # residual block
            nn.Conv2d(c1, c2, k2, stride=s2, padding=padding_for(k2, s2)),  # repeated: conv
            nn.ReLU(),
            ResidualBlock(c2),  # residual block
        )
        with torch.no_grad():
            flat = self.features(torch.zeros(1, VIEW_SHAPE[2], *VIEW_SHAPE[:2])).numel()
        self.head = nn.Sequential(
            nn.Flatten(),
            nn.Dropout(dropout),
            nn.Linear(flat, hidden),  # fully connected, 16
            nn.ReLU(),
            nn.Linear(hidden, hidden),  # fully connected, 16
            nn.ReLU(),
            nn.Linear(hidden, int(actions)),  # one output per action
        )

    def forward(self, views: torch.Tensor) -> torch.Tensor:
        # in the weights' precision: float32 as trained, float64 for CPU-independent inference
        x = views.permute(0, 3, 1, 2).to(self.head[-1].weight.dtype) / 255.0
        return self.head(self.features(x))
