"""Atari games through the Arcade Learning Environment: the game contract over `ALEInterface`.

`AtariGame` answers the contract's verbs (carrt.games.contract) with ALE's own: a snapshot is
`cloneState` (the whole emulator: restores are exact), a step is one action repeated for
`frameskip` frames (4, as gymnasium's `ALE/<Game>-v5`: its `step` calls `ale.act` once a frame
and sums the rewards, and so does this, so that a path found here replays through gymnasium's
`env.step`), and the cell is the configured one (carrt.games.cells). Built on `ALEInterface`
directly, not on gymnasium's env: its `step` renders an observation per step that a planner
never reads.

Sticky actions are refused under a restoring planner (every planner here restores): with
`repeat_action_probability` > 0 the ALE repeats the previous action at random, and the state
`cloneState` gives does not hold that action, so a restored state does not step as the original
did.

**A state** is a `Snapshot`: `(x, y, key, cell, score, lives, dying, ale_state, parent,
action)`. Its first two fields are its position for RRT's sampler (the contract's layout); `key`
is what tells two states apart; `cell` its coverage unit; `score` the reward summed along its
path; `parent` and `action` the state it was stepped from and how (None and -1 at the start),
so that a found cell's path is read back from its first state (`path`), for the replay.

**What is kept (memory).** An emulator state is about 8 KB, and a 2M-frame run makes 500,000
expansions: a tree that kept each would need 4 GB. So two states are the same node when they
agree on `key`, the game's exact position variables read from RAM (Montezuma: level, room,
inventory, the player's x, y and direction, lives; a game of `GAMES`: its room, x, y, lives),
and the tree keeps the first state to reach each key, as it keeps the first of equal states on
minigrid. That bounds the tree by the positions the player can stand on, not by the iterations,
as Go-Explore bounds its archive by keeping one state per cell (its cells are coarser: a tree
keyed by cells could not grow, since one action seldom leaves a cell). A game that carrt knows
no position of (`env.id=ALE/<Game>-v5` outside `GAMES`) has its cell as its key and no position:
the planners that sample positions refuse it.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable
from dataclasses import dataclass, field
from operator import itemgetter
from typing import Any

import numpy as np

from carrt.checkpoint import lineage
from carrt.games.cells import CellSpec, cell_function, cell_parts
from carrt.games.contract import ATARI, NoView
from carrt.planners.base import CellDiscoveries, Problem

ROOM_SIZE = 256  # a room's square in the sampling box: a RAM coordinate is one byte
VIEW = 56  # the first-person view's side, in pixels

# Montezuma's level 1: the rooms' places in the pyramid (Go-Explore's PYRAMID,
# robustified/goexplore_py/montezuma_env.py lines 61-66), row by row from the top.
PYRAMID = (
    (-1, -1, -1, 0, 1, 2, -1, -1, -1),
    (-1, -1, 3, 4, 5, 6, 7, -1, -1),
    (-1, 8, 9, 10, 11, 12, 13, 14, -1),
    (15, 16, 17, 18, 19, 20, 21, 22, 23),
)
PYRAMID_XY = {
    room: (c, r) for r, row in enumerate(PYRAMID) for c, room in enumerate(row) if room >= 0
}


@dataclass(frozen=True)
class GameSpec:
    """What carrt knows of a game's RAM (addresses from AtariARI, atariari/benchmark/
    ram_annotations.py, and Go-Explore, carrt/games/cells.py), None where it knows nothing."""

    name: str  # the gymnasium name, ALE/<name>-v5
    x: int | None = None
    y: int | None = None
    room: int | None = None
    level: int | None = None
    inventory: int | None = None
    direction: int | None = None
    # a byte that is non-zero while the player dies, before the lives counter drops (Go-Explore's
    # `is_ram_death`: `self.ram[55] != 0`, robustified/goexplore_py/montezuma_env.py line 284)
    death: int | None = None
    # where a room lies in the sampling box, in rooms (column, row); rooms side by side by
    # default, in `rooms` columns
    layout: dict[int, tuple[int, int]] | None = None
    rooms: int = 1
    # the y byte counts upwards (Montezuma): the box's y is flipped, so that a room below is
    # below
    y_up: bool = False
    default_cell: str = "downscaled"
    # the frames at an episode's start during which the game ignores the joystick (Venture's
    # opening). States in them are told apart by their frame number: otherwise every state of
    # the opening has the start's key, the tree keeps none of them, and a planner that expands
    # one action at a time never gets past it
    intro_frames: int = 0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def has_position(self) -> bool:
        return self.y is not None

    @property
    def has_rooms(self) -> bool:
        return self.room is not None

    @property
    def cell_kinds(self) -> tuple[str, ...]:
        kinds = []
        if self.level is not None and self.inventory is not None:
            kinds.append("montezuma")
        if self.room is not None:
            kinds.append("room")
        return (*kinds, "downscaled")


# The games carrt knows the RAM of (`env.game=`); any other ALE game runs by `env.id`.
GAMES: dict[str, GameSpec] = {
    g.name: g
    for g in (
        GameSpec(
            "MontezumaRevenge",
            x=42,
            y=43,
            room=3,
            level=57,
            inventory=65,
            direction=52,
            death=55,
            layout=PYRAMID_XY,
            rooms=9,
            y_up=True,
            default_cell="montezuma",
            # the player's sprite middle on screen: (row0 - y, x + col0), measured
            extra={"view": (323, 4)},
        ),
        # Pitfall has no room byte carrt knows (Go-Explore counts its rooms by the player's
        # jumps across the screen's edge, robustified/goexplore_py/pitfall_env.py)
        GameSpec("Pitfall", x=97, y=105),
        # Venture's rooms: 0-9 (AtariARI: current_room=90, "0 to 9")
        # Its player first moves at the 16th action whatever the actions (64 frames), the same for
        # every constant action of the 18 (tests/test_games.py checks that it moves after)
        GameSpec("Venture", x=85, y=26, room=90, rooms=10, intro_frames=64),
        # Private Eye's room byte (AtariARI: room_number=92) took 0-15 walking right from the
        # start; the box holds 32 rooms side by side
        GameSpec("PrivateEye", x=63, y=86, room=92, rooms=32),
        # Freeway: the chicken only crosses (AtariARI: player_y=14); its x never changes
        GameSpec("Freeway", y=14),
    )
}


def ale_games() -> list[str]:
    """Every game gymnasium registers as ALE/<Game>-v5."""
    import ale_py
    import gymnasium as gym

    gym.register_envs(ale_py)
    return sorted(
        k.split("/", 1)[1][: -len("-v5")]
        for k in gym.registry
        if k.startswith("ALE/") and k.endswith("-v5")
    )


def rom_of(env_id: str) -> tuple[str, str]:
    """(game name, ALE rom id) of `ALE/<Game>-v5`; a ValueError naming the valid choices."""
    import ale_py
    import gymnasium as gym

    gym.register_envs(ale_py)
    spec = gym.registry.get(env_id) if isinstance(env_id, str) else None
    if spec is None or not env_id.startswith("ALE/") or "game" not in spec.kwargs:
        games = ale_games()
        name = str(env_id).removeprefix("ALE/").removesuffix("-v5")
        near = difflib.get_close_matches(name, games, n=3, cutoff=0.6)
        hint = f"did you mean {', '.join(near)}? " if near else ""
        raise ValueError(
            f"env.id={env_id!r} is not an ALE game: {hint}choose env.game= one of "
            f"{', '.join(GAMES)} (carrt knows their RAM), or env.id=ALE/<Game>-v5 for any of "
            f"ALE's {len(games)} games (e.g. ALE/Breakout-v5)"
        )
    return env_id.removeprefix("ALE/").removesuffix("-v5"), spec.kwargs["game"]


class Snapshot(tuple):
    """A state: (x, y, key, cell, score, lives, dying, ale_state, parent, action). Two snapshots
    are equal when their keys are (the module's docstring: what is kept)."""

    __slots__ = ()

    def __hash__(self) -> int:
        return hash(self[2])

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Snapshot) and self[2] == other[2]

    def __ne__(self, other: object) -> bool:
        return not self.__eq__(other)


X, Y, KEY, CELL, SCORE, LIVES, DYING, ALE_STATE, PARENT, ACTION = range(10)


def path(state: Snapshot) -> list[int]:
    """The actions from the start to `state`."""
    actions = []
    while state[PARENT] is not None:
        actions.append(state[ACTION])
        state = state[PARENT]
    return actions[::-1]


class AtariGame:
    """An ALE game behind the game contract (module docstring)."""

    kind = ATARI

    def __init__(
        self,
        env_id: str,
        cell: CellSpec,
        seed: int = 0,
        *,
        frameskip: int = 4,
        repeat_action_probability: float = 0.0,
        full_action_space: bool = True,
        max_frames_per_episode: int = 108000,
        life_loss: str = "ends",
    ):
        from ale_py import ALEInterface, LoggerMode, roms

        self.env_id = env_id
        self.name, rom = rom_of(env_id)
        self.spec = GAMES.get(self.name, GameSpec(self.name))
        if life_loss not in ("ends", "continues"):
            raise ValueError(
                f"env.life_loss={life_loss!r} is not valid: choose ends (a state that lost a "
                "life is not expanded, as Go-Explore ends an attempt at a death) or continues"
            )
        if int(frameskip) < 1:
            raise ValueError(f"env.frameskip={frameskip!r} is not valid: it must be 1 or more")
        self.cell_spec = cell
        self._cell = cell_function(cell, self.spec)
        # the cell's fields for Go-Explore's selector (None for a frame cell)
        self.cell_parts = cell_parts(cell, self.spec)
        self.frameskip = int(frameskip)
        self.repeat_action_probability = float(repeat_action_probability)
        self.life_loss_ends = life_loss == "ends"
        ALEInterface.setLoggerMode(LoggerMode.Error)
        ale = self.ale = ALEInterface()
        ale.setInt("random_seed", int(seed))
        ale.setFloat("repeat_action_probability", self.repeat_action_probability)
        ale.setInt("max_num_frames_per_episode", int(max_frames_per_episode))
        ale.loadROM(roms.get_rom_path(rom))
        actions = ale.getLegalActionSet() if full_action_space else ale.getMinimalActionSet()
        self.actions = tuple(actions)
        self.n_actions = len(self.actions)
        self.action_names = tuple(a.name for a in self.actions)
        self.steps = 0
        self.lives_lost = 0
        # frames emulated to draw a restored state's screen again for its view (`_screen`):
        # beside `frames`, so that a cloned policy's cost is on record
        self.view_frames = 0
        spec = self.spec
        rows = 1 + max(r for _, r in spec.layout.values()) if spec.layout else 1
        self.width = float(ROOM_SIZE * (spec.rooms if spec.has_rooms else 1))
        self.height = float(ROOM_SIZE * rows)
        self._position = self._position_function()
        self._key = self._key_function()
        self._death, self._has_room = spec.death, spec.has_rooms
        self._state: Snapshot | None = None
        self._pending: tuple | None = None
        self._pending_cell: Any = None  # the cell of the state stepped to, once asked
        self.reset()

    # -- what the RAM says -----------------------------------------------------------------------

    def _position_function(self) -> Callable[[bytes], tuple[int, int]]:
        spec = self.spec
        if not spec.has_position:
            return lambda ram: (0, 0)
        x, y, room = spec.x, spec.y, spec.room
        flip = spec.y_up
        layout = spec.layout

        def position(ram: bytes) -> tuple[int, int]:
            px = int(ram[x]) if x is not None else 0
            py = int(ram[y])
            if flip:
                py = ROOM_SIZE - 1 - py
            if room is None:
                return px, py
            r = int(ram[room])
            col, row = layout.get(r, (0, 0)) if layout is not None else (r, 0)
            return col * ROOM_SIZE + px, row * ROOM_SIZE + py

        return position

    def _key_function(self) -> Callable[[bytes, Any], Any] | None:
        spec = self.spec
        if not spec.has_position:
            return None  # the cell is the key
        fields = tuple(
            a
            for a in (spec.level, spec.room, spec.inventory, spec.x, spec.y, spec.direction)
            if a is not None
        )
        fields_of = itemgetter(*fields)
        intro = spec.intro_frames
        if intro:
            frame = self.ale.getEpisodeFrameNumber
            return lambda ram, lives: (fields_of(ram), lives, min(frame(), intro))
        return lambda ram, lives: (fields_of(ram), lives)

    @property
    def has_position(self) -> bool:
        return self.spec.has_position

    def position_of(self, ram: bytes) -> tuple[int, int]:
        """The position in the sampling box of a state whose RAM is `ram` (its first two
        fields)."""
        return self._position(ram)

    @property
    def has_rooms(self) -> bool:
        return self.spec.has_rooms

    def _room_of(self, ram: bytes) -> Any:
        spec = self.spec
        if spec.level is not None:
            return (int(ram[spec.level]), int(ram[spec.room]))
        return int(ram[spec.room])

    # -- the contract ----------------------------------------------------------------------------

    @property
    def frames(self) -> int:
        return self.steps * self.frameskip

    def reset(self) -> Snapshot:
        self.ale.reset_game()
        ram = self.ale.getRAM().tobytes()
        # every room any step reached (Montezuma: (level, room)), with the step that first did,
        # and the best score of any state reached: the record's rooms and best score
        self.rooms: dict[Any, int] = {self._room_of(ram): self.steps} if self.has_rooms else {}
        self.best_score = 0.0
        self._pending_cell = None
        self._state = self._make(ram, 0.0, self.ale.lives(), False, None, -1)
        self._root, self._reset_screen = self._state, self.ale.getScreenRGB()
        self._screen_current = True
        return self._state

    def _make(
        self, ram: bytes, score: float, lives: int, dying: bool, parent: Any, action: int
    ) -> Snapshot:
        x, y = self._position(ram)
        cell = self._pending_cell if self._pending_cell is not None else self._cell(ram, self.ale)
        key = self._key(ram, lives) if self._key is not None else cell
        state = (x, y, key, cell, score, lives, dying, self.ale.cloneState(), parent, action)
        return Snapshot(state)

    def snapshot(self) -> Snapshot:
        if self._state is None:
            self._state = self._make(*self._pending)
        return self._state

    def restore(self, state: Snapshot) -> None:
        if state is not self._state:
            self.ale.restoreState(state[ALE_STATE])
            self._state = state
            self._pending = None
            self._pending_cell = None
            self._screen_current = False

    def step(self, action: int) -> bool:
        """One action for `frameskip` frames; True when the game is over, or a life was lost
        and `life_loss` is `ends`."""
        ale, a = self.ale, self.actions[action]
        reward = 0
        for _ in range(self.frameskip):
            reward += ale.act(a)
        self.steps += 1
        parent = self._state if self._state is not None else self._pending_state()
        ram = ale.getRAM().tobytes()  # bytes: each byte read as a Python int, at no cost
        lives = ale.lives()
        death = self._death
        dying = death is not None and ram[death] != 0
        lost = lives < parent[LIVES] or (dying and not parent[DYING])
        if lost:
            self.lives_lost += 1
        score = parent[SCORE] + reward
        if score > self.best_score:
            self.best_score = score
        if self._has_room:
            room = self._room_of(ram)
            if room not in self.rooms:
                self.rooms[room] = self.steps
        # the parent only where it is a snapshot: a path is read back through snapshots
        self._pending = (ram, score, lives, dying, self._state, action)
        self._pending_cell = None
        self._state = None
        self._screen_current = True
        return ale.game_over() or (lost and self.life_loss_ends)

    def _pending_state(self) -> tuple:
        ram, score, lives, dying, _, _ = self._pending
        return (0, 0, None, None, score, lives, dying, None, None, -1)

    def cell(self, state: Snapshot) -> Any:
        return state[CELL]

    def current_cell(self) -> Any:
        """The cell of the state the game stands at: `cell(snapshot())` without the snapshot's
        clone (Go-Explore asks it at every step, and clones only the states it keeps)."""
        if self._state is not None:
            return self._state[CELL]
        if self._pending_cell is None:
            self._pending_cell = self._cell(self._pending[0], self.ale)
        return self._pending_cell

    def current_score(self) -> float:
        """The reward accumulated along the path to the state the game stands at."""
        return self._state[SCORE] if self._state is not None else self._pending[1]

    def ground_truth(self) -> None:
        return None  # an Atari game cannot say which cells are reachable

    # -- a run's save (carrt.checkpoint) ----------------------------------------------------------

    def run_state(self) -> dict[str, Any]:
        """What the game holds of a run beside its states: its counts, the rooms and best score
        reached, and where it stands (the state, or the state stepped to and not snapshotted,
        with the machine's clone), so that `resume` leaves the game as it was."""
        return {
            "steps": self.steps,
            "lives_lost": self.lives_lost,
            "view_frames": self.view_frames,
            "rooms": self.rooms,
            "best_score": self.best_score,
            "root": self._root,
            "state": self._state,
            "pending": self._pending,
            "pending_cell": self._pending_cell,
            "machine": self.ale.cloneState() if self._state is None else None,
            "screen_current": self._screen_current,
        }

    def resume(self, saved: dict[str, Any]) -> None:
        """Put back a saved `run_state()`. Where the ALE's screen was the current state's, it is
        drawn again (by stepping the state's parent, as `_screen` does, uncounted: the run being
        resumed drew it once), since `restoreState` restores the machine, not its screen."""
        for name in ("steps", "lives_lost", "view_frames", "rooms", "best_score"):
            setattr(self, name, saved[name])
        self._root = saved["root"]
        state, pending = saved["state"], saved["pending"]
        machine = state[ALE_STATE] if state is not None else saved["machine"]
        parent, action = (
            (state[PARENT], state[ACTION]) if state is not None else (pending[4], pending[5])
        )
        ale = self.ale
        if saved["screen_current"] and parent is not None:
            ale.restoreState(parent[ALE_STATE])
            for _ in range(self.frameskip):
                ale.act(self.actions[action])
        # (a state stepped from one never snapshotted: its screen cannot be drawn again, and no
        # planner asks for the view of one)
        ale.restoreState(machine)
        self._state, self._pending = state, pending
        self._pending_cell = saved["pending_cell"]
        self._screen_current = saved["screen_current"]

    @staticmethod
    def lineage(states: list) -> list:
        """`states` and their parents, each after its parent (carrt.checkpoint.lineage)."""
        return lineage(states, itemgetter(PARENT))

    def first_person_view(self) -> np.ndarray:
        """The frame's 56 x 56 window around the player (`view_window`): the first-person view
        a cloned policy reads (the paper's view is 56 x 56 x 3, so its network takes this as it
        is; our choice, the paper gives nothing for frames). After a restore the ALE's screen
        is still the last one emulated (`restoreState` restores the machine, not its screen),
        so the restored state's screen is drawn again first (`_screen`)."""
        if self.spec.extra.get("view") is None:
            raise NoView(
                f"{self.name} has no first-person view for a cloned policy: carrt knows where "
                "the player is drawn on MontezumaRevenge only"
            )
        return view_window(self.spec, self.ale.getRAM(), self._screen())

    def _screen(self) -> np.ndarray:
        """The current state's screen. A restored state's is drawn again by stepping its parent
        with its action (exact, as every restore is), then the state itself is restored; those
        frames are counted apart, in `view_frames`."""
        ale = self.ale
        state = self._state
        if self._screen_current or state is None:
            return ale.getScreenRGB()
        parent = state[PARENT]
        if parent is None:
            if state is not self._root:
                raise RuntimeError(
                    "a state stepped from a state that was never snapshotted has no parent to "
                    "draw its screen from: snapshot every state whose view is asked for"
                )
            screen = self._reset_screen
        else:
            ale.restoreState(parent[ALE_STATE])
            a = self.actions[state[ACTION]]
            for _ in range(self.frameskip):
                ale.act(a)
            self.view_frames += self.frameskip
            screen = ale.getScreenRGB()
            ale.restoreState(state[ALE_STATE])
        self._screen_current = True
        return screen

    def frame(self) -> np.ndarray:
        """The current screen, RGB."""
        return self.ale.getScreenRGB()


def has_view(spec: GameSpec) -> bool:
    """Whether carrt knows where the game draws its player (a first-person view)."""
    return spec.extra.get("view") is not None


def view_window(spec: GameSpec, ram: np.ndarray | bytes, frame: np.ndarray) -> np.ndarray:
    """The first-person view of a screen `frame` (RGB) whose RAM is `ram`
    (`AtariGame.first_person_view`): the screen's VIEW x VIEW window centred on the player, black
    past the screen's edge, of any emulator, so that a replay through gymnasium's env computes it
    as a run does (a demonstration's stored observations are this, carrt.demos.atari). The player
    is found from RAM: on Montezuma its sprite's middle stands at screen row 323 - y and column
    x + 4 (`GameSpec.extra["view"]`; measured against its face pixels, colour 228 in red, which
    Go-Explore finds it by)."""
    view = spec.extra.get("view")
    if view is None:
        games = [g.name for g in GAMES.values() if has_view(g)]
        raise NoView(
            f"{spec.name} has no first-person view for a cloned policy: carrt knows where "
            f"the player is drawn on {', '.join(games)} only"
        )
    row0, col0 = view
    row, col = row0 - int(ram[spec.y]), int(ram[spec.x]) + col0
    half = VIEW // 2
    padded = np.zeros((frame.shape[0] + VIEW, frame.shape[1] + VIEW, 3), dtype=np.uint8)
    padded[half : half + frame.shape[0], half : half + frame.shape[1]] = frame
    return padded[row : row + VIEW, col : col + VIEW].copy()


class FirstStates(CellDiscoveries):
    """Cell discoveries that keep each new cell's first state in `problem.first`."""

    def __init__(self, first: dict[Any, Snapshot], given: list) -> None:
        super().__init__()
        self.first, self.given = first, given

    def record(self, cell: Any, iteration: int) -> bool:
        if cell not in self.seen:
            self.first[cell] = self.given[0]
        return super().record(cell, iteration)


class TracedCells(CellDiscoveries):
    """Cell discoveries that keep each new cell's node in the planner's trace."""

    def __init__(self, first_nodes: dict[Any, int]) -> None:
        super().__init__()
        self.first_nodes = first_nodes

    def record(self, cell: Any, iteration: int, node: int = 0) -> bool:
        if cell not in self.seen:
            self.first_nodes[cell] = node
        return super().record(cell, iteration)


class AtariProblem(Problem):
    """A problem on an Atari game: no ground truth; its discoveries are cells, and the first
    state of each (`first`), whose path the replay plays: `cell(state)` notes the state it was
    given, and the discoveries' `record(cell, iteration)` keeps it when the cell is new (a
    planner records the cell it has just asked for)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self.first: dict[Any, Snapshot] = {}
        # the state `cell` was last given, in a list of its own: the closure holds no reference
        # to the problem (no cycle: a run's structures are freed by reference counting)
        given: list = [None]
        self._given = given

        def cell(state: Snapshot) -> Any:
            given[0] = state
            return state[CELL]

        self.cell = cell
        self.first_nodes: dict[Any, int] = {}
        self._trace_path: Callable[[int], list[int]] | None = None

    def discoveries(self) -> CellDiscoveries:
        self.first, self.first_nodes = {}, {}
        return FirstStates(self.first, self._given)

    def run_state(self) -> dict[str, Any]:
        """The found cells' first states (or trace nodes), and the trace that reads them."""
        return {"first": self.first, "first_nodes": self.first_nodes, "trace": self._trace_path}

    def resume(self, state: dict[str, Any]) -> None:
        self.first, self.first_nodes = state["first"], state["first_nodes"]
        self._trace_path = state["trace"]

    def externals(self) -> dict[str, Any]:
        # the slot `cell` writes the state it was given into, shared with the discoveries
        return {"given": self._given}

    def path_of(self, cell: Any) -> list[int]:
        """The actions from the start to the first state of a found cell."""
        if cell in self.first_nodes:
            return self._trace_path(self.first_nodes[cell])
        return path(self.first[cell])

    def traced_discoveries(self, trace_path: Callable[[int], list[int]]) -> TracedCells:
        """Cell discoveries of a planner that keeps its own trace of how states were reached
        (Go-Explore, which snapshots only the states it keeps): each new cell's node in that
        trace (`record(cell, iteration, node)`), whose path `trace_path(node)` gives."""
        self.first, self.first_nodes, self._trace_path = {}, {}, trace_path
        return TracedCells(self.first_nodes)


def make_problem(env: dict[str, Any], cell: dict[str, Any] | None, instance: int) -> Any:
    """The exploration problem of an `env=atari` config (carrt/games/conf/env/atari.yaml) and
    its `cell=` config, on ALE seed `instance`; bad input is one ValueError naming it."""
    if cell is None:
        raise ValueError("an Atari game needs a cell: choose cell=montezuma, room or downscaled")
    game = AtariGame(
        env["id"],
        CellSpec.from_config(cell),
        instance,
        frameskip=env["frameskip"],
        repeat_action_probability=env["repeat_action_probability"],
        full_action_space=env["full_action_space"],
        max_frames_per_episode=env["max_frames_per_episode"],
        life_loss=env["life_loss"],
    )
    return AtariProblem(sim=game, env_id=env["id"], instance=instance, reachable=None)
