"""The paper's behaviour-cloning network (Sec. IV-B, "Experiment Setup").

"A convolutional layer, followed by a residual block, repeated, followed by two fully-connected
layers both with 16 output nodes, and a final layer with an output size of 7 [...] A dropout
layer is used with a dropout rate of 10%." Input: minigrid's first-person view at tile size 8,
56 x 56 x 3.

Where the paper is silent we choose: 3x3 convolutions of stride 2 (56 -> 28 -> 14) with 8 and
16 channels (small, because every distinct view of a run goes through it on a CPU: ~4x cheaper
than 16 and 32), residual blocks of two 3x3 convolutions, ReLU throughout, and the dropout before
the first fully-connected layer, where most of the parameters are.
"""

from __future__ import annotations

import torch
from torch import nn

VIEW_SHAPE = (56, 56, 3)
N_ACTIONS = 7


class ResidualBlock(nn.Module):
    def __init__(self, channels: int):
        super().__init__()
        self.conv1 = nn.Conv2d(channels, channels, 3, padding=1)
        self.conv2 = nn.Conv2d(channels, channels, 3, padding=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.relu(x + self.conv2(torch.relu(self.conv1(x))))


class PaperCNN(nn.Module):
    """Views (N, 56, 56, 3) uint8 -> action logits (N, 7)."""

    def __init__(self, channels: tuple[int, int] = (8, 16), hidden: int = 16, dropout: float = 0.1):
        super().__init__()
        c1, c2 = channels
        self.features = nn.Sequential(
            nn.Conv2d(3, c1, 3, stride=2, padding=1),  # conv
            nn.ReLU(),
            ResidualBlock(c1),  # residual block
            nn.Conv2d(c1, c2, 3, stride=2, padding=1),  # repeated: conv
            nn.ReLU(),
            ResidualBlock(c2),  # residual block
        )
        self.head = nn.Sequential(
            nn.Flatten(),
            nn.Dropout(dropout),
            nn.Linear(c2 * 14 * 14, hidden),  # fully connected, 16
            nn.ReLU(),
            nn.Linear(hidden, hidden),  # fully connected, 16
            nn.ReLU(),
            nn.Linear(hidden, N_ACTIONS),  # one output per action
        )

    def forward(self, views: torch.Tensor) -> torch.Tensor:
        x = views.permute(0, 3, 1, 2).float() / 255.0
        return self.head(self.features(x))
