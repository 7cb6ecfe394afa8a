"""One view at a time through a trained network, in numpy.

CA-RRT asks for the probabilities of one view at a time, inside its loop (a node's are needed
when it is expanded). torch spends ~30-50 us of fixed cost on each operation of so small a
network, which is most of the cost of a view; numpy does the same arithmetic with a few
microseconds of overhead per operation. `compile_network` reads the trained torch modules, and
`NumpyNetwork` runs them: convolutions as one matrix product over the image's patches, in
height x width x channel layout.

One view at a time is also what makes a view's probabilities a function of the view alone,
never of what else was in a batch (torch's batched and single results differ in the last bits),
so that a cache of them, shared by the runs of a worker, cannot make results depend on the
order in which the runs came.
"""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import as_strided
from torch import nn

from carrt.bc.model import ResidualBlock


class _Conv:
    """A convolution as one matrix product: the input's patches are gathered by an index
    computed once for the input's shape, into a padded buffer whose border stays zero."""

    def __init__(self, conv: nn.Conv2d, in_shape: tuple[int, int, int], scale: float = 1.0):
        (k, _), (s, _), (p, _) = conv.kernel_size, conv.stride, conv.padding
        weight = conv.weight.detach().double().numpy() * scale  # (out, in, k, k)
        # rows ordered (ky, kx, in), as the patches are laid out
        self.weight = np.ascontiguousarray(
            weight.transpose(2, 3, 1, 0).reshape(-1, weight.shape[0]), dtype=np.float32
        )
        self.bias = conv.bias.detach().numpy().astype(np.float32)
        h, w, c = in_shape
        self.pad = p
        self.buffer = np.zeros((h + 2 * p, w + 2 * p, c), np.float32) if p else None
        hp, wp = h + 2 * p, w + 2 * p
        oh, ow = (hp - k) // s + 1, (wp - k) // s + 1
        flat = np.arange(hp * wp * c).reshape(hp, wp, c)
        r, q, e = flat.strides
        patches = as_strided(flat, (oh, ow, k, k, c), (r * s, q * s, r, q, e))
        self.index = patches.reshape(oh * ow, k * k * c).copy()
        self.out_shape = (oh, ow, weight.shape[0])

    def __call__(self, x: np.ndarray) -> np.ndarray:
        if self.buffer is not None:
            p = self.pad
            self.buffer[p:-p, p:-p] = x
            x = self.buffer
        patches = x.reshape(-1)[self.index]
        if patches.dtype != np.float32:
            patches = patches.astype(np.float32)
        out = patches @ self.weight
        out += self.bias
        return out.reshape(self.out_shape)


class _Linear:
    def __init__(self, linear: nn.Linear, columns: np.ndarray | None = None):
        weight = linear.weight.detach().numpy()
        if columns is not None:  # inputs flattened in another order than torch's
            weight = weight[:, columns]
        self.weight = np.ascontiguousarray(weight.T, dtype=np.float32)
        self.bias = linear.bias.detach().numpy().astype(np.float32)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        out = x @ self.weight
        out += self.bias
        return out


def _relu(x: np.ndarray) -> np.ndarray:
    return np.maximum(x, 0, out=x)


class _Residual:
    def __init__(self, block: ResidualBlock, in_shape: tuple[int, int, int]):
        self.conv1 = _Conv(block.conv1, in_shape)
        self.conv2 = _Conv(block.conv2, self.conv1.out_shape)
        self.out_shape = self.conv2.out_shape

    def __call__(self, x: np.ndarray) -> np.ndarray:
        out = self.conv2(_relu(self.conv1(x)))
        out += x
        return _relu(out)


class NumpyNetwork:
    """A compiled network: one (H, W, 3) uint8 view -> its logits, float32."""

    def __init__(self, layers: list, view_shape: tuple[int, int, int]):
        self.layers, self.view_shape = layers, view_shape

    def logits(self, view: np.ndarray) -> np.ndarray:
        x = view  # uint8: the first convolution's weights carry torch's division by 255
        for layer in self.layers:
            x = layer(x)
        return x

    def probabilities(self, view: np.ndarray) -> np.ndarray:
        """Softmax of the logits, in float64 as `ClonedPolicy.probabilities` gives them."""
        z = self.logits(view).astype(np.float64)
        z = np.exp(z - z.max())
        return z / z.sum()


SUPPORTED = (nn.Conv2d, nn.ReLU, ResidualBlock, nn.Flatten, nn.Dropout, nn.Linear)


def compile_network(model: nn.Module, view_shape=(56, 56, 3)) -> NumpyNetwork | None:
    """The numpy form of `model` (a PaperCNN, or any network of `features` and `head`
    sequences of the SUPPORTED layers), or None when it holds anything else: the caller then
    runs torch."""
    import torch

    modules = []
    for part in ("features", "head"):
        seq = getattr(model, part, None)
        if not isinstance(seq, nn.Sequential):
            return None
        modules.extend(seq)
    if not all(isinstance(m, SUPPORTED) for m in modules) or not isinstance(modules[0], nn.Conv2d):
        return None
    for m in modules:
        if isinstance(m, nn.Conv2d) and (
            m.groups != 1
            or m.dilation != (1, 1)
            or m.padding_mode != "zeros"
            or m.bias is None
            or len({*m.kernel_size}) != 1
            or len({*m.stride}) != 1
            or not isinstance(m.padding, tuple)
            or len({*m.padding}) != 1
        ):
            return None
    # the feature map's shape, to flatten it in torch's (channel, height, width) order
    with torch.no_grad():
        h, w, c = view_shape
        shape = model.features(torch.zeros(1, c, h, w)).shape[1:]
    channels, height, width = shape
    # our flattened index (y, x, ch) -> torch's (ch, y, x)
    columns = np.arange(channels * height * width).reshape(channels, height, width)
    columns = columns.transpose(1, 2, 0).reshape(-1)
    layers: list = []
    flattened, first = False, True
    x_shape = view_shape
    for m in modules:
        if isinstance(m, nn.Conv2d):
            layers.append(_Conv(m, x_shape, scale=1 / 255.0 if first else 1.0))
            x_shape, first = layers[-1].out_shape, False
        elif isinstance(m, ResidualBlock):
            layers.append(_Residual(m, x_shape))
            x_shape = layers[-1].out_shape
        elif isinstance(m, nn.ReLU):
            layers.append(_relu)
        elif isinstance(m, nn.Flatten):
            layers.append(np.ravel)
        elif isinstance(m, nn.Linear):
            layers.append(_Linear(m, None if flattened else columns))
            flattened = True
        # dropout: the identity at inference
    return NumpyNetwork(layers, view_shape)
