"""Which code made a record or a report: the git trees of the directories that make the runs.

A tree's hash names the content of a directory exactly (every file, its path and its bytes) and,
unlike a commit's hash, does not move when REPORT.md or a record is committed, so a fresh clone
of the same code names the same trees. `code_trees` hashes the work tree as it is, not HEAD's:
a run made by uncommitted changes names the trees those changes make, which no commit may hold
yet (`dirty` says so), and never claims the committed code.

The bottom layer: imports nothing of carrt (the run record, the sweep and the report use it).
"""

from __future__ import annotations

import os
import subprocess
import tempfile
from collections.abc import Mapping
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# what makes the runs: the package, its configs, the experiments and the command that sweeps
# them, the dependencies and their lock (not experiments/REPORT.md or its figures: the output)
CODE = (
    "carrt",
    "conf",
    "experiments/figure",
    "experiments/bug_map",
    "Makefile",
    "pyproject.toml",
    "requirements.lock",
)
_TREES: dict[str, object] = {}  # once per process: a sweep's worker hashes the code once


def _git(*args: str, env: Mapping[str, str] | None = None) -> str | None:
    try:
        done = subprocess.run(
            ["git", *args],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=60,
            check=True,
            env={**os.environ, **(env or {})},
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip()


def _work_tree_trees(paths: tuple[str, ...]) -> dict[str, str] | None:
    """The tree (or blob) of each path as the work tree holds it, through a scratch index, so
    that the repository's own index is never touched."""
    with tempfile.TemporaryDirectory(prefix="carrt-provenance-") as scratch:
        env = {"GIT_INDEX_FILE": str(Path(scratch) / "index")}
        if _git("read-tree", "HEAD", env=env) is None:
            return None
        if _git("add", "--all", "--", *paths, env=env) is None:
            return None
        tree = _git("write-tree", env=env)
        if tree is None:
            return None
        objects = {path: _git("rev-parse", f"{tree}:{path}") for path in paths}
    return None if any(v is None for v in objects.values()) else objects  # type: ignore[return-value]


def code_trees() -> dict[str, object]:
    """`{"trees": {path: hash}, "dirty": [paths that differ from HEAD]}` for CODE, or
    `{"trees": None, "why": ...}` outside a git checkout (an installed wheel)."""
    if not _TREES:
        head = {path: _git("rev-parse", f"HEAD:{path}") for path in CODE}
        if any(value is None for value in head.values()):
            _TREES.update(trees=None, why="not a git checkout: the code is not identified")
            return dict(_TREES)
        status = _git("status", "--porcelain", "--untracked-files=all", "--", *CODE) or ""
        dirty = sorted({line.split(maxsplit=1)[1] for line in status.splitlines() if line.strip()})
        trees = head if not dirty else _work_tree_trees(CODE)
        if trees is None:
            _TREES.update(trees=None, why="git could not hash the work tree")
        else:
            _TREES.update(trees=trees, dirty=dirty)
    return dict(_TREES)


def same_code(a: Mapping | None, b: Mapping | None) -> bool:
    """Whether two `code_trees` (a record's `code`) name the same code; unknown is not."""
    return bool(a and b and a.get("trees") and a.get("trees") == b.get("trees"))


def describe(code: Mapping | None) -> str:
    """One line naming the code: each path's tree, shortened, and what was uncommitted."""
    if not code or not code.get("trees"):
        return (code or {}).get("why") or "not recorded (a record older than its `code` field)"
    text = ", ".join(f"`{path}` {tree[:12]}" for path, tree in code["trees"].items())
    if code.get("dirty"):
        text += " **with uncommitted changes** to " + ", ".join(code["dirty"])
    return text
