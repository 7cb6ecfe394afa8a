"""Cells: what an Atari game's coverage counts, Go-Explore's "what counts as new" (the `cell=`
config group, carrt/games/conf/cell/).

Go-Explore (Ecoffet et al., "First return, then explore", 2021; code: uber-research/go-explore)
keeps the cell representation apart from the search: a function of the state it is given. Three
kinds here, each a function of the RAM and the frame reached by a step:

- `montezuma`: Go-Explore's domain-knowledge cell for Montezuma's Revenge, (level, room, keys,
  x bin, y bin). Go-Explore's keys are the inventory byte masked to the keys' bits
  (robustified/goexplore_py/montezuma_env.py, `KEY_BITS = 0x8 | 0x4 | 0x2`, line 79, and
  `score = self.ram[65]` / `score &= KEY_BITS`, lines 172-175: its `objects_from_ram` path;
  we read RAM, not pixels). Its grid is 16 x 16 on the frame with x doubled (`--resolution 16`,
  `--x_repeat 2`, robustified/goexplore_py/main.py lines 599-601): 8 pixels of x by 16 of y.
  The player's x and y bytes count in pixels (measured: they follow the player's face pixels
  one for one), so the bins are 8 and 16 RAM units. The level and the player's x, y bytes are
  not in Go-Explore's code, which finds the player from pixels: their addresses are AtariARI's
  (mila-iqia/atari-representation-learning, atariari/benchmark/ram_annotations.py:
  montezumarevenge room_number=3, player_x=42, player_y=43, level=57, num_lives=58); the room
  address 3 is Go-Explore's own too (policy_based/goexplore_py/montezuma_env.py, `ROOM_INDEX =
  3`, line 51).
- `room`: the same grid with the room byte, for a game that has one (Venture, Private Eye),
  (room, x bin, y bin); a game without one refuses it.
- `downscaled`: Go-Explore's domain-agnostic cell, for any game: the frame in grey, downscaled
  to 11 x 8 by area averaging and brought to 8 intensity levels (robustified/goexplore_py/
  main.py `--resize_x 11 --resize_y 8 --max_pix_value 8`, lines 609-611, and utils.py
  `imdownscale`, lines 67-72: `cv2.resize(..., INTER_AREA)`, then `(resized / 255) * 8` cast to
  uint8). The grey is ITU-R 601's luma (OpenCV's RGB2GRAY and Pillow's "L" alike); Pillow's box
  filter is the area average OpenCV's INTER_AREA takes when it shrinks.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass
from operator import itemgetter
from typing import Any

import numpy as np

KINDS = ("montezuma", "room", "downscaled")
# Go-Explore's key bits of Montezuma's inventory byte (robustified montezuma_env.py line 79)
KEY_BITS = 0x8 | 0x4 | 0x2


@dataclass(frozen=True)
class CellSpec:
    """A cell kind and its parameters (a `cell=` config)."""

    name: str
    kind: str
    x_bin: int = 8
    y_bin: int = 16
    width: int = 11
    height: int = 8
    levels: int = 8

    @classmethod
    def from_config(cls, cfg: dict[str, Any]) -> CellSpec:
        kind = cfg.get("kind")
        if kind not in KINDS:
            raise ValueError(f"cell.kind={kind!r} is not valid: choose {', '.join(KINDS)}")
        return cls(**{k: cfg[k] for k in cls.__dataclass_fields__ if k in cfg})

    @property
    def needs_frame(self) -> bool:
        return self.kind == "downscaled"


def downscale(rgb: np.ndarray, width: int, height: int, levels: int) -> bytes:
    """The frame's domain-agnostic cell: grey, area-averaged to width x height, `levels` levels."""
    from PIL import Image

    grey = Image.fromarray(rgb).convert("L").resize((width, height), Image.Resampling.BOX)
    small = np.asarray(grey, dtype=np.float64)
    return ((small / 255.0) * levels).astype(np.uint8).tobytes()


def cell_function(spec: CellSpec, game: Any) -> Callable[[bytes | np.ndarray, Any], Hashable]:
    """cell(ram, ale) for `game` (a `carrt.games.atari.GameSpec`; ram: the RAM's bytes, or the
    array `getRAM` gives); a ValueError naming the kinds
    the game can give when it cannot give this one."""
    x, y = game.x, game.y
    if spec.kind == "montezuma":
        if game.inventory is None or game.level is None or game.room is None:
            raise ValueError(
                f"cell={spec.name} (Go-Explore's Montezuma cell) is not valid on {game.name}: it "
                f"reads Montezuma's level, room and inventory bytes; {game.name} can give "
                f"{', '.join(game.cell_kinds)}"
            )
        level, room, inventory = game.level, game.room, game.inventory
        xb, yb = spec.x_bin, spec.y_bin

        def montezuma(ram: bytes | np.ndarray, ale: Any) -> Hashable:
            return (
                int(ram[level]),
                int(ram[room]),
                int(ram[inventory]) & KEY_BITS,
                int(ram[x]) // xb,
                int(ram[y]) // yb,
            )

        return montezuma
    if spec.kind == "room":
        if game.room is None or x is None:
            raise ValueError(
                f"cell={spec.name} (room, x and y bins) is not valid on {game.name}: it has no "
                f"room byte carrt knows; {game.name} can give {', '.join(game.cell_kinds)}"
            )
        room, xb, yb = game.room, spec.x_bin, spec.y_bin

        def room_cell(ram: bytes | np.ndarray, ale: Any) -> Hashable:
            return (int(ram[room]), int(ram[x]) // xb, int(ram[y]) // yb)

        return room_cell
    width, height, levels = spec.width, spec.height, spec.levels

    def downscaled(ram: bytes | np.ndarray, ale: Any) -> Hashable:
        return downscale(ale.getScreenRGB(), width, height, levels)

    return downscaled


class CellParts:
    """What Go-Explore's selector reads of a domain-knowledge cell, as the reference's reads a
    cell's fields (`MontezumaPosLevel`: level, score, room, x, y; randselectors.py): its level,
    the objects it holds (the reference's `convert_score`: how many keys), the place it stands
    on (the cell without its objects: what the score term compares across), its x and y bins,
    and its neighbour one bin away (`get_neighbor`, randselectors.py lines 168-195).

    `index` gives the positions of level, room, objects, x and y in the cell tuple (None where
    the cell has none); `layout` each room's (column, row) in the game's map of rooms (Montezuma's
    pyramid), None where rooms have no known neighbours; `y_up`: the y byte counts upwards.
    """

    def __init__(
        self,
        index: tuple[int | None, int | None, int | None, int, int],
        layout: dict[int, tuple[int, int]] | None = None,
        y_up: bool = False,
    ):
        self._level, self._room, self._objects, self._x, self._y = index
        self._layout = layout or {}
        self._at = {xy: room for room, xy in self._layout.items()}
        self._y_up = y_up
        kept = [i for i in index if i is not None and i != self._objects]
        self._place = itemgetter(*kept)

    def level(self, cell: tuple) -> int:
        return 0 if self._level is None else int(cell[self._level])

    def objects(self, cell: tuple) -> int:
        """The number of objects the cell holds (the keys' bits set)."""
        return 0 if self._objects is None else bin(cell[self._objects]).count("1")

    def place(self, cell: tuple) -> Hashable:
        return self._place(cell)

    @property
    def y_up(self) -> bool:
        """Whether a bin up is a greater y (the game's y byte counts upwards)."""
        return self._y_up

    def xy(self, cell: tuple) -> tuple[int, int]:
        return cell[self._x], cell[self._y]

    def neighbour(
        self, cell: tuple, dx: int, dy: int, xs: tuple[int, int], ys: tuple[int, int]
    ) -> Hashable | None:
        """The cell one bin away along (dx, dy) with the same level and objects, or None when it
        lies off the map (the reference counts such a neighbour as missing, for good). Past the
        archive's range of bins (`xs`, `ys`: the least and greatest x and y bins of its cells),
        it is the first bin of the next room of the layout, as the reference's is; a game
        without a layout has no next room."""
        x, y = cell[self._x] + dx, cell[self._y] + dy
        room = None if self._room is None else cell[self._room]
        if xs[0] <= x <= xs[1] and ys[0] <= y <= ys[1]:
            return cell[: self._x] + (x,) + cell[self._x + 1 : self._y] + (y,) + cell[self._y + 1 :]
        if room is None or room not in self._layout:
            return None
        col, row = self._layout[room]
        if x < xs[0]:
            x, col = xs[1], col - 1
        elif x > xs[1]:
            x, col = xs[0], col + 1
        else:  # the y byte counting upwards, a bin past the top is the room above
            up = (y > ys[1]) if self._y_up else (y < ys[0])
            y = ys[0] if y > ys[1] else ys[1]
            row = row - 1 if up else row + 1
        room = self._at.get((col, row))
        if room is None:
            return None
        out = list(cell)
        out[self._room], out[self._x], out[self._y] = room, x, y
        return tuple(out)


def cell_parts(spec: CellSpec, game: Any) -> CellParts | None:
    """The parts of `spec`'s cells on `game` (a `carrt.games.atari.GameSpec`), None for a cell
    with no fields to read (the downscaled frame: the reference's selector gives a frame no
    neighbour, level or objects term)."""
    if spec.kind == "montezuma":  # (level, room, keys, x bin, y bin)
        return CellParts((0, 1, 2, 3, 4), game.layout, game.y_up)
    if spec.kind == "room":  # (room, x bin, y bin)
        return CellParts((None, 0, None, 1, 2), game.layout, game.y_up)
    return None
