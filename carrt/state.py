"""The layout of a Simulator state and the action names, defined here once.

A state is a small immutable tuple ``(x, y, direction, objects)``: the agent's cell, the way it
faces (minigrid's: 0 right, 1 down, 2 left, 3 up) and one int per mutable object (every object
that can be picked up or toggled, and box contents), its *code*. A code packs where the object
lies and its state, ``location << 8 | state``:

- location `LOC_GONE` (0): not in the world (a box's hidden contents, an opened box);
  `LOC_CARRIED` (1): in the agent's hands; ``LOC_GRID + y * width + x``: on that cell;
- state: the third field of the object's full encoding (`carrt.objects.encode_full`: minigrid's
  ``encode()``, or for carrt's objects their whole state, a MultiLockDoor's remaining locks
  included).

Everything that reads states (the Simulator, the first-person view, the ground truth, the
planners) reads them through these names, so that the layout lives in one place. The actions
are minigrid's own (`minigrid.core.actions.Actions`), as plain ints.
"""

from __future__ import annotations

from minigrid.core.actions import Actions

State = tuple[int, int, int, tuple[int, ...]]
Position = tuple[int, int]

# -- actions ---------------------------------------------------------------------------------------

ACTION_NAMES: tuple[str, ...] = tuple(action.name for action in Actions)
N_ACTIONS = len(ACTION_NAMES)
LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE, DONE = (int(action) for action in Actions)

# -- directions: minigrid's DIR_TO_VEC -------------------------------------------------------------

DX = (1, 0, -1, 0)
DY = (0, 1, 0, -1)

# -- object codes ----------------------------------------------------------------------------------

LOC_GONE, LOC_CARRIED, LOC_GRID = 0, 1, 2
STATE_BITS = 8
STATE_MASK = (1 << STATE_BITS) - 1


def pack(location: int, state: int) -> int:
    """An object's code: where it lies and its state."""
    return location << STATE_BITS | state


def location(code: int) -> int:
    """Where the object of this code lies: LOC_GONE, LOC_CARRIED or LOC_GRID + a cell's index."""
    return code >> STATE_BITS


def object_state(code: int) -> int:
    """The object's state in its code (the third field of its full encoding)."""
    return code & STATE_MASK


def position(state: State) -> Position:
    """The agent's cell in a state."""
    return state[0], state[1]
