"""The planners' hot modules, compiled by Cython from their own Python source, when built.

Every iteration of a planner runs through a few modules (`MODULES`: the simulator, the views,
the planners' loops and priors, the network's numpy form and the policy that asks it, the bug
monitor). Cython compiles each one as it is, with no type declared and no line changed: the
same Python objects and the same operations on them (Python ints, floats, dicts, lists, the same
libm calls), without the interpreter's dispatch of every bytecode. So a compiled module gives
the same numbers as its source, and every record is the same either way: tests/test_compiled.py
runs planners both ways and compares their records, and the golden records hold for both. The C
compiler is told not to fuse a multiply and an add (`-ffp-contract=off`), which would round
differently.

    python -m carrt.compiled build     # compile what is missing or out of date (`make compiled`)
    python -m carrt.compiled status    # which modules run compiled, and why not the others

`build` writes each module to `carrt/compiled/lib/`, its file named by the module, a hash of its
source (and of how it is compiled) and the interpreter's extension suffix. `install`, which
importing carrt calls, puts a finder first on `sys.meta_path` that loads a listed module's
compiled file only when that hash matches its source as it is now. An edited module therefore
runs as Python, with one warning, until it is built again: never as code older than its source.
`CARRT_COMPILED=0` in the environment runs every module as Python (for a debugger or a
profiler, which see no lines inside compiled code); `CARRT_COMPILED=require` makes a module that
cannot run compiled an error instead (the CI's sweep smoke, whose speed is part of what it
checks). The make targets that run code (`test`, `run`, `bench`, `figures`, `golden`) build
first; a wheel installed without a build runs as Python, correct and slower (`make bench` shows
by how much).

A module of yours (a planner of next week) runs as Python until its name is added to `MODULES`;
one added there must keep to the Python that Cython compiles alike (no frame inspection, no
reliance on `__code__`).
"""

from __future__ import annotations

import hashlib
import importlib.abc
import importlib.machinery
import importlib.util
import os
import sys
import warnings
from pathlib import Path

# the modules a planner's iteration runs through, in the order they are built
MODULES = (
    "carrt.sim",
    "carrt.view",
    "carrt.planners.base",
    "carrt.planners.frontier",
    "carrt.planners.go_explore",
    "carrt.planners.priors",
    "carrt.planners.rrt",
    "carrt.planners.samplers",
    "carrt.planners.seeders",
    "carrt.planners.tree",
    "carrt.bc.inference",
    "carrt.bc.policy",
    "carrt.bugs.kinds",
    "carrt.bugs.monitor",
)
# How they are compiled: Python's semantics throughout (no type taken from an annotation, the
# functions introspectable as Python's are), and no fused multiply-add. Part of each file's hash.
DIRECTIVES = {"language_level": 3, "binding": True, "annotation_typing": False}
CFLAGS = ("-O2", "-ffp-contract=off")
ENV = "CARRT_COMPILED"  # "0": every module as Python; "require": compiled or an error
MODES = ("0", "1", "require")
PACKAGE = Path(__file__).resolve().parents[1]
OUT = Path(__file__).resolve().parent / "lib"  # (gitignored)
SUFFIX = importlib.machinery.EXTENSION_SUFFIXES[0]  # this interpreter's ABI


def mode() -> str:
    value = os.environ.get(ENV, "1")
    if value not in MODES:
        raise ValueError(f"{ENV}={value!r} is not valid: valid values are {list(MODES)}")
    return value


def source_of(name: str) -> Path:
    """The Python source of a listed module."""
    return PACKAGE.joinpath(*name.split(".")[1:]).with_suffix(".py")


def _build_key() -> bytes:
    return repr((sorted(DIRECTIVES.items()), CFLAGS)).encode()


def artifact(name: str, source: Path | None = None) -> Path:
    """The compiled file of module `name` as its source is now."""
    data = (source or source_of(name)).read_bytes()
    digest = hashlib.sha256(data + b"\0" + _build_key()).hexdigest()[:16]
    return OUT / f"{name}.{digest}{SUFFIX}"


def _others(name: str, keep: Path) -> list[Path]:
    """Compiled files of `name` for other sources (older ones) on this interpreter."""
    return [p for p in OUT.glob(f"{name}.*{SUFFIX}") if p != keep]


def built() -> bool:
    """Whether every listed module has a compiled file matching its source."""
    return all(artifact(name).exists() for name in MODULES)


def _decide(name: str, source: Path, current: str) -> tuple[Path | None, str]:
    """How module `name` of this source loads in mode `current`: its compiled file (or None for
    its source), and the state `status` reports ("compiled", or why Python)."""
    if current == "0":
        return None, f"Python ({ENV}=0)"
    compiled = artifact(name, source)
    if compiled.exists():
        return compiled, "compiled"
    stale = bool(_others(name, compiled))
    return None, "Python: changed since it was built" if stale else "Python: not built"


class _Finder(importlib.abc.MetaPathFinder):
    """Loads a listed module's compiled file when it matches the module's source."""

    def __init__(self) -> None:
        self.loaded: dict[str, str] = {}  # module -> "compiled" or why it runs as Python
        self._warned: set[str] = set()

    def find_spec(self, fullname, path, target=None):
        if fullname not in MODULES:
            return None
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        if spec is None or spec.origin is None or not spec.origin.endswith(".py"):
            return None
        current = mode()
        compiled, why = _decide(fullname, Path(spec.origin), current)
        self.loaded[fullname] = why
        if compiled is not None:
            loader = importlib.machinery.ExtensionFileLoader(fullname, str(compiled))
            return importlib.util.spec_from_file_location(fullname, compiled, loader=loader)
        if current == "require":
            raise ImportError(
                f"{fullname} runs as {why} and {ENV}=require: build it with "
                "`python -m carrt.compiled build` (make compiled)"
            )
        if "changed" in why and fullname not in self._warned:
            self._warned.add(fullname)
            warnings.warn(
                f"{fullname} runs as Python: its source changed since it was compiled "
                "(`make compiled` builds it again)",
                stacklevel=2,
            )
        return None


_FINDER = _Finder()


def install() -> None:
    """Put the finder first on sys.meta_path (once): what importing carrt does."""
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)


def status(load: bool = False) -> dict[str, str]:
    """Per listed module, how it runs in this process ("compiled", or why Python): as it was
    loaded, and for one not imported yet, as it would load now (`load`: import it, which for
    `carrt.bc.inference` means torch, seconds a process that needs no policy would not spend)."""
    if load:
        for name in MODULES:
            importlib.import_module(name)
    return {
        name: _FINDER.loaded[name]
        if name in _FINDER.loaded
        else "Python (imported before carrt.compiled)"
        if name in sys.modules
        else _decide(name, source_of(name), mode())[1]
        for name in MODULES
    }


def summary() -> str:
    """One line: how many of the listed modules run (or would load) compiled in this process."""
    states = status()
    compiled = sum(state == "compiled" for state in states.values())
    return f"{compiled} of {len(states)} hot modules compiled"
