"""The hot modules compiled (carrt/compiled): the same records as their Python source, and a
compiled file used only while it matches its source."""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import pytest

from carrt import compiled

ROOT = Path(__file__).resolve().parents[1]


def _python(code: str, mode: str) -> str:
    env = {**os.environ, compiled.ENV: mode}
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        env=env,
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


needs_build = pytest.mark.skipif(
    not compiled.built(), reason="the hot modules are not built (make compiled)"
)


@needs_build
def test_every_hot_module_runs_compiled_once_built():
    out = _python("import carrt.compiled as c; print(c.summary())", "1")
    assert out.strip() == f"{len(compiled.MODULES)} of {len(compiled.MODULES)} hot modules compiled"
    out = _python("import carrt.planners.frontier as f; print(f.__file__)", "1")
    assert out.strip().endswith(compiled.SUFFIX)


def test_carrt_compiled_0_runs_every_module_as_python():
    out = _python(
        "import carrt.compiled as c, carrt.planners.frontier as f; print(f.__file__); "
        "print(c.summary())",
        "0",
    )
    path, line = out.strip().splitlines()
    assert path.endswith("frontier.py")
    assert line.startswith(f"0 of {len(compiled.MODULES)} hot modules compiled")


def test_a_bad_mode_names_the_valid_ones(monkeypatch):
    monkeypatch.setenv(compiled.ENV, "fast")
    with pytest.raises(
        ValueError, match=r"CARRT_COMPILED='fast' is not valid.*'0', '1', 'require'"
    ):
        compiled.mode()


# a planner's bug hunt, every kind of planted bug, Frontier and Go-Explore probing their no-ops:
# what the golden records (no bugs) leave out
BUG_RUNS = """
import json
from carrt.bench import compose
from carrt.run import explore
out = []
for planner in ("frontier", "ca_frontier", "go_explore", "ca_go_explore", "weighted_rrt"):
    for env in ("dual_hallway", "cascading_lock_door"):
        cfg = compose([f"planner={planner}", f"env={env}", "bug=all", "seed=1", "budget=3000"])
        problem, r, _ = explore(cfg)
        out.append([planner, env, r.iterations, r.env_steps, r.tree_size, r.discoveries,
                    problem.monitor.report()])
print(json.dumps(out, default=str))
"""


@needs_build
def test_bug_hunts_give_the_same_records_compiled_and_as_python():
    assert json.loads(_python(BUG_RUNS, "require")) == json.loads(_python(BUG_RUNS, "0"))


@needs_build
def test_the_golden_records_hold_as_python_too():
    """tests/test_golden.py recomputes them compiled (once built); here, as Python."""
    done = subprocess.run(
        [sys.executable, "tests/golden/golden.py", "--check"],
        env={**os.environ, compiled.ENV: "0"},
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=900,
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_a_compiled_file_is_used_only_while_it_matches_its_source(tmp_path, monkeypatch):
    """Build a one-line module, then edit it: the edit runs (as Python, with a warning) until
    it is built again, and `require` refuses to run it as Python."""
    from carrt.compiled.__main__ import build

    pkg = tmp_path / "carrt_fake"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    source = pkg / "mod.py"
    source.write_text("def answer():\n    return 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(compiled, "MODULES", ("carrt_fake.mod",))
    monkeypatch.setattr(compiled, "PACKAGE", pkg)
    monkeypatch.setattr(compiled, "OUT", tmp_path / "lib")
    monkeypatch.setattr("carrt.compiled.__main__.MODULES", ("carrt_fake.mod",))
    monkeypatch.setattr("carrt.compiled.__main__.OUT", tmp_path / "lib")
    monkeypatch.setenv(compiled.ENV, "1")
    compiled.install()

    def load():
        sys.modules.pop("carrt_fake.mod", None)
        importlib.invalidate_caches()
        return importlib.import_module("carrt_fake.mod")

    assert load().__file__.endswith("mod.py")  # not built: Python, silently
    assert build(jobs=1) == ["carrt_fake.mod"]
    mod = load()
    assert mod.__file__.endswith(compiled.SUFFIX) and mod.answer() == 1
    assert build(jobs=1) == []  # up to date

    source.write_text("def answer():\n    return 2\n")
    with pytest.warns(UserWarning, match="carrt_fake.mod runs as Python: its source changed"):
        mod = load()
    assert mod.__file__.endswith("mod.py") and mod.answer() == 2
    monkeypatch.setenv(compiled.ENV, "require")
    with pytest.raises(ImportError, match="changed since it was built"):
        load()
    monkeypatch.setenv(compiled.ENV, "1")
    assert build(jobs=1) == ["carrt_fake.mod"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mod = load()
    assert mod.__file__.endswith(compiled.SUFFIX) and mod.answer() == 2
    assert len(list((tmp_path / "lib").iterdir())) == 1  # the older file removed
    sys.modules.pop("carrt_fake.mod", None)
    sys.modules.pop("carrt_fake", None)


def test_a_quiet_build_says_one_line_without_a_compiler_and_builds_nothing(
    tmp_path, monkeypatch, capsys
):
    from carrt.compiled import __main__ as build_cli

    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    monkeypatch.setattr(build_cli, "artifact", lambda name: tmp_path / f"{name}.so")
    monkeypatch.setattr(build_cli, "build", lambda *a: pytest.fail("a build was attempted"))
    build_cli.main(["build", "--quiet"])
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1 and "no C compiler" in lines[0] and "run as Python" in lines[0]


def test_a_quiet_build_keeps_the_compilers_output_in_its_log_and_shows_it_on_failure(
    tmp_path, monkeypatch, capfd
):
    from carrt.compiled import __main__ as build_cli

    def noisy(*args):
        os.system("echo 'warning: array subscript is above array bounds' >&2")  # as gcc writes
        raise SystemExit("the build failed")

    monkeypatch.setattr(build_cli, "LOG", tmp_path / "build.log")
    monkeypatch.setattr(build_cli, "artifact", lambda name: tmp_path / f"{name}.so")
    monkeypatch.setattr(build_cli, "c_compiler", lambda: "/usr/bin/cc")
    monkeypatch.setattr(build_cli, "build", noisy)
    with pytest.raises(SystemExit):
        build_cli.main(["build", "--quiet"])
    out, err = capfd.readouterr()
    assert out.splitlines() == [
        f"compiled: compiling the hot modules (log: {tmp_path / 'build.log'})"
    ]
    assert "array bounds" in (tmp_path / "build.log").read_text()
    assert "array bounds" in err and "the build failed (the whole log:" in err
