"""A recording's journal: every step on disk before the page hears it was taken.

One JSON object a line (JSON Lines), appended and fsynced one at a time:

    {"format": "carrt.record.journal/1", "game": "minigrid", "setup": {...}, "label": ..., ...}
    {"step": 1, "action": 2}
    {"step": 2, "action": 1}
    {"undo": 2}
    {"finished": "outputs/demos/dual_hallway_1000000-3f2a9c0d1e4b"}

The first line, the header, holds what rebuilds the game (`setup`: for minigrid the env id,
instance and kwargs) and where the dataset goes; then a line per step (`step` is the number of
steps after it), per undo (of the step it names) and, once, the dataset it became. The server
answers a key press only after its line is on disk, so a killed server, a crash or a closed tab
loses no step the page showed. A crash in the middle of a write leaves at most one partial last
line, of a step the page was never told about: reading drops it (and says so), and the next
append starts on a fresh line, so the file stays valid JSON Lines.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from filelock import FileLock, Timeout

FORMAT = "carrt.record.journal/1"
SUFFIX = ".jsonl"


class JournalError(ValueError):
    """A journal that cannot be read or continued: the message names the file and the line."""


def hold(path: str | os.PathLike) -> FileLock:
    """Make this process the journal's only writer while it keeps the lock returned (a second
    recorder on the same journal is refused). The lock is the OS's, on `<journal>.lock`: a
    killed process holds it no longer."""
    lock = FileLock(str(path) + ".lock", timeout=0)
    try:
        lock.acquire()
    except Timeout:
        raise JournalError(
            f"{path} is in use by another recorder: stop that one first (or finish the "
            "recording on its page)"
        ) from None
    return lock


def _fsync_dir(path: Path) -> None:
    # a new file's name is durable only once its dir is synced (POSIX)
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@dataclass
class Journal:
    path: Path
    header: dict[str, Any]
    actions: list[int] = field(default_factory=list)
    finished: str | None = None
    # lines dropped when read: a partial last line a crash left
    dropped: int = 0

    # -- writing ----------------------------------------------------------------------------------

    @classmethod
    def create(cls, path: str | os.PathLike, header: dict[str, Any]) -> Journal:
        """A new journal at `path`, its header on disk; an existing file is never touched."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        header = {"format": FORMAT, **header}
        with open(path, "x") as f:  # exclusive: never overwrite another recording's journal
            f.write(json.dumps(header, sort_keys=True) + "\n")
            f.flush()
            os.fsync(f.fileno())
        _fsync_dir(path.parent)
        return cls(path, header)

    @classmethod
    def create_unique(cls, directory: Path, stem: str, header: dict[str, Any]) -> Journal:
        """A new journal `<directory>/<stem>[-k].jsonl`, the first such name that is free."""
        for k in range(1000):
            path = directory / f"{stem}{'' if k == 0 else f'-{k}'}{SUFFIX}"
            try:
                return cls.create(path, header)
            except FileExistsError:
                continue
        raise JournalError(f"no free journal name {stem}-<k>{SUFFIX} left in {directory}")

    def _append(self, entry: dict[str, Any]) -> None:
        line = json.dumps(entry, sort_keys=True) + "\n"
        with open(self.path, "a") as f:
            f.write(line)
            f.flush()
            os.fsync(f.fileno())

    def step(self, action: int) -> None:
        """Journal one action, taken as step len(actions) + 1."""
        self._append({"step": len(self.actions) + 1, "action": int(action)})
        self.actions.append(int(action))

    def undo(self) -> int:
        """Journal the undo of the last step; returns its action."""
        if not self.actions:
            raise JournalError(f"{self.path}: there is no step to undo")
        self._append({"undo": len(self.actions)})
        return self.actions.pop()

    def finish(self, dataset: str) -> None:
        self._append({"finished": str(dataset)})
        self.finished = str(dataset)

    # -- reading ----------------------------------------------------------------------------------

    @classmethod
    def open(cls, path: str | os.PathLike) -> Journal:
        """Read a journal back: its header, the actions it holds now (undos applied) and the
        dataset it was finished into, if any. A partial last line (a crash mid-write) is dropped
        and the file cut back to its last whole line, so that appends continue it cleanly."""
        path = Path(path)
        try:
            raw = path.read_bytes()
        except FileNotFoundError:
            raise JournalError(
                f"no journal at {path}: give the .jsonl file the recorder printed when it started"
            ) from None
        except OSError as e:
            raise JournalError(f"cannot read the journal {path}: {e}") from None
        lines = raw.split(b"\n")
        partial = lines.pop()  # after the last newline: b"" unless a write was cut short
        entries = []
        for number, line in enumerate(lines, start=1):
            try:
                entries.append(json.loads(line))
            except ValueError as e:
                where = f"{path}, line {number}"
                raise JournalError(f"{where}, is not JSON ({e}): {line[:80]!r}") from None
        if not entries or not isinstance(entries[0], dict) or entries[0].get("format") != FORMAT:
            raise JournalError(
                f"{path} is not a carrt recording journal: its first line is not a header of "
                f"format {FORMAT!r}"
            )
        journal = cls(path, entries[0])
        for number, entry in enumerate(entries[1:], start=2):
            journal._replay(entry, number)
        if partial:
            journal.dropped = 1
            with open(path, "r+b") as f:  # cut the partial line: appends start a fresh one
                f.truncate(len(raw) - len(partial))
                os.fsync(f.fileno())
        return journal

    def _replay(self, entry: Any, number: int) -> None:
        where = f"{self.path}, line {number}"
        if self.finished is not None:
            raise JournalError(f"{where}: an entry after the journal was finished: {entry!r}")
        if not isinstance(entry, dict) or len(entry) not in (1, 2):
            raise JournalError(f"{where}: not a journal entry: {entry!r}")
        if set(entry) == {"step", "action"}:
            step, action = entry["step"], entry["action"]
            if step != len(self.actions) + 1 or type(action) is not int:
                raise JournalError(
                    f"{where}: step {step!r} (action {action!r}) does not follow the "
                    f"{len(self.actions)} steps before it"
                )
            self.actions.append(action)
        elif set(entry) == {"undo"}:
            if entry["undo"] != len(self.actions) or not self.actions:
                raise JournalError(
                    f"{where}: undo of step {entry['undo']!r}, but the journal holds "
                    f"{len(self.actions)} steps"
                )
            self.actions.pop()
        elif set(entry) == {"finished"}:
            self.finished = str(entry["finished"])
        else:
            raise JournalError(
                f"{where}: unknown entry {entry!r} (entries are step/action, undo, finished)"
            )
