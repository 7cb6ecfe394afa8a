"""`python -m carrt.record --web | --resume JOURNAL | --finish JOURNAL`: carrt.record's browser
side (carrt/record.py parses the command line and hands it here)."""

from __future__ import annotations

import re
import shlex
import sys
import time
from importlib.util import find_spec
from pathlib import Path
from typing import Any

from carrt.recorder.games import make_game
from carrt.recorder.journal import Journal, JournalError, hold
from carrt.recorder.recording import Recording
from carrt.recorder.server import bind, serve, url

EXIT_USAGE = 2
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")
# a recording's label names its dataset dir and Minari's dataset id: Minari's name syntax
LABEL = re.compile(r"[-_\w]+")
# what of the recorder's overrides a run on the same game repeats (its env, rules and cell)
RUN_GROUPS = ("env", "rules", "cell")


class UsageError(ValueError):
    pass


# the locks of the journals this process writes, kept until it exits
_HELD: list = []


def _parsed(overrides: list[str]) -> list[Any]:
    from hydra.core.override_parser.overrides_parser import OverridesParser

    return OverridesParser.create().parse_overrides(overrides)


def game_of(env) -> str:
    """The game family of an env config: an Atari game's has a `game` key (its schema's, as
    `carrt.run.is_game` reads it), a minigrid map's none."""
    return "atari" if "game" in env else "minigrid"


def label_of(cfg, overrides: list[str], instance: int) -> str:
    """`demo.name` when the command line gives it, else <env>_<instance> (an Atari game's:
    <Game>_<instance>)."""
    given = [o for o in _parsed(overrides) if o.key_or_group == "demo.name"]
    name = cfg.env.name
    if game_of(cfg.env) == "atari":
        name = str(cfg.env.id).removeprefix("ALE/").removesuffix("-v5")
    label = str(cfg.demo.name) if given else f"{name}_{instance}"
    if not LABEL.fullmatch(label):
        raise UsageError(
            f"demo.name={label!r} is not a recording name: it names the dataset dir under "
            f"demos_dir={cfg.demos_dir}, so it takes letters, digits, '-' and '_' only"
        )
    return label


def run_overrides(overrides: list[str]) -> list[str]:
    return [o.input_line for o in _parsed(overrides) if o.key_or_group.split(".")[0] in RUN_GROUPS]


def _resume_hint(journal: Path) -> str:
    return (
        f"continue it with `python -m carrt.record --resume {shlex.quote(str(journal))}`, or save "
        f"it as it is with `python -m carrt.record --finish {shlex.quote(str(journal))}`"
    )


def new_recording(overrides: list[str]) -> tuple[Any, dict[str, Any]]:
    """The game and journal header of a recording the overrides describe (nothing written)."""
    from omegaconf import OmegaConf

    from carrt.checks import integer
    from carrt.recorder.config import compose_config

    try:
        cfg = compose_config(overrides)
    except Exception as e:  # Hydra's override and composition errors
        raise UsageError(str(e)) from None
    instance = integer("instance", cfg.instance, minimum=0)
    if cfg.out is not None:
        raise UsageError(
            f"out={cfg.out} is the keyboard recorder's: the browser recorder names its dataset "
            f"by its content, <demos_dir>/<demo.name>-<digest> (demos_dir={cfg.demos_dir}); "
            "drop out=, and set demo.name=<name> for the name"
        )
    label = label_of(cfg, overrides, instance)
    kind = game_of(cfg.env)
    setup = {
        "env": str(cfg.env.name),
        "env_id": str(cfg.env.id),
        "instance": instance,
        "env_kwargs": OmegaConf.to_container(cfg.env.kwargs, resolve=True),
        "tile_size": integer("map_tile_size", cfg.map_tile_size, minimum=1),
        "run_overrides": run_overrides(overrides),
    }
    if kind == "atari":
        from carrt.demos.atari import env_kwargs_of

        env = OmegaConf.to_container(cfg.env, resolve=True)
        # gymnasium's keywords (the dataset's env_kwargs) and the cell the page counts
        setup.update(
            env_kwargs=env_kwargs_of(env),
            cell=OmegaConf.to_container(cfg.cell, resolve=True),
        )
        del setup["tile_size"]
    game = make_game(kind, setup)
    header = {
        "game": kind,
        "setup": setup,
        "label": label,
        "demos_dir": str(cfg.demos_dir),
        "overrides": list(overrides),
        "created": time.strftime("%Y-%m-%d %H:%M:%S"),
    }
    return game, header


def open_journal(path: str, overrides: list[str], flag: str) -> tuple[Journal, Any]:
    if overrides:
        raise UsageError(
            f"{flag} takes a journal and no overrides (got {' '.join(overrides)}): the journal "
            "holds its recording's settings"
        )
    if not Path(path).is_file():
        raise JournalError(
            f"no journal at {path}: give the .jsonl file the recorder printed when it started"
        )
    _HELD.append(hold(path))  # before reading: a journal being written is not read
    journal = Journal.open(path)
    if journal.dropped:
        print(
            f"carrt.record: {path} ended in a partial line, a step whose answer never reached "
            "the page: dropped",
            file=sys.stderr,
        )
    header = journal.header
    missing = [k for k in ("game", "setup", "label", "demos_dir") if k not in header]
    if missing:
        raise JournalError(f"{path}: its header lacks {missing}: it is not a recorder's journal")
    return journal, make_game(str(header["game"]), dict(header["setup"]))


def print_saved(recording: Recording) -> None:
    saved = recording.saved
    print(f"carrt.record: {saved.note}. The dataset: {saved.path}")
    print(f"  train on it:        {saved.commands['train']}")
    print(f"  run CA-RRT with it: {saved.commands['run']}")


def finish(journal_path: str, overrides: list[str]) -> int:
    journal, game = open_journal(journal_path, overrides, "--finish")
    header = journal.header
    recording = Recording(game, journal, header["label"], Path(header["demos_dir"]))
    was = journal.finished
    try:
        recording.saved = game.save(journal.actions, recording.label, recording.demos_dir)
    except (ValueError, OSError) as e:  # no step, a foreign dir under its name, a failed write
        print(f"carrt.record: cannot finish {journal_path}: {e}", file=sys.stderr)
        return 1
    if was is None:
        journal.finish(str(recording.saved.path))
    print_saved(recording)
    return 0


def main(ns, overrides: list[str]) -> int:
    try:
        return _main(ns, overrides)
    finally:  # the journals' locks go with the command (they would with its process)
        while _HELD:
            _HELD.pop().release()


def _main(ns, overrides: list[str]) -> int:
    try:
        if ns.finish is not None:
            if ns.resume is not None:
                raise UsageError("--finish and --resume are two ways to end one journal: give one")
            return finish(ns.finish, overrides)
        host = ns.host if ns.host is not None else "127.0.0.1"
        port = ns.port if ns.port is not None else 0
        if not 0 <= port <= 65535:
            raise UsageError(f"--port {port} is not a port: give 1-65535, or 0 for a free one")
        if find_spec("wsproto") is None:  # uvicorn's websocket, which the page talks over
            raise UsageError(
                "the browser recorder needs wsproto, one of carrt's dependencies "
                "(pyproject.toml): `make setup` installs them, or `pip install wsproto`"
            )
        if ns.resume is not None:
            journal, game = open_journal(ns.resume, overrides, "--resume")
            if journal.finished is not None:
                raise UsageError(
                    f"{ns.resume} is finished: its dataset is {journal.finished}. A new recording "
                    "is `python -m carrt.record --web ...`"
                )
            header = journal.header
        else:
            game, header = new_recording(overrides)
            journal = None
        try:
            sock = bind(host, port)  # before the journal: a port in use writes nothing
        except OSError as e:
            raise UsageError(
                f"cannot listen on {host}:{port} ({e.strerror or e}): choose another --port, "
                "or leave it out for a free one"
            ) from None
        if journal is None:
            # <label>.jsonl, or <label>-1.jsonl, ...: short to type for --resume
            where = Path(header["demos_dir"]) / "journals"
            journal = Journal.create_unique(where, header["label"], header)
            _HELD.append(hold(journal.path))
    except (UsageError, JournalError, ValueError) as e:
        print(f"carrt.record: {e}", file=sys.stderr)
        return EXIT_USAGE

    import secrets

    token = secrets.token_urlsafe(24)
    recording = Recording(game, journal, header["label"], Path(header["demos_dir"]))
    if host not in LOCAL_HOSTS:
        print(
            f"carrt.record: warning: serving on {host}, not on this machine's loopback only: "
            "whoever can reach that address and learns the URL can play and finish this "
            "recording, and the page travels unencrypted (plain HTTP)",
            file=sys.stderr,
        )
    resumed = f", resumed at step {recording.steps}" if ns.resume is not None else ""
    print(f"carrt.record: recording {game.title()} in the browser{resumed}")
    print(f"  open: {url(host, sock.getsockname()[1], token)}")
    print(f"  journal: {journal.path} (every step, as it is taken)")
    print(f"  if the recorder stops before Finish, {_resume_hint(journal.path)}", flush=True)
    try:
        serve(recording, sock, token)
    except KeyboardInterrupt:
        pass
    if recording.saved is None:
        print(
            f"carrt.record: stopped before Finish: {recording.steps} steps are in "
            f"{journal.path}; {_resume_hint(journal.path)}"
        )
        return 1
    print_saved(recording)
    return 0
