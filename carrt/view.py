"""The agent's first-person view, computed from the Simulator's state instead of minigrid's grids.

minigrid builds a view by slicing its grid into a new `Grid`, rotating that grid object by
object, walking it for occlusion and rendering it tile by tile (`MiniGridEnv.gen_obs_grid`,
`Grid.render`): ~230 us for the window and ~550 us for the image. CA-RRT needs the window for
every new state it meets and the image for every view new to its policy, so this module does the
same with a few numpy operations over what the Simulator already knows:

- the map's static objects never change: they are encoded once into an array padded with wall
  (minigrid reads outside the grid as wall), and the mutable objects are laid over it from the
  state's codes;
- the window is cut out of that array and rotated as minigrid rotates it, so that equal
  first-person windows on any map give equal signatures;
- occlusion is minigrid's `Grid.process_vis`, run over the window's see-behind pattern and
  cached by that pattern, for every map of the process;
- the signature is what `gen_obs_grid` gives, and the image a function of it alone: the tiles
  it names (`TileAtlas.ids`) gathered from an atlas that minigrid's own `Grid.render_tile`
  drew, so that it is the same image, pixel for pixel (tests/test_view.py checks it against
  `get_pov_render`). A network that reads tiles (carrt.bc.inference) takes the tile numbers
  and never needs the image.
"""

from __future__ import annotations

import math

import numpy as np
from minigrid.core.grid import Grid
from minigrid.core.world_object import Wall, WorldObj

EMPTY = 1  # minigrid's OBJECT_TO_IDX["empty"]: a cell without an object encodes as (1, 0, 0)
# in `FirstPersonView.visible`: an occluded cell, and the agent's cell with empty hands (no
# packed encoding takes these values: a type index is below 256)
OCCLUDED = -1
NOTHING = -2


def _pack(encoding) -> int:
    kind, color, state = (int(v) for v in encoding)
    return kind << 16 | color << 8 | state


# see-behind pattern (a view size's worth of bools, as bytes) -> what is visible: the same
# pattern gives the same visibility on every map, so the process keeps one table
_VISIBILITY: dict[bytes, np.ndarray] = {}


def process_vis(see_behind: list[list[bool]], size: int) -> np.ndarray:
    """minigrid's `Grid.process_vis` over a see-behind pattern indexed [i][j] (i across, j up
    the view from the agent's row, size - 1), with the agent at (size // 2, size - 1)."""
    mask = [[False] * size for _ in range(size)]
    mask[size // 2][size - 1] = True
    for j in reversed(range(size)):
        for i in range(size - 1):
            if mask[i][j] and see_behind[i][j]:
                mask[i + 1][j] = True
                if j > 0:
                    mask[i + 1][j - 1] = mask[i][j - 1] = True
        for i in reversed(range(1, size)):
            if mask[i][j] and see_behind[i][j]:
                mask[i - 1][j] = True
                if j > 0:
                    mask[i - 1][j - 1] = mask[i][j - 1] = True
    return np.array(mask, dtype=bool)


class FirstPersonView:
    """Signatures and images of the Simulator's current view.

    Built from a Simulator right after its scan of the env (the static part of the map is read
    then); `Simulator.first_person_view` and `Simulator.view_signature` build one on first use.
    """

    def __init__(self, sim):
        env = sim.env
        self.sim = sim
        self.size = size = int(env.agent_view_size)
        self.see_through_walls = bool(env.see_through_walls)
        pad = size - 1
        width, height = sim.width, sim.height
        self._pad, self._padded_height = pad, height + 2 * pad
        # packed encodings (`_pack`) indexed [x + pad, y + pad], flattened
        background = np.full((width + 2 * pad, height + 2 * pad), _pack(Wall().encode()), np.int64)
        inner = background[pad : pad + width, pad : pad + height]
        inner[:] = _pack((EMPTY, 0, 0))
        mutable = {id(obj) for obj in sim._objs}
        for index, obj in enumerate(sim._cells):
            if obj is not None and id(obj) not in mutable:
                inner[index % width, index // width] = _pack(obj.encode())
        self._background = background.reshape(-1)
        # Per direction: the flat offsets of the window's cells from its corner, in the rotated
        # order [i * size + j] (minigrid rotates the slice left d + 1 times), and the rotated
        # place of each cell (u * size + v) of the unrotated window.
        corner = np.arange(size)[:, None] * self._padded_height + np.arange(size)[None, :]
        cell = np.arange(size * size).reshape(size, size)
        self._offsets, self._rotated = [], []
        for d in range(4):
            self._offsets.append(np.ascontiguousarray(np.rot90(corner, -(d + 1))).reshape(-1))
            place = np.empty(size * size, dtype=np.intp)
            place[np.rot90(cell, -(d + 1)).reshape(-1)] = np.arange(size * size)
            self._rotated.append(place.tolist())
        # per object slot: its type and colour, packed (they never change; the state is in the code)
        self._kind_color = [_pack(obj.encode()) & ~0xFF for obj in sim._objs]
        self._agent_cell = (size // 2) * size + size - 1
        self._all_visible = np.ones(size * size, dtype=bool)
        # every packed encoding met, sorted, and whether it lets the agent see behind it
        self._see_behind: dict[int, bool] = {}
        self._codes = np.zeros(0, np.int64)
        self._see = np.zeros(0, bool)
        self._signatures: dict[bytes, bytes] = {}  # window and carried object -> signature

    # -- the window ------------------------------------------------------------------------------

    def window(self) -> tuple[np.ndarray, int | None]:
        """The rotated window's packed encodings, flat in the order [i * size + j] (the agent at
        (size // 2, size - 1), looking towards j = 0; the cell under the agent as it is in the
        world), and the carried object's packed encoding (None when the hands are empty)."""
        sim, size, pad = self.sim, self.size, self._pad
        x, y, d = sim._x, sim._y, sim._d
        # minigrid's get_view_exts
        if d == 0:
            x0, y0 = x, y - size // 2
        elif d == 1:
            x0, y0 = x - size // 2, y
        elif d == 2:
            x0, y0 = x - size + 1, y - size // 2
        else:
            x0, y0 = x - size // 2, y - size + 1
        corner = (x0 + pad) * self._padded_height + (y0 + pad)
        window = self._background[corner + self._offsets[d]]
        carried = None
        width, place, kind_color = sim.width, self._rotated[d], self._kind_color
        for slot, code in enumerate(sim._codes):
            loc = code >> 8
            if loc >= 2:
                u, v = (loc - 2) % width - x0, (loc - 2) // width - y0
                if 0 <= u < size and 0 <= v < size:
                    window[place[u * size + v]] = kind_color[slot] | (code & 0xFF)
            elif loc == 1:
                carried = kind_color[slot] | (code & 0xFF)
        return window, carried

    def _learn(self, codes: np.ndarray) -> None:
        """Note whether each encoding not met before lets the agent see behind it."""
        for code in np.setdiff1d(codes, self._codes).tolist():
            obj = _object(code)
            self._see_behind[code] = obj is None or bool(obj.see_behind())
        known = sorted(self._see_behind)
        self._codes = np.array(known, np.int64)
        self._see = np.array([self._see_behind[c] for c in known], bool)

    def _visible(self, window: np.ndarray, carried: int | None) -> np.ndarray:
        """What `gen_obs_grid` gives, as packed encodings flat in the order [i * size + j]:
        occluded cells emptied (OCCLUDED), the agent's cell holding what it carries (or
        NOTHING)."""
        size = self.size
        codes = self._codes
        place = np.searchsorted(codes, window)
        if len(codes) == 0 or place.max() >= len(codes) or (codes[place] != window).any():
            self._learn(window)
            place = np.searchsorted(self._codes, window)
        if self.see_through_walls:
            vis = self._all_visible
        else:
            see = self._see[place]
            key = see.tobytes()
            vis = _VISIBILITY.get(key)
            if vis is None:
                vis = process_vis(see.reshape(size, size).tolist(), size).ravel()
                _VISIBILITY[key] = vis
        seen = np.where(vis, window, OCCLUDED)
        seen[self._agent_cell] = NOTHING if carried is None else carried
        return seen

    def signature(self) -> bytes:
        """Equal signatures give equal images, on any map, and different ones different images:
        what `gen_obs_grid` gives (the rotated window, occluded cells emptied, the carried
        object at the agent's cell) and whether walls occlude."""
        window, carried = self.window()
        # the same window seen again on this map (another state, the same surroundings)
        raw = window.tobytes() + (b"" if carried is None else carried.to_bytes(3, "big"))
        signature = self._signatures.get(raw)
        if signature is None:
            seen = self._visible(window, carried)
            signature = seen.tobytes() + (b"s" if self.see_through_walls else b"o")
            self._signatures[raw] = signature
        return signature

    # -- the image -------------------------------------------------------------------------------

    def image(self, tile_size: int = 8) -> np.ndarray:
        """The view as `MiniGridEnv.get_pov_render(tile_size)` draws it."""
        return image_of(self.signature(), tile_size)


def view_size(signature: bytes) -> int:
    """The view's side in cells."""
    return math.isqrt((len(signature) - 1) // 8)


def seen_of(signature: bytes) -> np.ndarray:
    """The packed encodings a signature holds, flat in the order [i * size + j]."""
    return np.frombuffer(signature, dtype=np.int64, count=(len(signature) - 1) // 8)


class TileAtlas:
    """Every tile drawn at one tile size, on any map, numbered in the order first met: 0 an
    occluded cell (emptied by process_vis, drawn without highlight), 1 the agent's cell with
    empty hands, then what minigrid's `Grid.render_tile` draws for each visible encoding
    (highlighted) and for the agent over each carried object. Tiles are floats in minigrid,
    which its `Grid.render` stores in a uint8 image; they are kept as that uint8.

    A view is then a (size, size) grid of tile numbers, a function of its signature alone, and
    its image the tiles that grid names. The numbering is shared by all maps of the process, so
    that a table over tile numbers (the cloned policy's first layer, carrt.bc.inference) holds
    on every map.
    """

    def __init__(self, tile_size: int):
        self.tile_size = tile_size
        self.tiles = [
            _draw(None, highlight=False, tile_size=tile_size),
            _draw(None, agent_dir=3, highlight=True, tile_size=tile_size),
        ]
        self._codes = np.array([OCCLUDED], np.int64)  # sorted encodings with a tile ...
        self._ids = np.array([0], np.intp)  # ... and their tiles
        self._agent: dict[int, int] = {NOTHING: 1}  # the carried object's encoding -> tile
        self._stack: np.ndarray | None = None

    def _add(self, tile: np.ndarray) -> int:
        self.tiles.append(tile)
        self._stack = None
        return len(self.tiles) - 1

    def _learn(self, codes: np.ndarray) -> None:
        learned = dict(zip(self._codes.tolist(), self._ids.tolist(), strict=True))
        for code in np.setdiff1d(codes, self._codes).tolist():
            learned[code] = self._add(
                _draw(_object(code), highlight=True, tile_size=self.tile_size)
            )
        order = sorted(learned)
        self._codes = np.array(order, np.int64)
        self._ids = np.array([learned[c] for c in order], np.intp)

    def ids(self, signature: bytes) -> np.ndarray:
        """The view's tile numbers, (size, size) in the image's order [row j, column i]."""
        seen = seen_of(signature).copy()
        size = view_size(signature)
        agent_cell = (size // 2) * size + size - 1
        carried = int(seen[agent_cell])
        seen[agent_cell] = OCCLUDED  # its tile is the agent's, below
        codes = self._codes
        place = np.searchsorted(codes, seen)
        if place.max() >= len(codes) or (codes[place] != seen).any():
            self._learn(seen)
            codes = self._codes
            place = np.searchsorted(codes, seen)
        ids = self._ids[place]
        # the agent's cell shows what it carries (gen_obs_grid), under the agent, facing up
        agent = self._agent.get(carried)
        if agent is None:
            drawn = _draw(_object(carried), agent_dir=3, highlight=True, tile_size=self.tile_size)
            agent = self._agent[carried] = self._add(drawn)
        ids[agent_cell] = agent
        return ids.reshape(size, size).T

    def stack(self) -> np.ndarray:
        """All tiles, (n, tile, tile, 3) uint8, indexed by tile number."""
        if self._stack is None or len(self._stack) != len(self.tiles):
            self._stack = np.stack(self.tiles)
        return self._stack

    def image(self, signature: bytes) -> np.ndarray:
        ids = self.ids(signature)
        size, tile = len(ids), self.tile_size
        tiles = self.stack()[ids]  # [j, i, row, col]
        # -> image[j * tile + row, i * tile + col]
        return tiles.transpose(0, 2, 1, 3, 4).reshape(size * tile, size * tile, 3)


_ATLASES: dict[int, TileAtlas] = {}


def atlas(tile_size: int = 8) -> TileAtlas:
    """The process's atlas at this tile size."""
    found = _ATLASES.get(tile_size)
    if found is None:
        found = _ATLASES[tile_size] = TileAtlas(tile_size)
    return found


def image_of(signature: bytes, tile_size: int = 8) -> np.ndarray:
    """The image of the view a signature stands for, as `get_pov_render(tile_size)` draws it."""
    return atlas(tile_size).image(signature)


def _draw(obj, **kwargs) -> np.ndarray:
    return np.asarray(Grid.render_tile(obj, **kwargs)).astype(np.uint8)


_OBJECTS: dict[int, WorldObj | None] = {}


def _object(packed: int) -> WorldObj | None:
    """The object a packed encoding stands for (None for an empty cell)."""
    if packed not in _OBJECTS:
        kind, color, state = packed >> 16, (packed >> 8) & 0xFF, packed & 0xFF
        _OBJECTS[packed] = None if kind == EMPTY else WorldObj.decode(kind, color, state)
    return _OBJECTS[packed]
