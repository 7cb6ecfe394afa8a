"""One view at a time through a trained network, in numpy.

CA-RRT asks for the probabilities of one view at a time, inside its loop (a node's are needed
when it is expanded). torch spends ~30-50 us of fixed cost on each operation of so small a
network, which is most of the cost of a view; numpy does the same arithmetic with about a
microsecond of overhead per operation. `compile_network` reads the trained torch modules, and
`NumpyNetwork` runs them, activations held as (height x width, channels) rows: a convolution
gathers whole rows (one cell's channels) into its patches, which is several times cheaper than
gathering single numbers, and takes one matrix product.

A first convolution whose kernel is its stride, unpadded, reads each k x k tile of the image on
its own (`_TileConv`): the paper's network as we shape it reads one 8 x 8 map cell per output.
Its output at a cell is then a function of that cell's tile alone, and is computed once per
tile ever met. A view that comes as a grid of tile numbers (`carrt.view.TileAtlas`, from its
signature) skips both its image and that convolution; an image is cut into its tiles and takes
the same per-tile rows, so the two give the same numbers, bit for bit.

One view at a time is also what makes a view's probabilities a function of the view alone,
never of what else was in a batch (torch's batched and single results differ in the last bits),
so that a cache of them, shared by the runs of a worker, cannot make results depend on the
order in which the runs came.
"""

from __future__ import annotations

import math

import numpy as np
from torch import nn

from carrt.bc.model import ResidualBlock


def _rows_of(weight: np.ndarray) -> np.ndarray:
    """torch's (out, in, k, k) weight as (k * k * in, out), rows ordered (ky, kx, in) as the
    patches are laid out."""
    return weight.transpose(2, 3, 1, 0).reshape(-1, weight.shape[0])


class _Conv:
    """A convolution over (h, w, c) activations as one matrix product: whole cells (rows of c
    channels) are gathered into patches by an index computed once, from a padded buffer whose
    border stays zero."""

    def __init__(self, conv: nn.Conv2d, in_shape: tuple[int, int, int], scale: float = 1.0):
        (k, _), (s, _), (p, _) = conv.kernel_size, conv.stride, conv.padding
        weight = conv.weight.detach().double().numpy() * scale
        self.weight = np.ascontiguousarray(_rows_of(weight), dtype=np.float32)
        self.bias = conv.bias.detach().numpy().astype(np.float32)
        h, w, c = in_shape
        hp, wp = h + 2 * p, w + 2 * p
        oh, ow = (hp - k) // s + 1, (wp - k) // s + 1
        self.pad, self.channels = p, c
        self.padded = np.zeros((hp, wp, c), np.float32) if p else None
        oy, ox, ky, kx = np.ix_(np.arange(oh), np.arange(ow), np.arange(k), np.arange(k))
        self.cells = ((oy * s + ky) * wp + (ox * s + kx)).reshape(-1)
        self.patch_shape = (oh * ow, k * k * c)
        self.out_shape = (oh, ow, weight.shape[0])
        # numpy broadcasts a bias row ~5x slower than it adds a whole array: spelled out
        self.bias = np.ascontiguousarray(np.broadcast_to(self.bias, (oh * ow, len(self.bias))))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        if self.padded is not None:
            p = self.pad
            self.padded[p:-p, p:-p] = x
            x = self.padded
        patches = x.reshape(-1, self.channels).take(self.cells, axis=0).reshape(self.patch_shape)
        if patches.dtype != np.float32:
            patches = patches.astype(np.float32)
        out = patches @ self.weight
        out += self.bias
        return out.reshape(self.out_shape)


class _TileConv:
    """A first convolution with kernel = stride = k, unpadded, over a uint8 image of k x k
    tiles: each tile's output row (ReLU included when the network applies one next) computed
    once, one tile at a time and in float64, then kept in float32 by tile content and by atlas
    tile number."""

    def __init__(self, conv: nn.Conv2d, in_shape: tuple[int, int, int], relu: bool):
        (k, _), weight = conv.kernel_size, conv.weight.detach().double().numpy()
        h, w, c = in_shape
        self.k, self.channels, self.relu = k, c, relu
        self.weight = _rows_of(weight) / 255.0  # torch divides the uint8 view by 255
        self.bias = conv.bias.detach().double().numpy()
        self.out_shape = (h // k, w // k, weight.shape[0])
        self._by_content: dict[bytes, np.ndarray] = {}
        self._table = np.zeros((0, weight.shape[0]), np.float32)  # per atlas tile number

    @staticmethod
    def fits(conv: nn.Conv2d, in_shape: tuple[int, int, int]) -> bool:
        (k, _), (s, _), (p, _) = conv.kernel_size, conv.stride, conv.padding
        return k == s and p == 0 and in_shape[0] % k == 0 and in_shape[1] % k == 0

    def row(self, tile: np.ndarray) -> np.ndarray:
        key = tile.tobytes()
        found = self._by_content.get(key)
        if found is None:
            out = tile.reshape(1, -1).astype(np.float64) @ self.weight + self.bias
            found = out[0].astype(np.float32)
            if self.relu:
                np.maximum(found, 0, out=found)
            self._by_content[key] = found
        return found

    def __call__(self, image: np.ndarray) -> np.ndarray:
        (oh, ow, _), k, c = self.out_shape, self.k, self.channels
        tiles = image.reshape(oh, k, ow, k, c).transpose(0, 2, 1, 3, 4).reshape(-1, k, k, c)
        return np.stack([self.row(t) for t in tiles]).reshape(self.out_shape)

    def from_tiles(self, ids: np.ndarray, tiles: list[np.ndarray]) -> np.ndarray:
        """The output for a view given as tile numbers into `tiles` (an atlas's)."""
        if len(self._table) < len(tiles):
            new = [self.row(t) for t in tiles[len(self._table) :]]
            self._table = np.concatenate([self._table, np.stack(new)])
        return self._table.take(ids.reshape(-1), axis=0).reshape(self.out_shape)


class _Linear:
    def __init__(self, linear: nn.Linear, columns: np.ndarray | None = None):
        weight = linear.weight.detach().numpy()
        if columns is not None:  # inputs flattened in another order than torch's
            weight = weight[:, columns]
        self.weight = np.ascontiguousarray(weight.T, dtype=np.float32)
        self.bias = linear.bias.detach().numpy().astype(np.float32)
        self.out_shape = self.bias.shape

    def __call__(self, x: np.ndarray) -> np.ndarray:
        out = np.dot(x, self.weight)  # one view: a vector, which np.dot takes fastest
        out += self.bias
        return out


class _ReLU:
    """In place, against zeros of the activation's shape: numpy compares with a whole array
    ~4x faster than with the scalar 0."""

    def __init__(self, shape: tuple[int, ...]):
        self.zeros = np.zeros(shape, np.float32)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return np.maximum(x, self.zeros, out=x)


class _Residual:
    def __init__(self, block: ResidualBlock, in_shape: tuple[int, int, int]):
        self.conv1 = _Conv(block.conv1, in_shape)
        self.conv2 = _Conv(block.conv2, self.conv1.out_shape)
        self.relu = _ReLU(self.conv2.out_shape)
        self.out_shape = self.conv2.out_shape

    def __call__(self, x: np.ndarray) -> np.ndarray:
        out = self.conv2(self.relu(self.conv1(x)))
        out += x
        return self.relu(out)


def softmax(logits: np.ndarray) -> list[float]:
    """Probabilities from one view's logits, in float64, the same for every caller."""
    z = logits.tolist()
    top = max(z)
    e = [math.exp(v - top) for v in z]
    total = sum(e)
    return [v / total for v in e]


class NumpyNetwork:
    """A compiled network: one (H, W, 3) uint8 view, or its grid of tile numbers when the
    first layer reads tiles (`reads_tiles`), -> its logits, float32."""

    def __init__(self, first, layers: list, view_shape: tuple[int, int, int]):
        self.first, self.layers, self.view_shape = first, layers, view_shape
        self.reads_tiles = isinstance(first, _TileConv)

    def _rest(self, x: np.ndarray) -> np.ndarray:
        for layer in self.layers:
            x = layer(x)
        return x

    def logits(self, view: np.ndarray) -> np.ndarray:
        if view.shape != self.view_shape:
            raise ValueError(f"a view of shape {view.shape}: the network reads {self.view_shape}")
        return self._rest(self.first(view))

    def logits_of_tiles(self, ids: np.ndarray, tiles: list[np.ndarray]) -> np.ndarray:
        return self._rest(self.first.from_tiles(ids, tiles))

    def probabilities(self, view: np.ndarray) -> np.ndarray:
        """Softmax of the logits, float64, as `ClonedPolicy.probabilities` gives them."""
        return np.array(softmax(self.logits(view)))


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
    head, *modules = modules
    if _TileConv.fits(head, view_shape):
        relu = bool(modules) and isinstance(modules[0], nn.ReLU)
        first = _TileConv(head, view_shape, relu)
        if relu:
            modules = modules[1:]
    else:
        first = _Conv(head, view_shape, scale=1 / 255.0)
    layers: list = []
    flattened, x_shape = False, first.out_shape
    for m in modules:
        if isinstance(m, nn.Conv2d):
            layers.append(_Conv(m, x_shape))
            x_shape = layers[-1].out_shape
        elif isinstance(m, ResidualBlock):
            layers.append(_Residual(m, x_shape))
            x_shape = layers[-1].out_shape
        elif isinstance(m, nn.ReLU):
            layers.append(_ReLU(x_shape))
        elif isinstance(m, nn.Flatten):
            layers.append(np.ravel)
            x_shape = (int(np.prod(x_shape)),)
        elif isinstance(m, nn.Linear):
            layers.append(_Linear(m, None if flattened else columns))
            x_shape, flattened = layers[-1].out_shape, True
        # dropout: the identity at inference
    return NumpyNetwork(first, layers, view_shape)
