"""One view at a time through a trained network, in numpy.

CA-RRT asks for the probabilities of one view at a time, inside its loop (a node's are needed
when it is expanded). torch's fixed cost on each operation of so small a network is most of the
cost of a view; numpy does the same arithmetic with far less overhead per operation, so what
costs is the number of operations (`make bench`, section views, times a view both ways).
`compile_network` reads the trained torch modules into `NumpyNetwork`, which spends three or
four a layer:

- A map of activations is held as rows, one per cell (height x width, row-major) with its
  channels, plus a column of ones and a last row of zeros. A convolution gathers whole rows
  into its patches by an index computed once (padding reads the zero row), and takes one
  matrix product straight into the next layer's rows. The ones column carries the bias
  (through the weights of the kernel's centre, which always reads a real cell) and renews
  itself (a weight of 1 from it to it), so that no layer adds a bias or copies into a padded
  buffer. ReLU works in place (the ones stay one, the zeros zero).
- A fully connected layer reads the flattened rows (or the previous layer's outputs and a 1)
  with weights laid out to match, torch's (channel, height, width) order included.

A first convolution whose kernel is its stride, unpadded, reads each k x k tile of the image on
its own (`TileConvLayer`): the paper's network as we shape it reads one 8 x 8 map cell per output.
Its output at a cell is then a function of that cell's tile alone, and is computed once per
tile ever met. A view that comes as its grid of tile kinds (`carrt.view.kinds_of`, from its
signature) skips both its image and that convolution; an image is cut into its tiles and takes
the same per-tile rows, so the two give the same numbers, bit for bit.

One view at a time is also what makes a view's probabilities a function of the view alone,
never of what else was in a batch (torch's batched and single results differ in the last bits),
so that a cache of them, shared by the runs of a worker, cannot make results depend on the
order in which the runs came.

The same view must also give the same draws on every machine, and BLAS kernels differ from one
CPU to the next in the order they sum a product and in whether they fuse a multiply-add, which
moves the last bits of every layer. In float32 a cumulative probability then differs between
CPUs in its last bits, and over the tens of millions of draws of a sweep some uniform numbers
fall between the two values: other actions, other trees. So the network runs in float64, where
those differences are a few float64 ulps, and `on_grid` rounds its probabilities to multiples of
2**-GRID_BITS before anything draws from them. Two machines then round a probability
differently only when it lies within those few ulps of a rounding boundary (a chance of about
their ratio to the grid's step), and even then a draw changes only when
its uniform number falls in that one step. Everything after the grid (the cumulative, the
smoothing, the draw) is exact or plain IEEE arithmetic on the same numbers, which every machine
rounds alike. tests/test_determinism.py perturbs the network's float64 weights and inputs by a
few ulps and checks that every probability on the grid, and every draw of a CA-RRT run, stay
the same.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import accumulate

import numpy as np
from torch import nn

from carrt.bc.model import ResidualBlock

# float64 throughout: see the module's docstring
DTYPE = np.float64
# probabilities are multiples of 2**-GRID_BITS (`on_grid`)
GRID_BITS = 20


def _rows_buffer(cells: int, channels: int) -> np.ndarray:
    """A map's activations: a row per cell, its channels and a 1; then a row of zeros."""
    buffer = np.zeros((cells + 1, channels + 1), DTYPE)
    buffer[:cells, channels] = 1.0
    return buffer


def _geometry(conv: nn.Conv2d) -> tuple[int, int, int]:
    (k, _), (s, _), (p, _) = conv.kernel_size, conv.stride, conv.padding
    return k, s, p


# np.dot itself, without the check for other array types that np.dot makes in Python first
_dot = getattr(np.dot, "_implementation", np.dot)


class ConvLayer:
    """A convolution from one map's rows to the next's, as one matrix product."""

    def __init__(
        self,
        conv: nn.Conv2d,
        in_shape: tuple[int, int, int],
        scale: float = 1.0,
        renew_ones: bool = True,
    ):
        k, s, p = _geometry(conv)
        h, w, c = in_shape
        weight = conv.weight.detach().double().numpy() * scale  # (out, in, k, k)
        out = weight.shape[0]
        oh, ow = (h + 2 * p - k) // s + 1, (w + 2 * p - k) // s + 1
        # the patch of output cell (oy, ox): input rows (oy s + ky - p, ox s + kx - p), the zero
        # row (h w) where that falls outside the map
        oy, ox, ky, kx = np.ix_(np.arange(oh), np.arange(ow), np.arange(k), np.arange(k))
        y, x = oy * s + ky - p, ox * s + kx - p
        inside = (y >= 0) & (y < h) & (x >= 0) & (x < w)
        self.cells = np.where(inside, y * w + x, h * w).reshape(-1)
        # weights (k, k, in + 1, out + 1), rows ordered (ky, kx, in) as the patches are laid out;
        # the centre tap (p, p) reads a real cell for every output, so its ones carry the bias
        full = np.zeros((k, k, c + 1, out + 1))
        full[:, :, :c, :out] = weight.transpose(2, 3, 1, 0)
        full[p, p, c, :out] = conv.bias.detach().double().numpy()
        if renew_ones:  # a residual's second convolution leaves the ones to its input's
            full[p, p, c, out] = 1.0
        self.weight = np.ascontiguousarray(full.reshape(-1, out + 1), dtype=DTYPE)
        self.patch_shape = (oh * ow, k * k * (c + 1))
        self.out_shape = (oh, ow, out)
        self.out = _rows_buffer(oh * ow, out)
        self._rows = self.out[: oh * ow]

    @staticmethod
    def fits(conv: nn.Conv2d) -> bool:
        """Whether the kernel's centre reads a real cell for every output (no padding beyond
        "same")."""
        k, _, p = _geometry(conv)
        return 2 * p <= k - 1

    def __call__(self, rows: np.ndarray) -> np.ndarray:
        patches = rows.take(self.cells, axis=0).reshape(self.patch_shape)
        _dot(patches, self.weight, self._rows)  # (np.matmul's BLAS call, with less around it)
        return self.out


class _ReLU:
    """In place, against zeros of the activation's shape: numpy compares with a whole array
    faster than with the scalar 0."""

    def __init__(self, shape: tuple[int, ...]):
        self.zeros = np.zeros(shape, DTYPE)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return np.maximum(x, self.zeros, out=x)


class ResidualLayer:
    def __init__(self, block: ResidualBlock, in_shape: tuple[int, int, int]):
        self.conv1 = ConvLayer(block.conv1, in_shape)
        self.conv2 = ConvLayer(block.conv2, self.conv1.out_shape, renew_ones=False)
        self.relu = _ReLU(self.conv2.out.shape)
        self.out, self.out_shape = self.conv2.out, self.conv2.out_shape

    def __call__(self, rows: np.ndarray) -> np.ndarray:
        out = self.conv2(self.relu(self.conv1(rows)))
        out += rows  # the input's ones restore the ones column
        return self.relu(out)


class LinearLayer:
    """A fully connected layer over a vector that ends in a 1 (the bias's input), giving one
    that does too unless it is the last layer. `layout`, for the first one after the maps: the
    flattened rows' torch input index per position (-1 the ones, -2 the zero row)."""

    def __init__(self, linear: nn.Linear, layout: np.ndarray | None, last: bool):
        weight = linear.weight.detach().double().numpy()  # (out, in)
        bias = linear.bias.detach().double().numpy()
        out = weight.shape[0]
        if layout is None:
            layout = np.append(np.arange(weight.shape[1]), -1)
        full = np.zeros((len(layout), out + (0 if last else 1)))
        real = layout >= 0
        full[real, :out] = weight[:, layout[real]].T
        ones = int(np.flatnonzero(layout == -1)[0])  # one 1 carries the bias
        full[ones, :out] = bias
        if not last:
            full[ones, out] = 1.0
        self.weight = np.ascontiguousarray(full, dtype=DTYPE)
        self.out_shape = (full.shape[1],)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return _dot(x, self.weight)  # one view: a vector, which np.dot takes fastest


class TileConvLayer:
    """A first convolution with kernel = stride = k, unpadded, over a uint8 image of k x k
    tiles: each tile's output row (ReLU included when the network applies one next, and the
    ones column) computed once, one tile at a time, and kept by tile content and by tile kind."""

    def __init__(self, conv: nn.Conv2d, in_shape: tuple[int, int, int], relu: bool):
        k, _, _ = _geometry(conv)
        weight = conv.weight.detach().double().numpy()
        h, w, c = in_shape
        self.k, self.channels, self.relu = k, c, relu
        self.weight = weight.transpose(2, 3, 1, 0).reshape(-1, weight.shape[0]) / 255.0
        self.bias = conv.bias.detach().double().numpy()  # torch divides the view by 255: above
        self.out_shape = (h // k, w // k, weight.shape[0])
        self.out = _rows_buffer(h // k * (w // k), weight.shape[0])
        self._rows = self.out[:-1]
        self._by_content: dict[bytes, np.ndarray] = {}
        self._table = np.zeros((0, weight.shape[0] + 1), DTYPE)  # per tile kind

    @staticmethod
    def fits(conv: nn.Conv2d, in_shape: tuple[int, int, int]) -> bool:
        k, s, p = _geometry(conv)
        return k == s and p == 0 and in_shape[0] % k == 0 and in_shape[1] % k == 0

    def row(self, tile: np.ndarray) -> np.ndarray:
        key = tile.tobytes()
        found = self._by_content.get(key)
        if found is None:
            out = (tile.reshape(1, -1).astype(DTYPE) @ self.weight + self.bias)[0]
            found = np.append(out, 1.0)
            if self.relu:
                np.maximum(found, 0, out=found)
            self._by_content[key] = found
        return found

    def __call__(self, image: np.ndarray) -> np.ndarray:
        (oh, ow, _), k, c = self.out_shape, self.k, self.channels
        tiles = image.reshape(oh, k, ow, k, c).transpose(0, 2, 1, 3, 4).reshape(-1, k, k, c)
        self._rows[:] = [self.row(t) for t in tiles]
        return self.out

    def forget(self) -> None:
        self._by_content.clear()
        self._table = self._table[:0]

    def known(self) -> tuple[dict[bytes, np.ndarray], np.ndarray]:
        """The rows it holds, for `recall` (the table is replaced as it grows, never written)."""
        return dict(self._by_content), self._table

    def recall(self, known: tuple[dict[bytes, np.ndarray], np.ndarray]) -> None:
        by_content, self._table = known
        self._by_content.clear()
        self._by_content.update(by_content)

    def from_tiles(self, kinds: np.ndarray, tiles: list[np.ndarray]) -> np.ndarray:
        """The output for a view given as tile kinds, indexes into `tiles` (an atlas's)."""
        if len(self._table) < len(tiles):
            new = [self.row(t) for t in tiles[len(self._table) :]]
            self._table = np.concatenate([self._table, np.stack(new)])
        self._table.take(kinds.reshape(-1), axis=0, out=self._rows)
        return self.out


class _ImageRows:
    """A uint8 image as the first convolution's input rows."""

    def __init__(self, shape: tuple[int, int, int]):
        h, w, c = shape
        self.out = _rows_buffer(h * w, c)
        self._rows = self.out[: h * w, :c]
        self.channels = c

    def __call__(self, image: np.ndarray) -> np.ndarray:
        self._rows[:] = image.reshape(-1, self.channels)
        return self.out


def softmax(logits: np.ndarray) -> list[float]:
    """Probabilities from one view's logits, in float64, the same for every caller."""
    z = logits.tolist()
    top = max(z)
    e = [math.exp(v - top) for v in z]
    total = sum(e)
    return [v / total for v in e]


def on_grid(probabilities: Sequence[float]) -> list[float]:
    """The probabilities rounded to multiples of 2**-GRID_BITS, summing to exactly 1.

    The cumulative is rounded, not each probability, so that the rounded ones still sum to 1
    and none moves by more than one step; every number returned, and every partial sum of them,
    is exact in float64, so that what draws from them sees the same numbers on every machine
    (the module's docstring).
    """
    cum = list(accumulate(probabilities))
    scale = _GRID / cum[-1] if cum[-1] > 0.0 else math.nan
    if not 0.0 < scale < math.inf or min(probabilities) < 0.0:  # nan, inf, zero or negative
        raise ValueError(f"probabilities={list(probabilities)}: not a distribution")
    ticks = [round(c * scale) for c in cum]
    ticks[-1] = _GRID
    return [(b - a) * _STEP for a, b in zip([0, *ticks], ticks, strict=False)]


_GRID = 1 << GRID_BITS
_STEP = 1.0 / _GRID


class NumpyNetwork:
    """A compiled network: one (H, W, 3) uint8 view, or its grid of tile kinds when the first
    layer reads tiles (`reads_tiles`), -> its logits, float64."""

    def __init__(self, first, layers: list, view_shape: tuple[int, int, int]):
        self.first, self.layers, self.view_shape = first, layers, view_shape
        self.reads_tiles = isinstance(first, TileConvLayer)

    def _rest(self, x: np.ndarray) -> np.ndarray:
        for layer in self.layers:
            x = layer(x)
        return x.copy()  # the layers' buffers are reused by the next view

    def logits(self, view: np.ndarray) -> np.ndarray:
        if view.shape != self.view_shape:
            raise ValueError(f"a view of shape {view.shape}: the network reads {self.view_shape}")
        return self._rest(self.first(view))

    def logits_of_tiles(self, kinds: np.ndarray, tiles: list[np.ndarray]) -> np.ndarray:
        return self._rest(self.first.from_tiles(kinds, tiles))

    def probabilities(self, view: np.ndarray) -> np.ndarray:
        """Softmax of the logits, float64, as `ClonedPolicy.probabilities` gives them."""
        return np.array(softmax(self.logits(view)))


SUPPORTED = (nn.Conv2d, nn.ReLU, ResidualBlock, nn.Flatten, nn.Dropout, nn.Linear)


def _layout(shape: tuple[int, int, int]) -> np.ndarray:
    """Per position of a map's flattened rows, torch's flattened (channel, y, x) index; -1 for
    the ones column, -2 for the zero row."""
    h, w, c = shape
    layout = np.full((h * w + 1, c + 1), -2)
    layout[: h * w, c] = -1
    cell = np.arange(h * w)[:, None]
    layout[: h * w, :c] = np.arange(c)[None, :] * (h * w) + cell
    return layout.reshape(-1)


def compile_network(model: nn.Module, view_shape=(56, 56, 3)) -> NumpyNetwork | None:
    """The numpy form of `model` (a PaperCNN, or any network of `features` and `head`
    sequences of the SUPPORTED layers), or None when it holds anything else: the caller then
    runs torch."""
    modules = []
    for part in ("features", "head"):
        seq = getattr(model, part, None)
        if not isinstance(seq, nn.Sequential):
            return None
        modules.extend(seq)
    if not all(isinstance(m, SUPPORTED) for m in modules) or not isinstance(modules[0], nn.Conv2d):
        return None
    convs = [m for m in modules if isinstance(m, nn.Conv2d)]
    convs += [c for m in modules if isinstance(m, ResidualBlock) for c in (m.conv1, m.conv2)]
    for m in convs:
        if (
            m.groups != 1
            or m.dilation != (1, 1)
            or m.padding_mode != "zeros"
            or m.bias is None
            or len({*m.kernel_size}) != 1
            or len({*m.stride}) != 1
            or not isinstance(m.padding, tuple)
            or len({*m.padding}) != 1
            or not ConvLayer.fits(m)
        ):
            return None
    if not isinstance(modules[-1], nn.Linear):
        return None
    head, *modules = modules
    if TileConvLayer.fits(head, view_shape):
        relu = bool(modules) and isinstance(modules[0], nn.ReLU)
        first = TileConvLayer(head, view_shape, relu)
        layers: list = []
        if relu:
            modules = modules[1:]
    else:
        first = _ImageRows(view_shape)
        layers = [ConvLayer(head, view_shape, scale=1 / 255.0)]
    start = layers[0] if layers else first
    shape, array = start.out_shape, start.out.shape  # the map's (h, w, c); what is handed on
    layout, flattened, last = None, False, modules[-1]
    for m in modules:
        if isinstance(m, nn.Conv2d | ResidualBlock):
            layers.append((ConvLayer if isinstance(m, nn.Conv2d) else ResidualLayer)(m, shape))
            shape, array = layers[-1].out_shape, layers[-1].out.shape
        elif isinstance(m, nn.ReLU):
            layers.append(_ReLU(array))
        elif isinstance(m, nn.Flatten):
            layout, flattened = _layout(shape), True
            layers.append(np.ndarray.ravel)  # (np.ravel's own checks, a Python call, skipped)
            array = (layout.size,)
        elif isinstance(m, nn.Linear):
            if not flattened:
                return None  # a fully connected layer over an unflattened map
            layers.append(LinearLayer(m, layout, m is last))
            layout, array = None, layers[-1].out_shape  # the next reads this one's outputs
        # dropout: the identity at inference
    return NumpyNetwork(first, layers, view_shape)
