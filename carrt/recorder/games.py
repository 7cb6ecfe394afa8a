"""What the recorder needs of a game: its keys, its frames, a step, and how a recording is saved.

The server and the page know nothing of minigrid: they ask a `Game` for its key bindings (the
page's legend and key map), the frames to show, a step, an undo (replaying the actions from
the start), what the tester has found so far, and to save the actions as a dataset. A game is
one class here and one entry of `GAMES`, named by its env config's `game` key (absent: minigrid).

Two games: `MinigridGame` (any MiniGridEnv, through gymnasium's `env.step`) and `AtariGame` (an
ALE game through carrt's `carrt.games.atari.AtariGame`: the joystick and fire as chords of
keys, the screen and the first-person view, undo by the game contract's restore). A chord
binding's keys combine: the page sends every chord key held at a key press, joined by "+"
(`CHORD`), and the game reads the action off the set.
"""

from __future__ import annotations

import io
import shlex
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Protocol

import numpy as np

from carrt.state import DONE, DROP, FORWARD, LEFT, PICKUP, RIGHT, TOGGLE

CHORD = "+"  # joins the chord keys held at a key press (no KeyboardEvent.key holds a "+" alone)


@dataclass(frozen=True)
class Binding:
    """One action's keys: `keys` are the browser's KeyboardEvent.key values. A `chord` binding
    is one part of an action that the keys held together make (Atari's joystick and fire): its
    `action` is -1, and the game reads the action off the chord (`action_of`)."""

    keys: tuple[str, ...]
    action: int
    label: str  # how the legend shows the keys
    what: str  # what the action does
    chord: bool = False


@dataclass(frozen=True)
class Saved:
    """A recording made into a dataset: where it is, what to run next, and what happened."""

    path: Path
    commands: dict[str, str]
    note: str


class Game(Protocol):
    kind: ClassVar[str]
    # the frames the page shows, in order: (id, caption), or (id, caption, width, height) in
    # CSS pixels
    frames_shown: ClassVar[tuple[tuple, ...]]
    # the legend's rows beside the bindings: (keys, what)
    notes: ClassVar[tuple[tuple[str, str], ...]]
    # what rebuilds the game (JSON): the journal's header keeps it
    setup: dict[str, Any]
    # the tiles of its Tiled frames (RGB arrays), appended to only
    tiles: list[np.ndarray]

    def title(self) -> str: ...
    def bindings(self) -> Sequence[Binding]: ...
    def action_of(self, key: str) -> int | None: ...
    def play(self, actions: Sequence[int]) -> None:
        """Start over and play `actions` (a resume)."""

    def step(self, action: int) -> None: ...
    def undo(self, actions: Sequence[int]) -> None:
        """Take back the last step; `actions` are the steps left."""

    def ended(self) -> str | None:
        """Why no further step can be taken (the episode terminated), or None."""

    def frames(self) -> dict[str, bytes | np.ndarray | Tiled]:
        """Each shown frame: PNG bytes, an RGB array (sent as raw pixels), or a `Tiled` frame
        of the game's `tiles` (a list of RGB arrays, only ever appended to; a game without
        tiles has none)."""

    def status(self) -> dict[str, Any]:
        """`found` and `total` (what the tester has reached against what can be; None where
        the game cannot say) with their `unit`, and `details`: (label, value) pairs the page
        lists."""

    def save(self, actions: Sequence[int], label: str, demos_dir: Path) -> Saved: ...


def png(image: np.ndarray) -> bytes:
    from PIL import Image  # matplotlib's own dependency

    buffer = io.BytesIO()
    # the fastest zlib level: tiles and frames are small and flat, and a key press may wait for
    # one
    Image.fromarray(np.ascontiguousarray(image)).save(buffer, "PNG", compress_level=1)
    return buffer.getvalue()


def demo_overrides(path: str | Path, env_id: str, instance: int) -> str:
    """The overrides that make a run's demonstration the dataset at `path` (the shipped demo
    group's keys: conf/demo/*.yaml), for `carrt.train` and `carrt.run`."""
    return " ".join(
        shlex.quote(word)
        for word in (f"demo.name={path}", f"demo.env_id={env_id}", f"demo.instance={instance}")
    )


# -- minigrid ---------------------------------------------------------------------------------

_FACING = ("east", "south", "west", "north")  # minigrid's agent_dir 0..3


def highlight_mask(base, vis_mask: np.ndarray) -> np.ndarray:
    """The map's cells the agent sees: minigrid's `MiniGridEnv.get_full_render`, its mask."""
    size = base.agent_view_size
    f_vec, r_vec = base.dir_vec, base.right_vec
    top_left = base.agent_pos + f_vec * (size - 1) - r_vec * (size // 2)
    mask = np.zeros((base.width, base.height), dtype=bool)
    for vis_j in range(size):
        for vis_i in range(size):
            if vis_mask[vis_i, vis_j]:
                i, j = top_left - f_vec * vis_j + r_vec * vis_i
                if 0 <= i < base.width and 0 <= j < base.height:
                    mask[i, j] = True
    return mask


@dataclass(frozen=True)
class Tiled:
    """A frame drawn from tiles: `cells[j * width + i]` is the index of the tile at (i, j) in
    the game's `tiles`. The page keeps the tiles it has been sent and redraws only the cells
    whose index changed, so a key press sends a few hundred integers and no image."""

    width: int
    height: int
    size: int  # pixels per tile
    cells: list[int]


class TileSheet:
    """The tiles a game's frames have used, each once, in the order first used.

    A grid class's `render_tile` (minigrid's, or carrt's BoundedGrid's, keyed by the full
    encoding) returns its cached array for a tile drawn before, so a tile is known by that
    array; the sheet keeps each array, so that its identity is never reused. minigrid's tiles
    are floats (a supersampled mean) that `Grid.render` casts into its uint8 image: the sheet
    holds them cast the same way."""

    def __init__(self) -> None:
        self.tiles: list[np.ndarray] = []
        self._index: dict[int, int] = {}
        self._drawn: list[np.ndarray] = []  # the arrays as render_tile gave them

    def index(self, tile: np.ndarray) -> int:
        found = self._index.get(id(tile))
        if found is None:
            found = self._index[id(tile)] = len(self.tiles)
            self._drawn.append(tile)
            self.tiles.append(tile.astype(np.uint8))
        return found

    def cells(self, grid, agent: tuple[int, int], agent_dir: int, mask, size: int) -> Tiled:
        """minigrid's `Grid.render` of `grid` (agent at `agent` facing `agent_dir`, `mask` the
        cells highlighted), as tile indices."""
        render_tile = type(grid).render_tile
        objects, width = grid.grid, grid.width
        cells = [
            self.index(
                render_tile(
                    objects[j * width + i],
                    agent_dir=agent_dir if (i, j) == agent else None,
                    highlight=bool(mask[i, j]),
                    tile_size=size,
                )
            )
            for j in range(grid.height)
            for i in range(width)
        ]
        return Tiled(width, grid.height, size, cells)

    def image(self, frame: Tiled) -> np.ndarray:
        """The frame's pixels, as the page draws them."""
        s = frame.size
        out = np.zeros((frame.height * s, frame.width * s, 3), dtype=np.uint8)
        for k, tile in enumerate(frame.cells):
            j, i = divmod(k, frame.width)
            out[j * s : (j + 1) * s, i * s : (i + 1) * s] = self.tiles[tile]
        return out


class MinigridGame:
    """Any MiniGridEnv through gymnasium's own `env.step`: what is shown and saved is what
    minigrid gives. Its keys are minigrid's manual control's (and the pygame recorder's)."""

    kind = "minigrid"
    frames_shown = (
        ("map", "the map: the agent (red) and what it sees (lighter)"),
        ("view", "first person: the 56x56 view the cloned policy learns from"),
    )
    BINDINGS = (
        Binding(("ArrowLeft",), LEFT, "←", "turn left"),
        Binding(("ArrowRight",), RIGHT, "→", "turn right"),
        Binding(("ArrowUp",), FORWARD, "↑", "move forward"),
        Binding((" ",), TOGGLE, "Space", "toggle: open or close the door ahead"),
        Binding(("Tab", "PageUp"), PICKUP, "Tab / PgUp", "pick up what is ahead"),
        Binding(("Shift", "PageDown"), DROP, "Shift / PgDn", "drop what is carried"),
        Binding(("Enter",), DONE, "Enter", "done"),
    )
    notes = ()

    def __init__(self, setup: dict[str, Any]):
        import gymnasium as gym

        from carrt.reach import reachable_positions
        from carrt.sim import Simulator

        self.setup = dict(setup)
        self.env_id = str(setup["env_id"])
        self.instance = int(setup["instance"])
        self.env_kwargs = dict(setup.get("env_kwargs") or {})
        self.tile_size = int(setup.get("tile_size", 16))
        # the Simulator's checks: one ValueError naming a bad id or kwargs
        Simulator.make(self.env_id, self.instance, **self.env_kwargs)
        self.env = gym.make(self.env_id, **self.env_kwargs)
        self.base = self.env.unwrapped
        self._key = {key: b.action for b in self.BINDINGS for key in b.keys}
        self.sheet = TileSheet()
        self.tiles = self.sheet.tiles
        self.play([])
        # from the start state, on a copy of the env (carrt.reach): the map's reachable total
        self.total = len(reachable_positions(self.env))

    def title(self) -> str:
        return f"{self.env_id}, instance {self.instance}"

    def bindings(self) -> Sequence[Binding]:
        return self.BINDINGS

    def action_of(self, key: str) -> int | None:
        return self._key.get(key)

    def play(self, actions: Sequence[int]) -> None:
        self.env.reset(seed=self.instance)
        self._ended: str | None = None
        self.found = {self._position()}
        for action in actions:
            self.step(action)

    def undo(self, actions: Sequence[int]) -> None:
        # minigrid's env has no exact restore of its own: the steps left, played again
        self.play(actions)

    def step(self, action: int) -> None:
        if self._ended is not None:
            raise ValueError(f"the episode has ended ({self._ended})")
        _, _, terminated, truncated, _ = self.env.step(int(action))
        self.found.add(self._position())
        if terminated or truncated:
            self._ended = "it terminated" if terminated else "max_steps reached"

    def ended(self) -> str | None:
        return self._ended

    def _position(self) -> tuple[int, int]:
        return (int(self.base.agent_pos[0]), int(self.base.agent_pos[1]))

    def frames(self) -> dict[str, Tiled]:
        base, sheet = self.base, self.sheet
        view, vis_mask = base.gen_obs_grid()
        size = base.agent_view_size
        agent = (int(base.agent_pos[0]), int(base.agent_pos[1]))
        return {
            # minigrid's get_frame(highlight=True): the grid with the cells seen highlighted
            "map": sheet.cells(
                base.grid, agent, base.agent_dir, highlight_mask(base, vis_mask), self.tile_size
            ),
            # minigrid's get_pov_render (its body): pixel for pixel the Simulator's
            # first_person_view() that carrt.bc.dataset trains on (tests/test_view.py)
            "view": sheet.cells(view, (size // 2, size - 1), 3, vis_mask, 8),
        }

    def status(self) -> dict[str, Any]:
        carried = self.base.carrying
        x, y = self._position()
        return {
            "found": len(self.found),
            "total": self.total,
            "unit": "positions",
            "details": [
                ["position", f"({x}, {y}), facing {_FACING[int(self.base.agent_dir)]}"],
                ["carrying", f"{carried.color} {carried.type}" if carried else "nothing"],
            ],
        }

    def save(self, actions: Sequence[int], label: str, demos_dir: Path) -> Saved:
        """A Minari dataset `<demos_dir>/<label>-<digest>`, loaded back, which replays it
        through carrt's Simulator and compares every stored observation (`save_named`)."""
        return save_named(self, actions, label, demos_dir, "carrt's Simulator")


# -- Atari ------------------------------------------------------------------------------------

# the joystick's directions, as the chord keys name them, and the ALE action's name for each
_DIRECTIONS = {"ArrowUp": "UP", "ArrowDown": "DOWN", "ArrowLeft": "LEFT", "ArrowRight": "RIGHT"}
_FIRE = " "


@dataclass
class _Step:
    """One state of the recording: the game's snapshot, the room it is in, why the episode
    ended there (or None) and the name of the action that reached it."""

    state: Any
    room: Any
    ended: str | None
    action: str


class AtariGame:
    """An ALE game through carrt's own `carrt.games.atari.AtariGame` (ALE's interface, as a
    planner plays it): a step is one of ALE's actions for 4 frames, an undo restores the
    state before the last step (the game contract's restore), and the dataset is carrt.demos'
    Atari demonstration, replayed through gymnasium's `env.step` before it counts as saved.

    The keys are a joystick: each arrow is a direction and Space is fire, and the action of a
    key press is what the keys held at that moment make (ALE names it: UP, UPRIGHT, RIGHTFIRE,
    UPRIGHTFIRE, ...); opposite arrows cancel, as a joystick cannot push both ways. N waits a
    step (NOOP). A held key repeats its action. A lost life goes on, as it does for the player;
    the episode ends at game over (or ALE's frame limit), as gymnasium's env ends it."""

    kind = "atari"
    frames_shown = (
        ("map", "the screen (210x160, shown with wide pixels)", 480, 315),
        ("view", "first person: the 56x56 window around the player the cloned policy reads"),
    )
    BINDINGS = (
        Binding(("ArrowUp",), -1, "↑", "up (a ladder, a rope)", chord=True),
        Binding(("ArrowDown",), -1, "↓", "down", chord=True),
        Binding(("ArrowLeft",), -1, "←", "left", chord=True),
        Binding(("ArrowRight",), -1, "→", "right", chord=True),
        Binding((_FIRE,), -1, "Space", "fire (Montezuma's Revenge: jump)", chord=True),
        Binding(("n", "N"), 0, "N", "no-op: let one step pass (NOOP)"),
    )
    notes = (
        ("↑ + →", "hold one arrow, press another: a diagonal (UPRIGHT, DOWNLEFT, ...)"),
        ("→ + Space", "hold arrows, press Space (or the reverse): RIGHTFIRE, UPRIGHTFIRE, ..."),
        ("held key", "repeats its action, one step (4 frames) a repeat"),
    )

    # what the train and run commands add for an Atari demonstration: the cloned network over
    # frames (conf/bc/cnn_atari.yaml, 18 outputs) and the hand weights over the 18 actions
    # (CA-RRT's fallback, conf/weights/atari.yaml)
    train_overrides = ("bc=cnn_atari",)
    run_extra = ("bc=cnn_atari", "weights=atari")

    def __init__(self, setup: dict[str, Any]):
        from carrt.demos.atari import check_recordable, make_game
        from carrt.games.cells import CellSpec

        self.setup = dict(setup)
        self.env_id = str(setup["env_id"])
        self.instance = int(setup["instance"])
        self.env_kwargs = dict(setup["env_kwargs"])
        sticky = float(self.env_kwargs.get("repeat_action_probability", 0.0))
        if sticky:
            raise ValueError(
                f"env.repeat_action_probability={sticky} is not valid for a recording: undo "
                "restores the state before a step, and the ALE state does not hold the last "
                "action that sticky actions repeat; choose 0.0"
            )
        check_recordable(self.env_id)
        cell = CellSpec.from_config(dict(setup["cell"]))
        self.game = make_game(self.env_id, self.instance, self.env_kwargs, cell)
        self.spec = self.game.spec
        self.names = self.game.action_names
        self.play([])

    def title(self) -> str:
        return f"{self.env_id}, seed {self.instance}"

    def bindings(self) -> Sequence[Binding]:
        return self.BINDINGS

    def action_name(self, key: str) -> str | None:
        """ALE's name of the action the held keys `key` make (`CHORD`-joined), or None."""
        if key in ("n", "N"):
            return "NOOP"
        held = set(key.split(CHORD))
        if not held or not held <= {*_DIRECTIONS, _FIRE}:
            return None
        push = {name for k, name in _DIRECTIONS.items() if k in held}

        def axis(*ways: str) -> str:  # one way along an axis, or none when both are pushed
            pushed = [w for w in ways if w in push]
            return pushed[0] if len(pushed) == 1 else ""

        name = axis("UP", "DOWN") + axis("RIGHT", "LEFT") + ("FIRE" if _FIRE in held else "")
        return name or "NOOP"

    def action_of(self, key: str) -> int | None:
        name = self.action_name(key)
        return self.names.index(name) if name in self.names else None

    def _room(self, ram: np.ndarray) -> Any:
        spec = self.spec
        if spec.room is None:
            return None
        if spec.level is not None:
            return (int(ram[spec.level]), int(ram[spec.room]))
        return int(ram[spec.room])

    def play(self, actions: Sequence[int]) -> None:
        from collections import Counter

        start = self.game.reset()
        self.history = [_Step(start, self._room(self.game.ale.getRAM()), None, "")]
        self._screen = 0  # the state whose screen the emulator holds (None: none of them)
        self.cells: Counter = Counter([self.game.cell(start)])
        self.rooms: Counter = Counter([self.history[0].room])
        for action in actions:
            self.step(action)

    def step(self, action: int) -> None:
        from carrt.demos.atari import ended

        if self.history[-1].ended is not None:
            raise ValueError(f"the episode has ended ({self.history[-1].ended})")
        self.game.restore(self.history[-1].state)  # a no-op unless an undo rendered again
        self.game.step(int(action))
        state = self.game.snapshot()
        terminated, truncated = ended(self.game.ale)
        why = "game over" if terminated else "ALE's frame limit" if truncated else None
        room = self._room(self.game.ale.getRAM())
        self.history.append(_Step(state, room, why, self.names[int(action)]))
        self._screen = len(self.history) - 1
        self.cells[self.game.cell(state)] += 1
        self.rooms[room] += 1

    def undo(self, actions: Sequence[int]) -> None:
        if len(self.history) - 2 != len(actions):
            self.play(actions)  # not this game's last step: play the steps left again
            return
        gone = self.history.pop()
        for counter, key in ((self.cells, self.game.cell(gone.state)), (self.rooms, gone.room)):
            counter[key] -= 1
            if not counter[key]:
                del counter[key]
        self.game.restore(self.history[-1].state)
        self._screen = None

    def ended(self) -> str | None:
        return self.history[-1].ended

    def frames(self) -> dict[str, np.ndarray]:
        """The screen and the view of the current state, as RGB arrays (the page takes them as
        raw pixels: no image to encode here or to decode there). ALE's restore does not
        restore the screen, so after an undo or a resume the screen is drawn again, by the
        step to the state from the one before."""
        k = len(self.history) - 1
        if self._screen != k:
            if k == 0:
                self.game.reset()
            else:
                self.game.restore(self.history[k - 1].state)
                self.game.step(self.names.index(self.history[k].action))
            self.game.restore(self.history[k].state)
            self._screen = k
        return {"map": self.game.frame(), "view": self.game.first_person_view()}

    def status(self) -> dict[str, Any]:
        state, spec = self.history[-1].state, self.spec
        ram = self.game.ale.getRAM()
        steps = len(self.history) - 1
        details = [["frames", str(steps * self.game.frameskip)]]
        if spec.room is not None:
            details.append(["rooms found", str(len(self.rooms))])
        details += [
            ["score", f"{state[4]:g}"],
            ["lives", str(state[5])],
        ]
        if spec.has_position:
            where = [f"x {int(ram[spec.x])}" if spec.x is not None else "", f"y {int(ram[spec.y])}"]
            if spec.room is not None:
                room = self.history[-1].room
                level = f"level {room[0]}, room {room[1]}" if isinstance(room, tuple) else ""
                where.insert(0, level or f"room {room}")
            details.append(["position", ", ".join(w for w in where if w)])
        details.append(["last action", self.history[-1].action or "none yet"])
        return {
            "found": len(self.cells),
            "total": None,  # an Atari game cannot say which cells are reachable
            "unit": f"cells ({self.game.cell_spec.name})",
            "details": details,
        }

    def save(self, actions: Sequence[int], label: str, demos_dir: Path) -> Saved:
        """The Minari dataset `<demos_dir>/<label>-<digest>` (carrt.demos.atari), named by its
        content as minigrid's are, then loaded back, which replays it through gymnasium's
        `env.step` and compares its RAM, screens, views, positions, lives, rewards and end."""
        return save_named(self, actions, label, demos_dir, "gymnasium's env.step")


def demonstration(game: Any, actions: Sequence[int], name: str = ""):
    """The tester's recording of `game` (a minigrid or an Atari game: its env, instance and env
    keywords) as a `carrt.demos.Demonstration` of `actions`, by a person."""
    from carrt.demos import Demonstration

    return Demonstration(
        env_id=game.env_id,
        instance=game.instance,
        actions=tuple(int(a) for a in actions),
        source="human",
        env_kwargs=dict(game.env_kwargs),
        name=name,
    )


def save_named(game: Any, actions: Sequence[int], label: str, demos_dir: Path, by: str) -> Saved:
    """`game`'s demonstration of `actions` as the dataset `<demos_dir>/<label>-<digest>`,
    named by its content as a cloned policy's checkpoint is (the same digest of env, instance,
    kwargs and actions), then loaded back, which replays it (`by`) and compares every stored
    observation. The same recording saved twice is the same dataset, kept; nothing is ever
    overwritten."""
    from carrt.bc.checkpoint import demo_digest
    from carrt.demos import load_demo, save_demo

    if not actions:
        raise ValueError("no step was taken: a demonstration needs at least one action")
    demo = demonstration(game, actions)
    path = Path(demos_dir) / f"{label}-{demo_digest(demo)[:12]}"
    if path.exists():
        note = f"{path} already held this recording: kept, not written again"
    else:
        # absolute: Minari joins a relative MINARI_DATASETS_PATH onto itself
        save_demo(demonstration(game, actions, name=path.name), path.resolve())
        note = f"wrote {path}"
    loaded = load_demo(str(path), env_id=game.env_id, instance=game.instance, verify=True)
    if loaded.actions != demo.actions:  # a foreign dir under our name: never overwritten
        raise FileExistsError(
            f"{path} holds another demonstration ({len(loaded.actions)} actions, not this "
            f"recording's {len(demo.actions)}): move it away and finish again"
        )
    overrides = demo_overrides(path, game.env_id, game.instance)
    run = " ".join(
        [
            "python -m carrt.run planner=ca_rrt",
            *game.setup.get("run_overrides", []),
            *getattr(game, "run_extra", ()),
        ]
    )
    train = " ".join(["python -m carrt.train", *getattr(game, "train_overrides", ())])
    commands = {
        "train": f"{train} {overrides}",
        "run": f"{run} {overrides}",
    }
    return Saved(path, commands, f"{note}; it replays exactly through {by} ({len(actions)} steps)")


GAMES: dict[str, type] = {"minigrid": MinigridGame, "atari": AtariGame}


def make_game(kind: str, setup: dict[str, Any]) -> Game:
    if kind not in GAMES:
        raise ValueError(f"game {kind!r} has no recorder: the games are {', '.join(GAMES)}")
    return GAMES[kind](setup)
