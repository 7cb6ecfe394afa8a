"""The browser recorder on an Atari game (`python -m carrt.record --web env=atari`): the
joystick's chords onto ALE's actions, undo by restore, the Atari dataset and its replay through
gymnasium's `env.step`, and a real headless Chromium playing Montezuma's Revenge through the
page (the fixtures of tests/test_record_web.py)."""

from __future__ import annotations

import base64
import itertools
import shlex
import signal
import subprocess
import sys
import warnings
from pathlib import Path

import ale_py
import gymnasium as gym
import numpy as np
import pytest
from helpers import (
    ROOT,
    Server,
    browser,
    env_vars,
    finished,
    hold_key,
    key_latencies,
    killed_and_resumed,
    open_page,
    press,
    undo_twice,
)
from test_record_web import (
    TOKEN,
    decode,
    post,
    readme_commands,
    readme_section,
    save_screenshot,
    start,
)

with warnings.catch_warnings():  # starlette's note on httpx, which its client still runs on
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient

from carrt import record
from carrt.demos import DEMO_INSTANCE, DemoMismatchError, load_demo, save_demo
from carrt.demos.atari import ENV_KWARGS, frame_digest
from carrt.games.atari import GAMES, view_window
from carrt.recorder.cli import new_recording
from carrt.recorder.games import AtariGame, demonstration
from carrt.recorder.journal import Journal
from carrt.recorder.recording import Recording
from carrt.recorder.server import build_app

assert browser  # the module-scoped Chromium fixture, shared from tests/helpers.py
gym.register_envs(ale_py)
MONTEZUMA = "ALE/MontezumaRevenge-v5"


@pytest.fixture(scope="module")
def montezuma() -> AtariGame:
    game, _ = new_recording(["env=atari"])
    return game


def gym_play(actions: list[int]) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]]:
    """(screens, RAMs, views) of gymnasium's own env.step along `actions`, from the reset."""
    env = gym.make(MONTEZUMA, **ENV_KWARGS)
    frame, _ = env.reset(seed=DEMO_INSTANCE)
    ale = env.unwrapped.ale
    screens, rams = [frame], [ale.getRAM().copy()]
    for action in actions:
        frame, *_ = env.step(action)
        screens.append(frame)
        rams.append(ale.getRAM().copy())
    env.close()
    spec = GAMES["MontezumaRevenge"]
    return screens, rams, [view_window(spec, r, s) for r, s in zip(rams, screens, strict=True)]


def pixels(frame: dict) -> np.ndarray:
    """A frame the server sent as raw RGB pixels."""
    raw = np.frombuffer(base64.b64decode(frame["rgb"]), dtype=np.uint8)
    return raw.reshape(frame["height"], frame["width"], 3)


# -- the keys -----------------------------------------------------------------------------------


def test_every_chord_of_the_joystick_plays_the_ale_action_of_its_name(montezuma):
    """Each of ALE's 18 actions is played by the chord of its name, every chord of arrows and
    Space plays one of them (opposite arrows cancel), and keys outside the joystick play none."""
    names = montezuma.names
    assert len(names) == 18 and names[0] == "NOOP"
    keys = ["ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight", " "]
    reached = set()
    for n in range(1, len(keys) + 1):
        for chord in itertools.combinations(keys, n):
            action = montezuma.action_of("+".join(chord))
            assert action is not None
            name = names[action]
            for arrow, way in (("ArrowUp", "UP"), ("ArrowDown", "DOWN")):
                other = "DOWN" if way == "UP" else "UP"
                if arrow in chord and f"Arrow{other.title()}" not in chord:
                    assert way in name
            assert ("FIRE" in name) == (" " in chord)
            reached.add(name)
    assert reached | {"NOOP"} == set(names)
    assert names[montezuma.action_of("ArrowUp+ArrowRight+ ")] == "UPRIGHTFIRE"
    assert names[montezuma.action_of("ArrowLeft+ArrowRight")] == "NOOP"
    assert names[montezuma.action_of("n")] == names[montezuma.action_of("N")] == "NOOP"
    for bad in ("x", "", "ArrowUp+x", "Enter", "+"):
        assert montezuma.action_of(bad) is None


# -- the server, through starlette's test client ------------------------------------------------


@pytest.fixture
def served(tmp_path):
    game, header = new_recording(["env=atari"])
    journal = Journal.create(tmp_path / "journals" / "j.jsonl", header)
    recording = Recording(game, journal, "mine", tmp_path)
    client = TestClient(build_app(recording, TOKEN))
    return recording, client


def test_undo_restores_the_state_before_the_step_and_its_frames(served, tmp_path):
    recording, client = served
    session = start(client)
    names = recording.game.names
    shown = []
    for step, key in enumerate(["ArrowRight", "ArrowRight+ ", "n", "ArrowLeft", "ArrowDown"]):
        answer = post(client, "key", {"session": session, "key": key, "step": step})
        assert answer.status_code == 200, answer.text
        shown.append(answer.json())
    ram = recording.game.game.ale.getRAM().copy()
    answer = post(client, "key", {"session": session, "key": "ArrowRight+ ", "step": 5})
    undone = post(client, "undo", {"session": session, "step": 6}).json()
    assert undone["frames"] == shown[-1]["frames"] and undone["status"] == shown[-1]["status"]
    assert np.array_equal(recording.game.game.ale.getRAM(), ram)
    # a bad chord: a 400 naming the keys and how chords are written, and nothing changes
    bad = post(client, "key", {"session": session, "key": "ArrowUp+q", "step": 5})
    assert bad.status_code == 400 and "joined by '+'" in bad.json()["error"]
    actions = [names.index(n) for n in ("RIGHT", "RIGHTFIRE", "NOOP", "LEFT", "DOWN")]
    assert Journal.open(recording.journal.path).actions == actions
    # the steps left replay to the state undo restored (the screen included)
    screens, rams, views = gym_play(actions)
    assert np.array_equal(rams[-1], ram)
    assert np.array_equal(pixels(undone["frames"]["map"]), screens[-1])
    assert np.array_equal(pixels(undone["frames"]["view"]), views[-1])
    assert undone["status"]["total"] is None and undone["status"]["found"] >= 1
    finished = post(client, "finish", {"session": session, "step": 5}).json()["finished"]
    assert "replays exactly through gymnasium's env.step (5 steps)" in finished["note"]
    assert "env.game" not in finished["commands"]["run"]  # the default game: env=atari alone


def test_finish_makes_the_dataset_of_a_journal_without_a_browser(tmp_path, capsys):
    game, header = new_recording(["env=atari", "demo.name=mine"])
    header["demos_dir"] = str(tmp_path)
    journal = Journal.create(tmp_path / "journals" / "mine.jsonl", header)
    actions = [game.names.index(n) for n in ("RIGHT", "RIGHTFIRE", "NOOP", "NOOP")]
    for action in actions:
        journal.step(action)
    journal.undo()
    assert record.main(["--finish", str(journal.path)]) == 0
    path = Path(capsys.readouterr().out.split("The dataset: ", 1)[1].split()[0])
    assert path.parent == tmp_path and path.name.startswith("mine-")
    assert list(load_demo(str(path), env_id=MONTEZUMA).actions) == actions[:-1]
    assert Journal.open(journal.path).finished == str(path)


@pytest.mark.parametrize(
    "words, message",
    [
        (["env=atari", "env.game=Pitfall"], "has no first-person view"),
        (["env=atari", "env.repeat_action_probability=0.25"], "repeat_action_probability=0.25"),
        (["env=atari", "env.game=Nonsense"], "not an ALE game"),
    ],
)
def test_a_game_that_cannot_be_recorded_gets_one_line_and_writes_nothing(tmp_path, words, message):
    proc = subprocess.run(
        [sys.executable, "-m", "carrt.record", "--web", *words],
        cwd=tmp_path,
        env=env_vars(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and not list(tmp_path.iterdir())


def test_the_keyboard_recorder_sends_atari_to_the_browser(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "carrt.record", "env=atari"],
        cwd=tmp_path,
        env=env_vars(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and "python -m carrt.record --web env=atari" in proc.stderr


def test_the_readmes_atari_commands_run_as_written(montezuma, tmp_path):
    """The README's Atari record commands serve, take a chord and leave it in the journal; its
    keys table names every key the page binds."""
    commands = [c for c in readme_commands("python -m carrt.record") if "env=atari" in c]
    assert commands
    for command in commands:
        server = Server(shlex.split(command)[3:], tmp_path)
        session = server.post("start", {"session": None}).json()["session"]
        chord = {"session": session, "key": "ArrowRight+ ", "step": 0}
        assert server.post("key", chord).is_success
        server.kill(signal.SIGINT)
        assert "--resume" in server.rest()
        assert Journal.open(server.journal).actions == [montezuma.names.index("RIGHTFIRE")]
    section = readme_section()
    assert all(f"`{b.label}`" in section for b in AtariGame.BINDINGS)


# -- the dataset --------------------------------------------------------------------------------


def test_a_dataset_that_does_not_replay_through_gymnasium_is_refused(montezuma, tmp_path):
    """A dataset whose stored RAM is not what gymnasium's env.step gives is refused naming the
    step; its own replay passes."""
    import h5py

    names = montezuma.names
    actions = [names.index(n) for n in ["RIGHT"] * 6 + ["RIGHTFIRE"] + ["NOOP"] * 6]
    demo = demonstration(montezuma, actions, name="ok")
    path = save_demo(demo, tmp_path / "ok")
    assert load_demo(str(path)).actions == tuple(actions)
    with h5py.File(path / "data" / "main_data.hdf5", "r+") as f:
        (ram,) = [k for k in _datasets(f) if k.endswith("infos/ram")]
        f[ram][9, 42] ^= 1  # the player's x, after step 9
    with pytest.raises(DemoMismatchError, match=r"after step 9: its RAM differs at bytes \[42\]"):
        load_demo(str(path))


def test_a_recorded_atari_demonstration_is_what_behaviour_cloning_reads(montezuma, tmp_path):
    """The page's train command learns from the recorded views themselves: carrt.bc's views of
    the demonstration are the dataset's observations before each action, and the commands name
    the network over frames and the Atari weights."""
    import h5py

    from carrt.bc.dataset import replay_views

    saved = montezuma.save([0, 3, 3, 5], "mine", tmp_path)
    demo = load_demo(str(saved.path), verify=True)
    views, actions = replay_views(demo)
    with h5py.File(saved.path / "data" / "main_data.hdf5") as f:
        stored = f["episode_0/observations"][()]
    assert np.array_equal(views, stored[:-1]) and list(actions) == [0, 3, 3, 5]
    assert "bc=cnn_atari" in saved.commands["train"]
    assert all(o in saved.commands["run"] for o in ("bc=cnn_atari", "weights=atari", "env=atari"))


def _datasets(f) -> list[str]:
    found: list[str] = []
    f.visit(lambda name: found.append(name) if hasattr(f[name], "shape") else None)
    return found


# -- a real browser -----------------------------------------------------------------------------


# what a tester does in Montezuma's first room, as (playwright's keys held, the key pressed, the
# ALE actions the presses play): a jump right across the gap made of a chord and one back, the
# waits while each lands, a diagonal onto the ladder and down it; the last two are undone
WAIT = [([], "n", ["NOOP"])] * 6
PLAY = [
    ([], "ArrowRight", ["RIGHT"]),
    (["ArrowRight"], "Space", ["RIGHT", "RIGHTFIRE"]),  # right held, then Space: a jump right
    *WAIT,
    (["ArrowLeft"], "Space", ["LEFT", "LEFTFIRE"]),
    *WAIT,
    (["ArrowDown"], "ArrowLeft", ["DOWN", "DOWNLEFT"]),
    *[([], "ArrowDown", ["DOWN"])] * 6,
    (["ArrowUp", "ArrowLeft"], "Space", ["UP", "UPLEFT", "UPLEFTFIRE"]),
    ([], "Space", ["FIRE"]),
    ([], "ArrowLeft", ["LEFT"]),
]
AFTER_RESUME = [(["ArrowDown"], "ArrowRight", ["DOWN", "DOWNRIGHT"])]


def play(page, moves, names, expected: list[int]) -> None:
    """Each move: its keys held down one by one (each press down a step of its own, of the keys
    held so far), then its key pressed, then the held keys released."""
    for held, key, played in moves:
        for k, name in zip(held, played, strict=False):
            expected.append(names.index(name))
            hold_key(page, k, len(expected))
        expected.append(names.index(played[-1]))
        press(page, key, len(expected))
        for k in held:
            page.keyboard.up(k)


def test_an_atari_demonstration_played_in_chromium(browser, montezuma, tmp_path, capsys):
    names = montezuma.names
    server = Server(["--web", "env=atari", "demo.name=montezuma"], tmp_path)
    page = open_page(browser, server.url)
    assert page.is_hidden("#of") and "cells (montezuma)" in page.inner_text("#unit")
    legend = page.inner_text("#legend")
    assert all(w in legend for w in ("Space", "fire", "NOOP", "↑ + →", "RIGHTFIRE", "Backspace"))
    expected: list[int] = []
    play(page, PLAY, names, expected)
    assert [names[a] for a in expected] == [n for _, _, p in PLAY for n in p]
    assert "lives\n6" in page.inner_text("#details").replace("\t", "\n")  # none lost
    save_screenshot(page, ROOT / "docs" / "recorder_atari.png")
    expected = undo_twice(page, expected)
    assert Journal.open(server.journal).actions == expected
    assert "UPLEFTFIRE" in page.inner_text("#details")

    resumed, page = killed_and_resumed(server, browser, page, expected)
    play(page, AFTER_RESUME, names, expected)

    # latency: 100 presses one at a time, up and down the ladder
    climbs = [
        (key, names.index(key.removeprefix("Arrow").upper()))
        for key in ["ArrowUp", "ArrowDown"] * 50
    ]
    key_latencies(page, climbs, expected, "recorder, Atari", capsys)
    screen = decode(page.evaluate("document.getElementById('frame-map').toDataURL()"))
    view = decode(page.evaluate("document.getElementById('frame-view').toDataURL()"))

    path, commands, out = finished(page, resumed)
    assert commands[1].startswith("python -m carrt.run planner=ca_rrt")
    assert f"demo.env_id={MONTEZUMA}" in commands[1] and "env=atari" in commands[1]

    # the dataset: exactly those actions, and what gymnasium's own env.step gives
    import minari

    assert path.parent == tmp_path / "outputs" / "demos" and path.name.startswith("montezuma-")
    demo = load_demo(str(path), env_id=MONTEZUMA, instance=DEMO_INSTANCE)
    assert list(demo.actions) == expected and demo.env_kwargs == ENV_KWARGS
    episode = minari.MinariDataset(path / "data")[0]
    screens, rams, views = gym_play(expected)
    assert np.array_equal(episode.actions, expected)
    assert np.array_equal(episode.observations, np.stack(views))
    assert np.array_equal(episode.infos["ram"], np.stack(rams))
    assert np.array_equal(
        episode.infos["frame_digest"], np.stack([frame_digest(s) for s in screens])
    )
    # the page showed gymnasium's last screen and the view the cloned policy reads of it
    assert np.array_equal(screen, screens[-1]) and np.array_equal(view, views[-1])
