"""The agent's first-person view, computed from the Simulator's state instead of minigrid's grids.

minigrid builds a view by slicing its grid into a new `Grid`, rotating that grid object by
object, walking it for occlusion and rendering it tile by tile (`MiniGridEnv.gen_obs_grid`,
`Grid.render`), hundreds of microseconds a view. CA-RRT needs the window for every new state it
meets and the image for every view new to its policy, so this module does the same with a few
numpy operations over what the Simulator already knows (`make bench`, section views, times it):

- every cell of a view shows one tile: an object's, highlighted because it is visible; an
  occluded cell's; or the agent over what it carries. Each such kind of tile gets a number, the
  same for every map and tile size of the process (`cell_kind`, `agent_kind`). An object's
  kind is told by its full encoding (`carrt.objects.encode_full`), which holds whatever
  changes its look (a MultiLockDoor's remaining locks), where minigrid's encoding does not;
- the map's static objects never change: their kinds are laid once into an array padded with
  wall (minigrid reads outside the grid as wall), and the mutable objects are laid over it from
  the state's codes;
- the window is cut out of that array and rotated as minigrid rotates it, so that equal
  first-person windows on any map give equal signatures;
- occlusion is minigrid's `Grid.process_vis`, run on rows of bits over the window's
  see-behind pattern (`visible_rows`) and cached by that pattern, for every map of the process;
- the signature is the view's grid of tile kinds, and the image a function of it alone: the
  tiles it names, drawn once per kind by minigrid's own `Grid.render_tile` (`TileAtlas`,
  through `draw_tile`, without minigrid's cache keyed by minigrid's encoding), so
  that it is the same image, pixel for pixel (tests/test_view.py checks it against
  `get_pov_render`). A network that reads tiles (carrt.bc.inference) takes the kinds and never
  needs the image.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
from minigrid.core.grid import Grid
from minigrid.core.world_object import Wall, WorldObj

from carrt.objects import BoundedGrid, decode_full, draw_tile, encode_full
from carrt.state import LOC_CARRIED, LOC_GRID, STATE_BITS, STATE_MASK, State


@runtime_checkable
class MapSource(Protocol):
    """What a view reads of the map it shows: the view's side of the contract, so that the view
    depends on no simulator. `carrt.sim.Simulator` is one (it builds its view from itself); the
    names mean what its read-only views of the same names mean."""

    env: Any  # the MiniGridEnv: its `agent_view_size` and `see_through_walls`
    width: int
    height: int

    @property
    def cells(self) -> Sequence[WorldObj | None]:
        """The grid's cells, row by row (index y * width + x)."""
        ...

    @property
    def objects(self) -> Sequence[WorldObj]:
        """The mutable objects, by slot."""
        ...

    def slot(self, obj: WorldObj) -> int | None:
        """An object's slot in the state's codes; None for a static object."""
        ...

    def snapshot(self) -> State:
        """The current state."""
        ...


EMPTY = 1  # minigrid's OBJECT_TO_IDX["empty"]: a cell without an object encodes as (1, 0, 0)
KIND_DTYPE = np.int16  # a signature holds one tile kind per cell, in this type


_UNSET = object()  # a table entry not made yet


def _pack(encoding) -> int:
    kind, color, state = (int(v) for v in encoding)
    return kind << 16 | color << 8 | state


# -- tile kinds: what one cell of a view shows ---------------------------------------------------

# kind -> what it draws: ("occluded", 0), ("cell", a visible object's packed encoding) or
# ("agent", the carried object's packed encoding, -1 for empty hands)
_KINDS: list[tuple[str, int]] = [("occluded", 0)]
_KIND_OF: dict[tuple[str, int], int] = {("occluded", 0): 0}
OCCLUDED_KIND = 0


def _kind(what: tuple[str, int]) -> int:
    kind = _KIND_OF.get(what)
    if kind is None:
        kind = _KIND_OF[what] = len(_KINDS)
        _KINDS.append(what)
    return kind


def cell_kind(packed: int) -> int:
    """The kind of a visible cell holding the object of this packed encoding."""
    return _kind(("cell", packed))


def agent_kind(carried: int | None) -> int:
    """The kind of the agent's cell: the agent, facing up, over what it carries."""
    return _kind(("agent", -1 if carried is None else carried))


# a window's see-behind pattern (as bytes) -> the cells it hides: the same pattern hides the same
# cells on every map, so the process keeps one table
_HIDDEN: dict[bytes, np.ndarray] = {}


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


def visible_rows(see: list[int], size: int) -> list[int]:
    """`process_vis` on rows of bits, a few integer operations a row instead of a Python step a
    cell: see[j] has bit i set where cell (i, j) lets the agent see behind it, and the result
    has it set where the cell is visible.

    minigrid's two loops over a row spread visibility right, then left, from each visible cell
    one sees behind to its neighbour, and mark that cell and its neighbour in the row above. A
    pass is the closure of one shift of the row's bits, reached in as many shifts as the longest
    run it crosses."""
    full = (1 << size) - 1
    rightward, leftward = full >> 1, full & ~1  # cells with a neighbour on that side
    mask = [0] * size
    mask[size - 1] = 1 << (size // 2)  # the agent
    for j in range(size - 1, -1, -1):
        m, s_right, s_left = mask[j], see[j] & rightward, see[j] & leftward
        t = m & s_right
        while m | (t << 1) != m:
            m |= t << 1
            t = m & s_right
        up = t | (t << 1)
        t = m & s_left
        while m | (t >> 1) != m:
            m |= t >> 1
            t = m & s_left
        up |= t | (t >> 1)
        mask[j] = m
        if j:
            mask[j - 1] |= up
    return mask


class FirstPersonView:
    """Signatures and images of the current view of a `MapSource` (a Simulator's).

    Built from a Simulator right after its scan of the env (the static part of the map is read
    then); `Simulator.first_person_view` and `Simulator.view_signature` build one on first use.
    Views are laid out in the image's order: flat index j * size + i for the cell in row j
    (from the far end, j = 0, to the agent's row, size - 1) and column i.
    """

    def __init__(self, sim: MapSource):
        env = sim.env
        self.sim = sim
        self.size = size = int(env.agent_view_size)
        self.see_through_walls = bool(env.see_through_walls)
        pad = size - 1
        width, height = sim.width, sim.height
        self._pad, self._padded_height = pad, height + 2 * pad
        self._width = width
        # per cell [x + pad, y + pad], flattened: row 0 the kind it shows when visible, row 1
        # whether the agent sees behind it (walls, and outside the grid, not)
        background = np.zeros((2, width + 2 * pad, height + 2 * pad), KIND_DTYPE)
        background[0] = cell_kind(_pack(Wall().encode()))
        background[0, pad : pad + width, pad : pad + height] = cell_kind(_pack((EMPTY, 0, 0)))
        background[1, pad : pad + width, pad : pad + height] = 1
        for index, obj in enumerate(sim.cells):
            if obj is not None and sim.slot(obj) is None:  # static: never changes
                cell = (index % width + pad, index // width + pad)
                background[(0, *cell)] = cell_kind(_pack(encode_full(obj)))
                background[(1, *cell)] = bool(obj.see_behind())
        self._background = background.reshape(2, -1)
        # Per direction: the flat offsets of the window's cells from its corner, in the image's
        # order (minigrid rotates the slice left d + 1 times, then indexes it [i, j]), and the
        # place in that order of each cell (u * size + v) of the unrotated window.
        corner = np.arange(size)[:, None] * self._padded_height + np.arange(size)[None, :]
        cell = np.arange(size * size).reshape(size, size)
        self._offsets, self._rotated = [], []
        for d in range(4):
            self._offsets.append(np.ascontiguousarray(np.rot90(corner, -(d + 1)).T).reshape(-1))
            place = np.empty(size * size, dtype=np.intp)
            place[np.rot90(cell, -(d + 1)).T.reshape(-1)] = np.arange(size * size)
            self._rotated.append(place.tolist())
        # per object slot: its type and colour, packed (they never change; the state is in the code)
        self._kind_color = [_pack(encode_full(obj)) & ~0xFF for obj in sim.objects]
        self._agent_cell = (size - 1) * size + size // 2
        self._bits = 1 << np.arange(size, dtype=np.int64)  # a row's cells -> its bits
        # a mutable object's packed encoding -> its kind and whether the agent sees behind it
        self._objects: dict[int, tuple[int, int]] = {}
        self._signatures: dict[tuple, bytes] = {}  # what decides the window -> signature
        # per direction, the window's top-left cell less the agent's (`_corner`)
        self._corner_offsets = [self._corner(0, 0, d) for d in range(4)]
        # the state's codes -> its objects on the grid, (x, y, packed encoding) each, and the
        # carried one's packed encoding (None for empty hands): what `_in_sight` reads of them
        self._placed: dict[tuple[int, ...], tuple[list[tuple[int, int, int]], int | None]] = {}
        # Objects that cannot be picked up (doors) never move: minigrid moves an object only by
        # pickup and drop. Which of them a window holds is a function of the pose alone, so
        # `signature` keys a view by the pose, the codes of those objects and every movable
        # object's code, without walking every object. An object in a box counts as movable
        # (it appears where the box was), as does any not on the grid when the view is made.
        inside = {id(obj.contains) for obj in sim.objects if obj.contains is not None}
        self._movable = [
            slot
            for slot, (obj, code) in enumerate(zip(sim.objects, sim.snapshot()[3], strict=True))
            if obj.can_pickup() or id(obj) in inside or code >> STATE_BITS < LOC_GRID
        ]
        self._fixed = [slot for slot in range(len(sim.objects)) if slot not in self._movable]
        # per pose ((y * width + x) * 4 + d): the fixed objects' slots in its window, as a
        # getter of their codes (None: no fixed object in sight); made on first use
        self._fixed_in_sight: list = [_UNSET] * (width * height * 4)
        self._by_pose: dict[tuple, bytes] = {}  # the pose's key (`signature`) -> signature

    # -- the window ------------------------------------------------------------------------------

    def _corner(self, x: int, y: int, d: int) -> tuple[int, int]:
        """The window's top-left cell in the world (minigrid's `get_view_exts`)."""
        size = self.size
        if d == 0:
            return x, y - size // 2
        if d == 1:
            return x - size // 2, y
        if d == 2:
            return x - size + 1, y - size // 2
        return x - size // 2, y - size + 1

    def _place(self, codes: tuple[int, ...]) -> tuple[list[tuple[int, int, int]], int | None]:
        """The objects on the grid, (x, y, packed encoding) each, and the carried object's
        packed encoding (None when the hands are empty), of the state's codes."""
        width, kind_color = self.sim.width, self._kind_color
        placed, carried = [], None
        for slot, code in enumerate(codes):
            loc = code >> STATE_BITS
            if loc >= LOC_GRID:
                x, y = (loc - LOC_GRID) % width, (loc - LOC_GRID) // width
                placed.append((x, y, kind_color[slot] | (code & STATE_MASK)))
            elif loc == LOC_CARRIED:
                carried = kind_color[slot] | (code & STATE_MASK)
        return placed, carried

    def _in_sight(
        self, x0: int, y0: int, d: int, codes: tuple[int, ...]
    ) -> tuple[list[tuple[int, int]], int | None]:
        """The mutable objects (of these codes) in the window whose top-left cell is (x0, y0),
        facing d: each one's place in the image's order and packed encoding; and the carried
        object's packed encoding (None when the hands are empty)."""
        found = self._placed.get(codes)
        if found is None:
            found = self._placed[codes] = self._place(codes)
        placed, carried = found
        size, place = self.size, self._rotated[d]
        seen = []
        for x, y, packed in placed:
            u, v = x - x0, y - y0
            if 0 <= u < size and 0 <= v < size:
                seen.append((place[u * size + v], packed))
        return seen, carried

    def window(self, x0: int, y0: int, d: int, objects: list[tuple[int, int]]) -> np.ndarray:
        """The rotated window in the image's order (the cell under the agent as it is in the
        world), the `_in_sight` objects laid over it: row 0 the kinds the cells show when
        visible, row 1 whether the agent sees behind them."""
        pad = self._pad
        corner = (x0 + pad) * self._padded_height + (y0 + pad)
        window = self._background.take(corner + self._offsets[d], axis=1)
        for cell, packed in objects:
            window[0, cell], window[1, cell] = self._object_cell(packed)
        return window

    def _object_cell(self, packed: int) -> tuple[int, int]:
        found = self._objects.get(packed)
        if found is None:
            obj = _object(packed)
            see = int(obj is None or bool(obj.see_behind()))
            found = self._objects[packed] = (cell_kind(packed), see)
        return found

    def _visible(self, window: np.ndarray, carried: int | None) -> np.ndarray:
        """What `gen_obs_grid` shows, as tile kinds in the image's order: occluded cells
        emptied (OCCLUDED_KIND), the agent's cell the agent over what it carries."""
        seen = window[0]
        if not self.see_through_walls:
            key = window[1].tobytes()
            hidden = _HIDDEN.get(key)
            if hidden is None:
                size, bits = self.size, self._bits
                rows = visible_rows((window[1].reshape(size, size) @ bits).tolist(), size)
                visible = (np.array(rows)[:, None] >> np.arange(size)) & 1  # [j, i]
                hidden = _HIDDEN[key] = np.flatnonzero(visible.ravel() == 0)
            seen[hidden] = OCCLUDED_KIND
        seen[self._agent_cell] = agent_kind(carried)
        return seen

    def signature(self, state: State | None = None) -> bytes:
        """The view's tile kinds in the image's order, as bytes: equal signatures give equal
        images, on any map, and different ones different images (what `gen_obs_grid` gives:
        the rotated window, occluded cells emptied, the carried object at the agent's cell).

        Of the Simulator's current state, or of `state`, a state of this map, wherever the
        Simulator stands: a view is a function of the state and the map's static part alone."""
        return self.signer()(self.sim.snapshot() if state is None else state)

    def signer(self):
        """`signature` of a given state, as a plain function with the view's tables bound in:
        what a cloned prior asks at every new node, without reading an attribute. The caller
        keeps it (for a run), the view does not, so that no cycle holds the two.

        A view is keyed by the pose, the codes of the fixed objects its window can hold
        (`_fixed_getter`) and the movable objects' codes: a few operations a state. A key new to
        the map finds its signature by what is in its window (`_signature_of`)."""
        width, fixed_in_sight, movable, by_pose = (
            self._width,
            self._fixed_in_sight,
            self._movable,
            self._by_pose,
        )
        fixed_getter, signature_of = self._fixed_getter, self._signature_of

        def signature(state: State) -> bytes:
            x, y, d, codes = state
            pose = (y * width + x) * 4 + d
            getter = fixed_in_sight[pose]
            if getter is _UNSET:
                getter = fixed_getter(x, y, d)
            key: tuple = (pose, None if getter is None else getter(codes))
            if movable:
                key = (*key, *[codes[slot] for slot in movable])
            found = by_pose.get(key)
            if found is None:
                found = by_pose[key] = signature_of(x, y, d, codes)
            return found

        return signature

    def _fixed_getter(self, x: int, y: int, d: int):
        """The getter of the codes of the fixed objects in the window of pose (x, y, d)."""
        dx, dy = self._corner_offsets[d]
        x0, y0, size, width = x + dx, y + dy, self.size, self._width
        start = self.sim.snapshot()[3]  # fixed objects never move: any state says where
        slots = []
        for slot in self._fixed:
            index = (start[slot] >> STATE_BITS) - LOC_GRID
            if 0 <= index % width - x0 < size and 0 <= index // width - y0 < size:
                slots.append(slot)
        getter = operator.itemgetter(*slots) if slots else None
        self._fixed_in_sight[(y * width + x) * 4 + d] = getter
        return getter

    def _signature_of(self, x: int, y: int, d: int, codes: tuple[int, ...]) -> bytes:
        """`signature` of the state (x, y, d, codes), by what decides its window."""
        # What decides the window on this map: where the agent stands and faces, and which
        # objects are in the window or in its hands, each where it is and in what state.
        # Another state with the same surroundings finds its signature by that key, in a few
        # Python operations instead of cutting the window out again.
        dx, dy = self._corner_offsets[d]
        x0, y0 = x + dx, y + dy
        objects, carried = self._in_sight(x0, y0, d, codes)
        key = (x, y, d, carried, *objects)
        signature = self._signatures.get(key)
        if signature is None:
            window = self.window(x0, y0, d, objects)
            signature = self._visible(window, carried).tobytes()
            self._signatures[key] = signature
        return signature

    # -- the image -------------------------------------------------------------------------------

    def image(self, tile_size: int = 8) -> np.ndarray:
        """The view as `MiniGridEnv.get_pov_render(tile_size)` draws it."""
        return image_of(self.signature(), tile_size)


_KIND_BYTES = np.dtype(KIND_DTYPE).itemsize


def view_size(signature: bytes) -> int:
    """The view's side in cells."""
    return math.isqrt(len(signature) // _KIND_BYTES)


def kinds_of(signature: bytes) -> np.ndarray:
    """A signature's tile kinds, (size, size) in the image's order [row j, column i]."""
    size = view_size(signature)
    return np.frombuffer(signature, dtype=KIND_DTYPE).reshape(size, size)


class TileAtlas:
    """Every kind of tile (`_KINDS`) drawn at one tile size, by minigrid's `Grid.render_tile`
    (`draw_tile`):
    an occluded cell as emptied by process_vis (no highlight), a visible object highlighted, the
    agent facing up over what it carries. Tiles are floats in minigrid, which its `Grid.render`
    stores in a uint8 image; they are kept as that uint8. Drawn when first needed, once per
    process.
    """

    def __init__(self, tile_size: int):
        self.tile_size = tile_size
        self._tiles: list[np.ndarray] = []
        self._stack: np.ndarray | None = None

    def _draw(self, what: tuple[str, int]) -> np.ndarray:
        kind, code = what
        if kind == "occluded":
            obj, extra = None, {"highlight": False}
        elif kind == "cell":
            obj, extra = _object(code), {"highlight": True}
        else:
            obj = None if code == -1 else _object(code)
            extra = {"agent_dir": 3, "highlight": True}
        drawn = draw_tile(obj, tile_size=self.tile_size, **extra)
        return np.asarray(drawn).astype(np.uint8)

    @property
    def tiles(self) -> list[np.ndarray]:
        """The tiles of every kind known to the process, indexed by kind."""
        while len(self._tiles) < len(_KINDS):
            self._tiles.append(self._draw(_KINDS[len(self._tiles)]))
        return self._tiles

    def stack(self) -> np.ndarray:
        """All tiles, (n, tile, tile, 3) uint8, indexed by kind."""
        tiles = self.tiles
        if self._stack is None or len(self._stack) != len(tiles):
            self._stack = np.stack(tiles)
        return self._stack

    def image(self, signature: bytes) -> np.ndarray:
        kinds = kinds_of(signature)
        size, tile = len(kinds), self.tile_size
        tiles = self.stack()[kinds]  # [j, i, row, col]
        # -> image[j * tile + row, i * tile + col]
        return tiles.transpose(0, 2, 1, 3, 4).reshape(size * tile, size * tile, 3)


_ATLASES: dict[int, TileAtlas] = {}


def forget(tiles: bool = False) -> None:
    """Empty the process's tables of occlusion patterns, and with `tiles` its drawn tiles (and
    minigrid's own cache of them), as in a new process (the benchmark's cold runs)."""
    _HIDDEN.clear()
    if tiles:
        _ATLASES.clear()
        Grid.tile_cache.clear()
        BoundedGrid.tile_cache.clear()


def known_patterns() -> dict[bytes, np.ndarray]:
    """The process's occlusion patterns met so far, for `recall_patterns`."""
    return dict(_HIDDEN)


def recall_patterns(known: dict[bytes, np.ndarray]) -> None:
    """Know exactly the occlusion patterns `known` holds (the benchmark's repeated rounds)."""
    _HIDDEN.clear()
    _HIDDEN.update(known)


def atlas(tile_size: int = 8) -> TileAtlas:
    """The process's atlas at this tile size."""
    found = _ATLASES.get(tile_size)
    if found is None:
        found = _ATLASES[tile_size] = TileAtlas(tile_size)
    return found


def image_of(signature: bytes, tile_size: int = 8) -> np.ndarray:
    """The image of the view a signature stands for, as `get_pov_render(tile_size)` draws it."""
    return atlas(tile_size).image(signature)


_OBJECTS: dict[int, WorldObj | None] = {}


def _object(packed: int) -> WorldObj | None:
    """The object a packed full encoding stands for (None for an empty cell)."""
    if packed not in _OBJECTS:
        kind, color, state = packed >> 16, (packed >> 8) & 0xFF, packed & 0xFF
        _OBJECTS[packed] = None if kind == EMPTY else decode_full(kind, color, state)
    return _OBJECTS[packed]
