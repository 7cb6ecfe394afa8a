"""Shared test helpers: a tiny hand-built env, the full observable state, BFS planning; the
synthetic run records the analysis tests aggregate; the browser recorder's server and page."""

from __future__ import annotations

import json
import os
import queue
import re
import signal
import statistics
import subprocess
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from carrt import records
from carrt.envs.base import ExplorationEnv
from carrt.objects import encode_full
from carrt.sim import Simulator
from carrt.state import DROP, FORWARD, LEFT, PICKUP, RIGHT, TOGGLE

ALL_ACTIONS = (LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE)
WALK = (LEFT, RIGHT, FORWARD)


class TinyEnv(ExplorationEnv):
    """A walled w x h room whose contents `build(env, grid)` places (it must set the agent)."""

    def __init__(self, build: Callable, width: int = 5, height: int = 5, **kwargs):
        self._build = build
        super().__init__(width=width, height=height, **kwargs)

    def _gen_grid(self, width: int, height: int) -> None:
        grid = self._new_grid(width, height)
        grid.wall_rect(0, 0, width, height)
        self._build(self, grid)


def full_state(env) -> tuple:
    """Everything observable about a minigrid env's game state, object identity aside:
    agent, what it carries (and what that hides), every cell's encoding and box contents."""
    env = env.unwrapped
    carrying = env.carrying
    hidden = tuple(
        (i, encode_full(o.contains))
        for i, o in enumerate(env.grid.grid)
        if o is not None and o.contains
    )
    return (
        (int(env.agent_pos[0]), int(env.agent_pos[1])),
        int(env.agent_dir),
        None if carrying is None else encode_full(carrying),
        None if carrying is None or carrying.contains is None else encode_full(carrying.contains),
        # every cell's full encoding (a MultiLockDoor's locks included)
        tuple(None if o is None else encode_full(o) for o in env.grid.grid),
        hidden,
    )


def front(env) -> tuple[int, int]:
    x, y = env.unwrapped.front_pos
    return int(x), int(y)


def bfs(
    sim: Simulator,
    goal: Callable[[object], bool],
    actions: Iterable[int] = ALL_ACTIONS,
    max_states: int = 200_000,
) -> list[int]:
    """Shortest action sequence from the simulator's state to one where `goal(env)` holds.

    Leaves the simulator in the goal state. Fails the test when no such state is found.
    """
    actions = tuple(actions)
    env = sim.env
    start = sim.snapshot()
    if goal(env):
        return []
    parent: dict = {start: None}
    queue = deque([start])
    while queue:
        state = queue.popleft()
        for action in actions:
            sim.restore(state)
            sim.step(action)
            child = sim.snapshot()
            if child in parent:
                continue
            parent[child] = (state, action)
            if goal(env):
                path = []
                node = child
                while parent[node] is not None:
                    node, a = parent[node]
                    path.append(a)
                return path[::-1]
            queue.append(child)
            assert len(parent) <= max_states, "bfs: goal not found within max_states"
    sim.restore(start)
    raise AssertionError("bfs: goal unreachable")


def walk_to_face(sim: Simulator, target: tuple[int, int]) -> list[int]:
    """Turn and walk (no other action) until the agent faces `target`."""
    return bfs(sim, lambda env: front(env) == tuple(target), actions=WALK)


def explorer_actions(rng: np.random.Generator, env, n: int):
    """A random policy that likes to go straight and to interact, so that random runs reach
    objects and change the world. Yields actions drawn from the env's *current* state (two envs
    driven by it must be kept equal)."""
    base = env.unwrapped
    for _ in range(n):
        cell = base.grid.get(*front(base))
        u = rng.random()
        if cell is not None and cell.type != "wall" and u < 0.5:
            yield int(rng.choice([PICKUP, TOGGLE]))
        elif base.carrying is not None and cell is None and u < 0.05:
            yield DROP
        elif (cell is None or cell.can_overlap()) and u < 0.7:
            yield FORWARD
        else:
            yield int(rng.choice([LEFT, RIGHT, LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE, 6]))


# -- synthetic run records (tests/test_aggregate.py, tests/test_atari_analysis.py) -------------


def write_record(
    run_dir: Path,
    env: str,
    env_id: str,
    planner: str,
    seed: int,
    budget: int,
    found: int,
    seeded: int,
    **fields: Any,
) -> Path:
    """A hand-made run's run.json in `run_dir`, as carrt.run writes it: the keys every record
    has (the instance is the seed), then `fields` (ground truth or not, the run's counts and
    times, its game)."""
    record = {
        "schema": records.SCHEMA,
        "env": env,
        "env_id": env_id,
        "instance": seed,
        "planner": planner,
        "seed": seed,
        "budget": budget,
        "positions_seeded": seeded,
        "positions_found": found,
        "versions": {"carrt": "test"},
        **fields,
    }
    records.write_json(run_dir / records.RUN_JSON, record)
    return run_dir


def row(frame: pd.DataFrame, **where) -> pd.Series:
    """The one row of `frame` whose columns hold the values `where` names."""
    mask = np.ones(len(frame), bool)
    for key, value in where.items():
        mask &= frame[key] == value
    assert mask.sum() == 1, (where, frame)
    return frame[mask].iloc[0]


# -- the browser recorder: its server as a subprocess, its page in a real Chromium -------------
# (tests/test_record_web.py, tests/test_record_web_atari.py)

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def env_vars() -> dict[str, str]:
    path = os.environ.get("PYTHONPATH", "")
    return {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{path}" if path else str(ROOT)}


class Server:
    """`python -m carrt.record ...` as a real subprocess, its URL and journal read from its
    output."""

    def __init__(self, args: list[str], cwd: Path):
        self.cwd = Path(cwd)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "carrt.record", *args],
            cwd=cwd,
            env=env_vars(),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        self.lines: queue.Queue[str] = queue.Queue()
        self.output: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()
        self.url = self.wait_for(r"open: (\S+)").group(1)
        self.journal = Path(cwd, self.wait_for(r"journal: (\S+)").group(1))
        self.token = self.url.split("token=", 1)[1]
        self.base = self.url.split("/?", 1)[0]

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.put(line)
        self.lines.put("")

    def wait_for(self, pattern: str, timeout: float = 120) -> re.Match:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=1)
            except queue.Empty:
                continue
            self.output.append(line)
            if line == "":
                break
            found = re.search(pattern, line)
            if found:
                return found
        raise AssertionError(f"no line matching {pattern!r} in:\n{''.join(self.output)}")

    def rest(self, timeout: float = 120) -> str:
        self.proc.wait(timeout=timeout)
        while True:
            line = self.lines.get(timeout=timeout)
            if line == "":
                return "".join(self.output)
            self.output.append(line)

    def post(self, name: str, body, token: str | None = None):
        import httpx

        content = body if isinstance(body, bytes) else json.dumps(body).encode()
        token = self.token if token is None else token
        return httpx.post(f"{self.base}/api/{name}?token={token}", content=content, timeout=60)

    def state(self) -> dict:
        import httpx

        return httpx.get(f"{self.base}/api/state?token={self.token}", timeout=60).json()

    def kill(self, sig=signal.SIGKILL) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        self.proc.wait(timeout=60)


@pytest.fixture(scope="module")
def browser():
    """A headless Chromium for the module's tests (skipped where there is none)."""
    if not Path(CHROMIUM).exists():
        pytest.skip(f"no chromium at {CHROMIUM}: apt-get install chromium (.ci/run installs it)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(
            executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True
        )
        yield launched
        launched.close()


def open_page(browser, url: str):
    # bypass_csp: the page forbids eval, which playwright's wait_for_function uses
    context = browser.new_context(viewport={"width": 1280, "height": 860}, bypass_csp=True)
    page = context.new_page()
    page.goto(url)
    page.wait_for_function("window.carrtSteps >= 0", timeout=60_000)
    return page


def press(page, key: str, steps: int) -> None:
    """`key` pressed, until the page shows `steps` steps."""
    page.keyboard.press(key)
    page.wait_for_function(f"window.carrtSteps === {steps}", timeout=60_000)


def hold_key(page, key: str, steps: int) -> None:
    """`key` held down (a chord's first keys), until the page shows `steps` steps."""
    page.keyboard.down(key)
    page.wait_for_function(f"window.carrtSteps === {steps}", timeout=60_000)


def undo_twice(page, expected: list[int]) -> list[int]:
    """The page's undo button, then its undo key: `expected` without its last two actions."""
    page.click("#undo")
    page.wait_for_function(f"window.carrtSteps === {len(expected) - 1}")
    press(page, "Backspace", len(expected) - 2)
    return expected[:-2]


def killed_and_resumed(server: Server, browser, page, expected: list[int]):
    """The recorder killed mid-recording, its journal holding every step the page showed and
    the page saying how to go on, then resumed from it with zero steps lost: (the resumed
    server, its page)."""
    from carrt.recorder.journal import Journal

    server.kill(signal.SIGKILL)
    assert Journal.open(server.journal).actions == expected
    page.wait_for_function("document.getElementById('error').textContent.includes('--resume')")
    assert page.is_disabled("#undo") and page.is_disabled("#finish")
    resumed = Server(["--resume", str(server.journal)], server.cwd)
    page = open_page(browser, resumed.url)
    assert page.evaluate("window.carrtSteps") == len(expected)  # zero steps lost
    return resumed, page


# the page's marks of a key press (window.carrtMarks), in order, and what lies between each
# and the one before it
PHASES = (
    ("handler", "to the keydown handler"),
    ("dequeued", "queued"),
    ("sent", "to the websocket"),
    ("answered", "the round trip (the server's share in it)"),
    ("parsed", "reading the answer's head"),
    ("drawn", "drawing the frames"),
    ("shown", "the counters and details"),
    ("loaded", "decoding img frames"),
    ("frame", "waiting for the next frame"),
)


def latency_report(page, before: int, label: str, presses: int = 100) -> str:
    """The median of the key presses' latencies since press `before` (`presses` of them), and
    where it goes."""
    latencies = page.evaluate("window.carrtLatencies")[before:]
    served = page.evaluate("window.carrtServerMs")[before:]
    marks = page.evaluate("window.carrtMarks")[before:]
    assert len(latencies) == len(served) == len(marks) == presses
    parts = []
    last = "event"
    for mark, what in PHASES:
        parts.append(f"{what} {statistics.median(m[mark] - m[last] for m in marks):.1f}")
        last = mark
    # past the latency's end: the frame's style, layout, paint and commit, which the page's
    # marks see end (a task queued from its requestAnimationFrame callback)
    rendering = [m["painted"] - m["frame"] for m in marks if "painted" in m]
    parts.append(f"then that frame's rendering {statistics.median(rendering):.1f}")
    return (
        f"\n{label}: key press to updated frame, median of {len(latencies)} presses: "
        f"{statistics.median(latencies):.1f} ms (min {min(latencies):.1f}, "
        f"max {max(latencies):.1f}; the server's share: median "
        f"{statistics.median(served):.1f} ms)\n  medians, ms: " + ", ".join(parts)
    )


def key_latencies(
    page, presses: Sequence[tuple[str, int]], expected: list[int], what: str, capsys
) -> None:
    """Key press to the new frames decoded and painted, `presses` (key, the action it plays)
    one at a time; prints `what`'s `latency_report`."""
    before = page.evaluate("window.carrtLatencies.length")
    for key, action in presses:
        expected.append(action)
        press(page, key, len(expected))
    with capsys.disabled():
        print(latency_report(page, before, what, len(presses)))


def finished(page, server: Server) -> tuple[Path, tuple[str, str], str]:
    """The page's finish, confirmed: (the dataset's path, the train and run commands the page
    shows, the server's whole output, which names the train command), the server ended well."""
    page.click("#finish")
    page.click("#finish")  # the second click confirms
    page.wait_for_function("document.body.dataset.finished === '1'", timeout=300_000)
    path = server.cwd / page.inner_text("#path")
    commands = page.inner_text("#command-train"), page.inner_text("#command-run")
    out = server.rest()
    assert server.proc.returncode == 0, out
    assert commands[0] in out
    return path, commands, out


def run_readme_ca_command(planner: str, run_dir: Path, budget: int = 200) -> dict:
    """The command of `planner` in the README's section "CA-RRT and HS-RRT on Montezuma's
    Revenge", run as written but for its budget; its record."""
    from hydra import compose, initialize_config_dir

    from carrt.run import run

    root = Path(__file__).resolve().parents[1]
    text = (root / "README.md").read_text()
    section = text.split("### CA-RRT and HS-RRT on Montezuma's Revenge", 1)[1].split("\n#", 1)[0]
    block = section.split("```", 2)[1]
    (line,) = [x for x in block.splitlines() if f"planner={planner} " in x]
    overrides = [o for o in line.split()[3:] if not o.startswith("budget=")]
    with initialize_config_dir(config_dir=str(root / "conf"), version_base="1.3"):
        overrides += [f"budget={budget}", "progress=false"]
        c = compose(config_name="config", overrides=overrides)
    return run(c, run_dir)


# what a game run's record holds that depends on the process and the moment, not on the config:
# times, memory, and the views the policy's cache of the process had met before the run
GAME_MEASURED = ("wall_s", "peak_rss_mb")
GAME_PROCESS_EXTRAS = ("bc_view_cache_misses", "bc_view_cache_shared_hits", "bc_inference_s")


def comparable_game_run(run_dir: Path) -> tuple[dict, list]:
    """A game run's record without what depends on the process (GAME_MEASURED,
    GAME_PROCESS_EXTRAS), and its discoveries as plain rows: equal for equal config and seed."""
    from carrt import records

    record = json.loads((run_dir / records.RUN_JSON).read_text())
    record = {k: v for k, v in record.items() if k not in GAME_MEASURED}
    record["extras"] = {k: v for k, v in record["extras"].items() if k not in GAME_PROCESS_EXTRAS}
    rows = records.read_discoveries(run_dir)
    plain = [tuple(getattr(v, "tolist", lambda v=v: v)() for v in r) for r in rows.itertuples()]
    return record, plain
