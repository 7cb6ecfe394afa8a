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
  cached by that pattern;
- the image is gathered from an atlas of tiles that minigrid's own `Grid.render_tile` drew, so
  that it is the same image, pixel for pixel (tests/test_view.py checks it against
  `get_pov_render`).
"""

from __future__ import annotations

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
        self._vis: dict[bytes, np.ndarray] = {}  # see-behind pattern -> visibility
        self._signatures: dict[bytes, bytes] = {}  # window and carried object -> signature
        self._objects: dict[int, WorldObj | None] = {}
        self._atlases: dict[int, dict] = {}  # per tile size: the tiles drawn
        self._tiles_of: dict[int, tuple[np.ndarray, np.ndarray]] = {}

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

    def _object(self, packed: int) -> WorldObj | None:
        if packed not in self._objects:
            kind, color, state = packed >> 16, (packed >> 8) & 0xFF, packed & 0xFF
            self._objects[packed] = None if kind == EMPTY else WorldObj.decode(kind, color, state)
        return self._objects[packed]

    def _learn(self, codes: np.ndarray) -> None:
        """Note whether each encoding not met before lets the agent see behind it."""
        for code in np.setdiff1d(codes, self._codes).tolist():
            obj = self._object(code)
            self._see_behind[code] = obj is None or bool(obj.see_behind())
        known = sorted(self._see_behind)
        self._codes = np.array(known, np.int64)
        self._see = np.array([self._see_behind[c] for c in known], bool)
        self._tiles_of = {}  # the atlases' indexes follow the sorted codes: rebuilt on use

    def _visible(self, window: np.ndarray, carried: int | None):
        """What `gen_obs_grid` gives, as packed encodings flat in the order [i * size + j]:
        occluded cells emptied (OCCLUDED), the agent's cell holding what it carries (or
        NOTHING); with where each window cell's encoding sits in the sorted known codes, and
        the visibility mask."""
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
            vis = self._vis.get(key)
            if vis is None:
                vis = self._vis[key] = process_vis(see.reshape(size, size).tolist(), size).ravel()
        seen = np.where(vis, window, OCCLUDED)
        seen[self._agent_cell] = NOTHING if carried is None else carried
        return seen, place, vis

    def signature(self) -> bytes:
        """Equal signatures give equal images, on any map, and different ones different images:
        what `gen_obs_grid` gives (the rotated window, occluded cells emptied, the carried
        object at the agent's cell) and whether walls occlude."""
        window, carried = self.window()
        # the same window seen again on this map (another state, the same surroundings)
        raw = window.tobytes() + (b"" if carried is None else carried.to_bytes(3, "big"))
        signature = self._signatures.get(raw)
        if signature is None:
            seen, _, _ = self._visible(window, carried)
            signature = seen.tobytes() + (b"s" if self.see_through_walls else b"o")
            self._signatures[raw] = signature
        return signature

    # -- the image -------------------------------------------------------------------------------

    def _atlas(self, tile_size: int) -> dict:
        """The tiles drawn at this size: 0 an occluded cell (emptied by process_vis, drawn
        without highlight), 1 the agent's cell with empty hands, then what minigrid's
        `Grid.render_tile` draws (floats, which its `Grid.render` stores in a uint8 image)."""
        atlas = self._atlases.get(tile_size)
        if atlas is None:
            fixed = [
                Grid.render_tile(None, highlight=False, tile_size=tile_size),
                Grid.render_tile(None, agent_dir=3, highlight=True, tile_size=tile_size),
            ]
            atlas = self._atlases[tile_size] = {
                "tiles": [np.asarray(t).astype(np.uint8) for t in fixed],
                "tile": {},  # packed encoding -> its tile, highlighted
                "agent": {},  # the carried object's packed encoding -> the agent's tile
            }
        return atlas

    def _tile_index(self, tile_size: int) -> tuple[np.ndarray, np.ndarray]:
        """Per known code (in sorted order) the index of its highlighted tile, and the tiles
        stacked."""
        cached = self._tiles_of.get(tile_size)
        if cached is not None:
            return cached
        atlas = self._atlas(tile_size)
        for code in self._codes.tolist():
            if code not in atlas["tile"]:
                drawn = Grid.render_tile(self._object(code), highlight=True, tile_size=tile_size)
                atlas["tile"][code] = len(atlas["tiles"])
                atlas["tiles"].append(np.asarray(drawn).astype(np.uint8))
        index = np.array([atlas["tile"][c] for c in self._codes.tolist()], np.intp)
        cached = self._tiles_of[tile_size] = (index, np.stack(atlas["tiles"]))
        return cached

    def _agent_tile(self, carried: int | None, tile_size: int) -> int:
        if carried is None:
            return 1
        atlas = self._atlas(tile_size)
        tile = atlas["agent"].get(carried)
        if tile is None:
            drawn = Grid.render_tile(
                self._object(carried), agent_dir=3, highlight=True, tile_size=tile_size
            )
            tile = atlas["agent"][carried] = len(atlas["tiles"])
            atlas["tiles"].append(np.asarray(drawn).astype(np.uint8))
            self._tiles_of.pop(tile_size, None)
        return tile

    def image(self, tile_size: int = 8) -> np.ndarray:
        """The view as `MiniGridEnv.get_pov_render(tile_size)` draws it."""
        window, carried = self.window()
        _, place, vis = self._visible(window, carried)
        size = self.size
        # the agent's cell shows what it carries (gen_obs_grid), under the agent, facing up
        agent = self._agent_tile(carried, tile_size)
        tile_of, stack = self._tile_index(tile_size)
        index = np.where(vis, tile_of[place], 0)
        index[self._agent_cell] = agent
        tiles = stack[index.reshape(size, size)]  # [i, j, row, col]
        # -> image[j * tile + row, i * tile + col]
        return tiles.transpose(1, 2, 0, 3, 4).reshape(size * tile_size, size * tile_size, 3)
