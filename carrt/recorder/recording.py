"""One recording: a game, its journal, the page that owns it, and the messages that change it.

Apart from HTTP: the server hands each message's name and body here and sends back what comes
out (a state, or a refusal with its status). Every message is checked whole before anything
changes, so a refused one changes nothing, in memory or on disk.

A state holds its pixels (the frames sent as pixels, the new tiles) as `Pixels`, which each
transport encodes its own way: `as_json` for the HTTP routes (base64 pixels, tiles as PNG
images), `as_binary` for the page's websocket (a JSON head, then the raw pixels it points
into: nothing to encode on the server, nothing to decode as an image in the page).

Messages (JSON objects; `step` is how many steps the page has shown, so that a message sent
twice, or from a page that missed a step, is refused instead of played again):

    start   {"session": null | "<id>"}      claim the recording (or rejoin it with its id)
    key     {"session", "key", "step"}      a key press: the game's binding for `key`
    undo    {"session", "step"}             take back the last step
    finish  {"session", "step"}             save the dataset; the recording is over
"""

from __future__ import annotations

import base64
import json
import secrets
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from carrt.recorder.games import CHORD, Game, Saved, Tiled, png
from carrt.recorder.journal import Journal

MAX_BODY = 4096
# each message's fields and the types they take (bool is refused where an int is meant)
MESSAGES: dict[str, dict[str, tuple[type, ...]]] = {
    "start": {"session": (str, type(None))},
    "key": {"session": (str,), "key": (str,), "step": (int,)},
    "undo": {"session": (str,), "step": (int,)},
    "finish": {"session": (str,), "step": (int,)},
}


class Refused(Exception):
    status = 409

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message


class BadMessage(Refused):
    """Malformed or unknown: 400."""

    status = 400


class Conflict(Refused):
    """Well formed, but not now: another page's recording, a stale step, a finished one."""

    status = 409


def _type_names(types: tuple[type, ...]) -> str:
    names = {str: "a string", int: "an integer", type(None): "null"}
    return " or ".join(names[t] for t in types)


def parse(name: str, body: bytes) -> dict[str, Any]:
    """The message `name` with this body, checked field by field; BadMessage names what is
    wrong."""
    if name not in MESSAGES:
        raise BadMessage(f"unknown message {name!r}: the messages are {', '.join(MESSAGES)}")
    if len(body) > MAX_BODY:
        raise BadMessage(f"the {name} message is {len(body)} bytes, more than {MAX_BODY}")
    try:
        message = json.loads(body)
    except ValueError as e:
        raise BadMessage(f"the {name} message is not JSON: {e}") from None
    fields = MESSAGES[name]
    if not isinstance(message, dict):
        raise BadMessage(f"the {name} message must be a JSON object with {', '.join(fields)}")
    unknown = sorted(set(message) - set(fields))
    missing = [f for f in fields if f not in message]
    if unknown or missing:
        parts = ([f"unknown fields {unknown}"] if unknown else []) + (
            [f"missing fields {missing}"] if missing else []
        )
        raise BadMessage(
            f"the {name} message has {' and '.join(parts)}: it takes {', '.join(fields)}"
        )
    for field, types in fields.items():
        value = message[field]
        if type(value) not in types:  # exact: True is not the integer 1 here
            raise BadMessage(
                f"{name}.{field} must be {_type_names(types)}, not {json.dumps(value)}"
            )
    return message


def data_url(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode()


@dataclass(frozen=True)
class Pixels:
    """An RGB image as raw bytes, row by row, three a pixel."""

    width: int
    height: int
    rgb: bytes

    @classmethod
    def of(cls, image: np.ndarray) -> Pixels:
        height, width = image.shape[:2]
        return cls(width, height, np.ascontiguousarray(image, dtype=np.uint8).tobytes())

    def array(self) -> np.ndarray:
        return np.frombuffer(self.rgb, dtype=np.uint8).reshape(self.height, self.width, 3)


def as_json(state: dict[str, Any]) -> dict[str, Any]:
    """A state as the HTTP routes send it: a frame's pixels in base64, a tile as a PNG."""
    frames = {
        name: {"rgb": base64.b64encode(f.rgb).decode(), "width": f.width, "height": f.height}
        if isinstance(f, Pixels)
        else f
        for name, f in state["frames"].items()
    }
    tiles = {i: data_url(png(t.array())) for i, t in state["tiles"].items()}
    return {**state, "frames": frames, "tiles": tiles}


def as_binary(head: dict[str, Any], state: dict[str, Any] | None = None) -> bytes:
    """`head` and the state as the websocket sends them, one binary message: the length of
    the JSON head (4 bytes, little-endian), the head, then the pixels, each `Pixels` of the
    state standing in the head as {"pixels": its offset after the head, "width", "height"}."""
    blobs: list[bytes] = []
    offset = 0

    def place(p: Pixels) -> dict[str, int]:
        nonlocal offset
        blobs.append(p.rgb)
        at, offset = offset, offset + len(p.rgb)
        return {"pixels": at, "width": p.width, "height": p.height}

    if state is not None:
        frames = {
            name: place(f) if isinstance(f, Pixels) else f for name, f in state["frames"].items()
        }
        tiles = {i: place(t) for i, t in state["tiles"].items()}
        head = {**head, **state, "frames": frames, "tiles": tiles}
    encoded = json.dumps(head, separators=(",", ":")).encode()
    return b"".join([struct.pack("<I", len(encoded)), encoded, *blobs])


class Recording:
    def __init__(self, game: Game, journal: Journal, label: str, demos_dir: Path):
        self.game, self.journal = game, journal
        self.label, self.demos_dir = label, Path(demos_dir)
        self.session: str | None = None
        self.saved: Saved | None = None
        self.tiles_sent = 0  # the page holds the game's tiles up to here
        game.play(journal.actions)

    @property
    def steps(self) -> int:
        return len(self.journal.actions)

    # -- messages ---------------------------------------------------------------------------------

    def handle(self, name: str, body: bytes) -> dict[str, Any]:
        message = parse(name, body)
        if name == "start":
            return self.start(message["session"])
        self._check(message)
        return getattr(self, name)(message)

    def start(self, session: str | None) -> dict[str, Any]:
        if self.saved is not None:
            raise Conflict(f"this recording is finished: its dataset is {self.saved.path}")
        if self.session is None:
            self.session = secrets.token_urlsafe(16)
        elif session != self.session:
            raise Conflict(
                "this server already records for another page: one recording per server. "
                "Go back to that page (the same browser rejoins it), or stop this recorder "
                "(Ctrl-C in its terminal) and continue in this browser with `python -m "
                f"carrt.record --resume {self.journal.path}`"
            )
        return {"session": self.session, **self.state(full=True, page=True)}

    def _check(self, message: dict[str, Any]) -> None:
        if self.saved is not None:
            raise Conflict(f"this recording is finished: its dataset is {self.saved.path}")
        if self.session is None or message["session"] != self.session:
            raise Conflict(
                "this message is not from the page that records here (one recording per "
                "server): send start first, or go back to that page"
            )
        if message["step"] != self.steps:
            raise Conflict(
                f"the page has shown {message['step']} steps, the recording holds {self.steps}: "
                "reload the page"
            )

    def key(self, message: dict[str, Any]) -> dict[str, Any]:
        action = self.game.action_of(message["key"])
        if action is None:
            keys = [k for b in self.game.bindings() for k in b.keys]
            chords = [k for b in self.game.bindings() if b.chord for k in b.keys]
            held = (
                f", and the chord keys {chords} held together, joined by {CHORD!r}"
                if chords
                else ""
            )
            raise BadMessage(f"key {message['key']!r} plays no action: the keys are {keys}{held}")
        ended = self.game.ended()
        if ended is not None:
            raise Conflict(f"the episode has ended ({ended}): undo the last step, or finish")
        self.journal.step(action)  # on disk before the game moves or the page hears of it
        self.game.step(action)
        return self.state(page=True)

    def undo(self, message: dict[str, Any]) -> dict[str, Any]:
        if not self.steps:
            raise Conflict("there is no step to undo")
        self.journal.undo()
        self.game.undo(self.journal.actions)
        return self.state(page=True)

    def finish(self, message: dict[str, Any] | None = None) -> dict[str, Any]:
        if not self.steps:
            raise Conflict("no step was taken yet: a demonstration needs at least one action")
        self.saved = self.game.save(self.journal.actions, self.label, self.demos_dir)
        self.journal.finish(str(self.saved.path))
        return self.state(page=True)

    # -- what the page shows ----------------------------------------------------------------------

    def frames(self, full: bool, page: bool) -> dict[str, Any]:
        """The frames as the page takes them, with the tiles it does not hold yet (all of
        them when `full`); `page`: this goes to the recording's page, which then holds them."""
        frames: dict[str, Any] = {}
        for name, frame in self.game.frames().items():
            if isinstance(frame, Tiled):
                frames[name] = {
                    "width": frame.width,
                    "height": frame.height,
                    "size": frame.size,
                    "cells": frame.cells,
                }
            elif isinstance(frame, np.ndarray):  # raw RGB pixels, drawn into a canvas
                frames[name] = Pixels.of(frame)
            else:
                frames[name] = {"png": data_url(frame)}
        tiles = getattr(self.game, "tiles", [])
        first = 0 if full else self.tiles_sent
        new = {str(i): Pixels.of(tiles[i]) for i in range(first, len(tiles))}
        if page:
            self.tiles_sent = len(tiles)
        return {"frames": frames, "tiles": new}

    def state(self, full: bool = False, page: bool = False) -> dict[str, Any]:
        """What the page shows (its pixels as `Pixels`: `as_json` or `as_binary` encode it);
        `page`: the answer goes to the recording's page."""
        state: dict[str, Any] = {
            "steps": self.steps,
            "ended": self.game.ended(),
            "status": self.game.status(),
            **self.frames(full, page),
            "finished": None,
        }
        if self.saved is not None:
            state["finished"] = {
                "path": str(self.saved.path),
                "commands": self.saved.commands,
                "note": self.saved.note,
            }
        if full:
            state.update(
                title=self.game.title(),
                journal=str(self.journal.path),
                frames_shown=[list(f) for f in self.game.frames_shown],
                bindings=[
                    {"keys": list(b.keys), "label": b.label, "what": b.what, "chord": b.chord}
                    for b in self.game.bindings()
                ],
                notes=[list(n) for n in getattr(self.game, "notes", ())],
            )
        return state
