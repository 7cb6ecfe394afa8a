"""`python -m carrt.compiled build|status`: compile the hot modules, or say how they run
(carrt/compiled/__init__.py says what and why)."""

from __future__ import annotations

import argparse
import contextlib
import os
import shutil
import sys
import sysconfig
import tempfile
from pathlib import Path

from carrt.compiled import (
    CFLAGS,
    DIRECTIVES,
    MODULES,
    OUT,
    _others,
    artifact,
    source_of,
    status,
    summary,
)

LOG = OUT / "build.log"  # the compiler's own output of the last build (gitignored with lib/)


def c_compiler() -> str | None:
    """The C compiler the build would call (`CC`, else the interpreter's), if it is installed."""
    command = (os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc").split()
    return shutil.which(command[0]) if command else None


@contextlib.contextmanager
def output_to(log: Path):
    """Send this process's stdout and stderr, the compiler's subprocesses' included, to `log`:
    the compiler warns at length about code Cython generates, which says nothing to a user."""
    log.parent.mkdir(parents=True, exist_ok=True)
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with open(log, "w") as sink:
        os.dup2(sink.fileno(), 1)
        os.dup2(sink.fileno(), 2)
        try:
            yield
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])


def build(jobs: int = 2, force: bool = False) -> list[str]:
    """Compile every listed module whose compiled file is missing (or all, `force`), remove the
    files of older sources, and return the names compiled. Each file is written whole under a
    temporary name and then renamed: a process importing meanwhile sees the old one or none."""
    # each module's file is named by its source as it is now: one edited during the build is
    # not installed under that name (it would be the older code under the newer source's hash)
    targets = {name: artifact(name) for name in MODULES}
    todo = [name for name in MODULES if force or not targets[name].exists()]
    changed = []
    if todo:
        try:
            from Cython.Build import cythonize
        except ImportError as error:
            raise SystemExit(
                "Cython is not installed (pip install cython, or make setup): "
                "the hot modules keep running as Python"
            ) from error
        from setuptools import Distribution, Extension
        from setuptools.command.build_ext import build_ext

        OUT.mkdir(exist_ok=True)
        with tempfile.TemporaryDirectory(prefix="carrt-compiled-") as tmp:
            extensions = [
                Extension(name, [str(source_of(name))], extra_compile_args=list(CFLAGS))
                for name in todo
            ]
            modules = cythonize(
                extensions,
                compiler_directives=DIRECTIVES,
                build_dir=tmp,  # the generated C stays out of the source tree
                nthreads=jobs,
                quiet=True,
                force=True,
            )
            command = build_ext(Distribution({"ext_modules": modules}))
            command.build_lib, command.build_temp = f"{tmp}/lib", f"{tmp}/temp"
            command.parallel = jobs
            command.ensure_finalized()
            command.run()
            for name in todo:
                built = Path(command.get_ext_fullpath(name))
                target = targets[name]
                if artifact(name) != target:
                    changed.append(name)
                    continue
                staged = target.with_name(f".{target.name}.tmp")
                shutil.copyfile(built, staged)
                os.replace(staged, target)
    for name in MODULES:
        for old in _others(name, targets[name]):
            old.unlink(missing_ok=True)
    if changed:
        raise SystemExit(
            f"{', '.join(changed)} changed while being compiled: not installed; build again"
        )
    return todo


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m carrt.compiled",
        description="Compile the hot modules (build), or say how each runs (status).",
    )
    parser.add_argument("command", choices=["build", "status"])
    parser.add_argument("--force", action="store_true", help="build: compile every module again")
    parser.add_argument("--jobs", type=int, default=2, help="build: compile in parallel")
    parser.add_argument(
        "--quiet",
        action="store_true",
        help="build: the compiler's output into compiled/lib/build.log, shown if the build fails",
    )
    args = parser.parse_args(argv)
    if args.command == "build":
        todo = args.force or any(not artifact(name).exists() for name in MODULES)
        if not args.quiet or not todo:  # (nothing to compile: nothing to hide)
            built = build(args.jobs, args.force)
        elif c_compiler() is None:
            print(
                "compiled: no C compiler found, so the hot modules run as Python (the same "
                "results, slower); install one (apt-get install gcc) and run make compiled"
            )
            return
        else:
            print(f"compiled: compiling the hot modules (log: {LOG})", flush=True)
            try:
                with output_to(LOG):
                    built = build(args.jobs, args.force)
            except BaseException:
                sys.stderr.write(LOG.read_text()[-6000:])
                print(f"compiled: the build failed (the whole log: {LOG})", file=sys.stderr)
                raise
        print(
            f"compiled {len(built)} of {len(MODULES)} modules into {OUT}"
            + (f": {', '.join(built)}" if built else " (the others were up to date)")
        )
        return
    states = status(load=True)
    for name, state in states.items():
        print(f"  {name:28s} {state}")
    every = all(state == "compiled" for state in states.values())
    print(summary() + ("" if every else ": the others run as Python, slower, the same results"))


if __name__ == "__main__":
    main()
