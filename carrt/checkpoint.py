"""Long runs survive interruption: a run's search saved now and then into its run dir, and a rerun
of the same job resumed from the last save, to the record an uninterrupted run gives.

A 10M-frame run of an Atari game takes tens of minutes, and on a cluster it meets preemption.
So a planner whose loop can resume (`resumable(problem)`, and a `checkpoint=` in its `explore`:
the RRT loop, on every game, and Go-Explore's loop on a game beyond minigrid) asks its
`Checkpoint` at every boundary of its loop (an RRT's block of iterations, a Go-Explore batch)
whether a save is `due`, and if so hands it its whole search: the tree or the archive, the
discoveries, the iteration, the random generator's state, and what the game, the problem and the
prior hold of the run (each one's `run_state()`, put back by `resume(state)`).

- **When:** every `checkpoint_every_s` seconds of the run (conf/config.yaml; null never), and at
  once on a signal: SIGTERM (Slurm's preemption, `kill`), SIGINT (Ctrl-C) and SIGUSR2
  (submitit's warning before a job's time limit). After a signal's save the run stops with
  `Interrupted`; `python -m carrt.run` then says how to resume and exits 128 + the signal.
  Signals are taken where a run is its process's own (a single run, a Slurm task); in the
  local launcher's workers Ctrl-C stops a worker at once, as it always has, and its run
  resumes from its last periodic save.
- **Where:** `checkpoint.pkl` in the run dir, written atomically (a temporary file renamed), so
  that a kill mid-save leaves the save before it. A record's completion removes it.
- **What a rerun resumes:** the save of the same config and code (its hash and `carrt.provenance`'s
  trees). A save of other code is left out, saying so, and the run starts over: a record names
  the code that made it, and a resumed one was made by both.
- **What is not saved:** the run's set-up, which the rerun builds again the same (the game
  itself, the problem, the planner, the cell function's shared slot): pickled by name and
  replaced by the rerun's own (`externals`). A state's parents are saved before it
  (`lineage`), so that pickling a long path is never a deep recursion.
- **Determinism:** a save reads the search and changes nothing in it; the resumed loop starts at
  the boundary the save was taken at, with the generator where it was. So a resumed run's record
  is the uninterrupted run's, but for its wall time (the sum of its parts) and peak memory
  (tests/test_checkpoint.py kills runs mid-way and compares).
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
import threading
import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

FILE = "checkpoint.pkl"
FORMAT = 1
# the signals that ask for a save, then a stop
SIGNALS = tuple(
    getattr(signal, name) for name in ("SIGTERM", "SIGINT", "SIGUSR2") if hasattr(signal, name)
)
# False in a process whose signals its launcher handles (the local launcher's workers)
_TAKES_SIGNALS = [True]


def leave_signals_to_the_launcher() -> None:
    """In a launcher's worker: a run there takes no signal (the launcher stops its workers)."""
    _TAKES_SIGNALS[0] = False


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal after saving its search: a KeyboardInterrupt, so that a sweep
    stops on it as on Ctrl-C, and no `except Exception` of a job takes it for its failure."""

    def __init__(self, signum: int, iteration: int, path: Path):
        self.signum, self.iteration, self.path = signum, iteration, path
        name = signal.Signals(signum).name
        super().__init__(f"stopped by {name} at iteration {iteration:,}; its search is in {path}")


class _Pickler(pickle.Pickler):
    def __init__(self, file, externals: dict[str, Any]):
        super().__init__(file, protocol=pickle.HIGHEST_PROTOCOL)
        self._names = {id(obj): name for name, obj in externals.items() if obj is not None}

    def persistent_id(self, obj: Any) -> str | None:
        return self._names.get(id(obj))


class _Unpickler(pickle.Unpickler):
    def __init__(self, file, externals: dict[str, Any]):
        super().__init__(file)
        self._externals = externals

    def persistent_load(self, name: str) -> Any:
        if name not in self._externals:
            raise pickle.UnpicklingError(f"the save refers to {name!r}, which this run lacks")
        return self._externals[name]


def lineage(states: Iterable[Any], parent_of) -> list[Any]:
    """`states` and every state they were stepped from (`parent_of(state)`, None at the start),
    each after its parent: pickled first, so that pickling a state never follows a long chain
    of parents."""
    order: list[Any] = []
    placed: set[int] = set()
    for state in states:
        chain = []
        while state is not None and id(state) not in placed:
            placed.add(id(state))
            chain.append(state)
            state = parent_of(state)
        order.extend(reversed(chain))
    return order


class Checkpoint:
    """A run's saves (module docstring): `load` the last, ask `due`, `save`, `remove`."""

    def __init__(
        self, path: Path, identity: dict[str, Any], every_s: float | None, say=None
    ) -> None:
        if every_s is not None and (isinstance(every_s, bool) or float(every_s) < 0):
            raise ValueError(
                f"checkpoint_every_s={every_s!r} is not valid: give the seconds between a long "
                "run's saves (0 or more; 0 saves at every boundary of its loop), or null for none"
            )
        self.path = Path(path)
        self.identity = dict(identity)
        self.every_s = None if every_s is None else float(every_s)
        self.requested: int | None = None  # the signal that asked for a save
        self.saves = 0
        self.resumed_at: int | None = None  # the iteration a resumed run went on from
        self.wall_before = 0.0  # the wall time of the run's parts before this one
        self._say = say if say is not None else (lambda line: print(line, file=sys.stderr))
        self._started = self._last = time.monotonic()

    # -- resuming ----------------------------------------------------------------------------

    def load(self, externals: dict[str, Any]) -> dict[str, Any] | None:
        """The last save's search, if there is one of this config and code; else None."""
        if not self.path.exists():
            return None
        try:
            with open(self.path, "rb") as f:
                meta = pickle.load(f)
                if meta.get("identity") != self.identity or meta.get("format") != FORMAT:
                    self._say(
                        f"carrt.run: {self.path} was saved by another config or code; it is "
                        "left out and the run starts over"
                    )
                    return None
                search = _Unpickler(f, externals).load()
        except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError) as e:
            self._say(f"carrt.run: {self.path} cannot be read ({e}); the run starts over")
            return None
        self.resumed_at = meta["iteration"]
        self.wall_before = meta["wall_s"]
        self._say(f"carrt.run: resuming from {self.path}, saved at iteration {meta['iteration']:,}")
        return search

    # -- saving ------------------------------------------------------------------------------

    def due(self) -> bool:
        """Whether the loop should save now: a signal asked, or the interval has passed."""
        if self.requested is not None:
            return True
        return self.every_s is not None and time.monotonic() - self._last >= self.every_s

    def save(self, iteration: int, search: dict[str, Any], externals: dict[str, Any]) -> None:
        """Write `search` (the loop's state at `iteration`) atomically; then, if a signal asked
        for it, stop the run (`Interrupted`)."""
        meta = {
            "format": FORMAT,
            "identity": self.identity,
            "iteration": iteration,
            "wall_s": self.wall_s,
        }
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        try:
            with open(tmp, "wb") as f:
                pickle.dump(meta, f, protocol=pickle.HIGHEST_PROTOCOL)
                _Pickler(f, externals).dump(search)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.path)
        finally:
            tmp.unlink(missing_ok=True)
        self.saves += 1
        self._last = time.monotonic()
        if self.requested is not None:
            raise Interrupted(self.requested, iteration, self.path)

    @property
    def wall_s(self) -> float:
        """The run's wall time so far, its earlier parts included."""
        return self.wall_before + time.monotonic() - self._started

    def remove(self) -> None:
        self.path.unlink(missing_ok=True)

    # -- signals -----------------------------------------------------------------------------

    @contextmanager
    def signals(self) -> Iterator[None]:
        """While the run runs: SIGTERM, SIGINT and SIGUSR2 ask for a save and a stop at the
        loop's next boundary (in the main thread of a process that takes signals)."""
        if not _TAKES_SIGNALS[0] or threading.current_thread() is not threading.main_thread():
            yield
            return

        def ask(signum, frame) -> None:
            if self.requested is not None and signum == signal.SIGINT:
                raise KeyboardInterrupt  # a second Ctrl-C: stop now, without the save
            self.requested = signum

        previous = {s: signal.signal(s, ask) for s in SIGNALS}
        try:
            yield
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)
