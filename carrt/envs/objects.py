"""World objects the paper adds to minigrid: `MultiLockDoor` and `HeavyBall`.

Both keep minigrid's `WorldObj` contracts (encode/decode/render/toggle), so minigrid's grid
encoding, tile cache, observation wrappers and manual control work with them unchanged. Their
type names are registered in minigrid's `OBJECT_TO_IDX` under new indices, so they never
collide with a stock type in the symbolic observation, and `WorldObj.decode` is extended to
decode them back.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from minigrid.core import constants, world_object
from minigrid.core.constants import COLOR_TO_IDX, COLORS, IDX_TO_COLOR, OBJECT_TO_IDX
from minigrid.core.grid import Grid
from minigrid.core.world_object import Ball, Door, Key, Wall, WorldObj
from minigrid.utils.rendering import fill_coords, point_in_circle, point_in_rect

# New object types take the first free indices after minigrid's own (0..10).
MULTILOCKDOOR = "multilockdoor"
HEAVYBALL = "heavyball"
for _name in (MULTILOCKDOOR, HEAVYBALL):
    if _name not in OBJECT_TO_IDX:
        _idx = max(OBJECT_TO_IDX.values()) + 1
        OBJECT_TO_IDX[_name] = _idx
        constants.IDX_TO_OBJECT[_idx] = _name


class MultiLockDoor(Door):
    """A door with one lock per colour.

    Toggling it while carrying a key of one of its still-locked colours opens that lock; the key
    stays in the agent's hand. Once every lock is open the door swings open, and from then on it
    behaves as an ordinary unlocked door (toggle opens/closes it).

    Encoding: ``(OBJECT_TO_IDX["multilockdoor"], colour, state)`` with
    ``state = closed_bit | (locked_colour_mask << 1)``, where bit ``COLOR_TO_IDX[c]`` of the
    mask is set while lock ``c`` is still locked (at most 127, fits minigrid's uint8). The
    encoding holds exactly what governs the door's future behaviour and look, so
    encode -> decode is lossless for behaviour and rendering.
    """

    def __init__(self, color: str, locks: Iterable[str] = (), is_open: bool = False):
        locks = frozenset(locks)
        unknown = sorted(locks - set(COLOR_TO_IDX))
        if unknown:
            raise ValueError(
                f"MultiLockDoor locks {unknown} are not minigrid colours {list(COLOR_TO_IDX)}"
            )
        if is_open and locks:
            raise ValueError("a MultiLockDoor cannot be open while some of its locks are locked")
        self.locks = locks
        super().__init__(color, is_open=is_open, is_locked=bool(locks))
        self.type = MULTILOCKDOOR

    # Door's __init__ assigns is_locked; here it is derived from the remaining locks.
    @property
    def is_locked(self) -> bool:
        return bool(self.locks)

    @is_locked.setter
    def is_locked(self, value: bool) -> None:
        if not value:
            self.locks = frozenset()
        elif not self.locks:
            raise ValueError("set the locks of a MultiLockDoor through .locks, not is_locked")

    def toggle(self, env, pos) -> bool:
        if self.locks:
            key = env.carrying
            if isinstance(key, Key) and key.color in self.locks:
                self.locks = self.locks - {key.color}
                if not self.locks:
                    self.is_open = True
                return True
            return False
        self.is_open = not self.is_open
        return True

    def state_code(self) -> int:
        mask = 0
        for c in self.locks:
            mask |= 1 << COLOR_TO_IDX[c]
        return (0 if self.is_open else 1) | (mask << 1)

    def set_state_code(self, state: int) -> None:
        state = int(state)
        self.is_open = not (state & 1)
        mask = state >> 1
        self.locks = frozenset(IDX_TO_COLOR[i] for i in range(len(IDX_TO_COLOR)) if mask >> i & 1)

    def encode(self) -> tuple[int, int, int]:
        return (OBJECT_TO_IDX[MULTILOCKDOOR], COLOR_TO_IDX[self.color], self.state_code())

    def render(self, img: np.ndarray) -> None:
        c = COLORS[self.color]
        if self.is_open:
            fill_coords(img, point_in_rect(0.88, 1.00, 0.00, 1.00), c)
            fill_coords(img, point_in_rect(0.92, 0.96, 0.04, 0.96), (0, 0, 0))
            return
        fill_coords(img, point_in_rect(0.00, 1.00, 0.00, 1.00), c)
        if not self.locks:
            fill_coords(img, point_in_rect(0.04, 0.96, 0.04, 0.96), (0, 0, 0))
            fill_coords(img, point_in_rect(0.08, 0.92, 0.08, 0.92), c)
            fill_coords(img, point_in_rect(0.12, 0.88, 0.12, 0.88), (0, 0, 0))
            fill_coords(img, point_in_circle(cx=0.75, cy=0.50, r=0.08), c)
            return
        fill_coords(img, point_in_rect(0.06, 0.94, 0.06, 0.94), 0.45 * np.array(c))
        # One small square per remaining lock, in a column, in its key's colour.
        for k, colour in enumerate(sorted(self.locks, key=COLOR_TO_IDX.__getitem__)):
            top = 0.14 + 0.13 * k
            fill_coords(img, point_in_rect(0.58, 0.80, top, top + 0.09), COLORS[colour])


class HeavyBall(Ball):
    """An immovable ball: it blocks movement and cannot be picked up or toggled."""

    def __init__(self, color: str = "grey"):
        super().__init__(color)
        self.type = HEAVYBALL

    def can_pickup(self) -> bool:
        return False

    def render(self, img: np.ndarray) -> None:
        c = COLORS[self.color]
        fill_coords(img, point_in_circle(0.5, 0.5, 0.40), c)
        fill_coords(img, point_in_circle(0.5, 0.5, 0.28), 0.5 * np.array(c))
        fill_coords(img, point_in_circle(0.5, 0.5, 0.12), c)


_stock_decode = WorldObj.decode


def _decode(type_idx: int, color_idx: int, state: int) -> WorldObj | None:
    """`WorldObj.decode` extended to the types above; stock types go to minigrid's own."""
    name = constants.IDX_TO_OBJECT[int(type_idx)]
    if name == MULTILOCKDOOR:
        door = MultiLockDoor(IDX_TO_COLOR[int(color_idx)])
        door.set_state_code(state)
        return door
    if name == HEAVYBALL:
        return HeavyBall(IDX_TO_COLOR[int(color_idx)])
    return _stock_decode(type_idx, color_idx, state)


if world_object.WorldObj.decode is not _decode:
    world_object.WorldObj.decode = staticmethod(_decode)


class BoundedGrid(Grid):
    """A grid whose outside reads as wall.

    minigrid's `step` looks up the cell in front of the agent with `Grid.get`, which asserts when
    that cell lies outside the grid, as it does for an agent standing in a door of the outer
    wall. Reading the outside as wall gives the obvious semantics: nothing passes it.
    """

    OUTSIDE = Wall()

    def get(self, i: int, j: int) -> WorldObj | None:
        if 0 <= i < self.width and 0 <= j < self.height:
            return self.grid[j * self.width + i]
        return self.OUTSIDE
