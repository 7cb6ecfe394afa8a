"""The browser recorder (`python -m carrt.record --web`): its journal, its server's refusals,
its command line, and a real headless Chromium playing a demonstration through the page."""

from __future__ import annotations

import base64
import io
import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import httpx
import numpy as np
import pytest

with warnings.catch_warnings():  # starlette's note on httpx, which its client still runs on
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient
from helpers import (
    ROOT,
    Server,
    browser,
    env_vars,
    finished,
    key_latencies,
    killed_and_resumed,
    open_page,
    press,
    undo_twice,
)
from starlette.websockets import WebSocketDisconnect

from carrt import record
from carrt.demos import DEMO_INSTANCE, load_demo
from carrt.recorder.cli import run_overrides
from carrt.recorder.games import MinigridGame, make_game
from carrt.recorder.journal import Journal, JournalError, hold
from carrt.recorder.recording import Recording, as_json
from carrt.recorder.server import BINARY_FRAME, build_app
from carrt.state import DONE, DROP, FORWARD, LEFT, PICKUP, RIGHT, TOGGLE

assert browser  # the module-scoped Chromium fixture, shared from tests/helpers.py
DUAL = "CARRT/DualHallway-v0"
SETUP = {
    "env": "dual_hallway",
    "env_id": DUAL,
    "instance": DEMO_INSTANCE,
    "env_kwargs": {"rules": "ours"},
    "tile_size": 8,
    "run_overrides": [],
}
TOKEN = "t0ken"


def decode_png(data: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


# -- the journal --------------------------------------------------------------------------------


def test_the_journal_reads_back_its_steps_and_undos_in_order(tmp_path):
    journal = Journal.create(tmp_path / "j.jsonl", {"game": "minigrid", "setup": SETUP})
    for action in (FORWARD, RIGHT, FORWARD):
        journal.step(action)
    assert journal.undo() == FORWARD
    journal.step(TOGGLE)
    again = Journal.open(journal.path)
    assert again.actions == [FORWARD, RIGHT, TOGGLE] == journal.actions
    assert again.header["setup"] == SETUP and again.finished is None and again.dropped == 0
    lines = journal.path.read_text().splitlines()
    assert json.loads(lines[4]) == {"undo": 3} and len(lines) == 6
    journal.finish("somewhere")
    assert Journal.open(journal.path).finished == "somewhere"


def test_a_partial_last_line_is_dropped_and_the_journal_continues_cleanly(tmp_path):
    journal = Journal.create(tmp_path / "j.jsonl", {"setup": SETUP})
    journal.step(FORWARD)
    with open(journal.path, "a") as f:  # a crash in the middle of a write
        f.write('{"action": 1, "st')
    again = Journal.open(journal.path)
    assert again.dropped == 1 and again.actions == [FORWARD]
    again.step(LEFT)
    assert Journal.open(journal.path).actions == [FORWARD, LEFT]


@pytest.mark.parametrize(
    "lines, message",
    [
        (['{"format": "other"}'], "not a carrt recording journal"),
        (['{"format": "carrt.record.journal/1"}', '{"step": 2, "action": 1}'], "line 2"),
        (['{"format": "carrt.record.journal/1"}', '{"undo": 1}'], "undo of step 1"),
        (['{"format": "carrt.record.journal/1"}', "nonsense"], "line 2, is not JSON"),
        (['{"format": "carrt.record.journal/1"}', '{"jump": 1}'], "unknown entry"),
    ],
)
def test_a_journal_that_is_not_one_is_refused_naming_the_line(tmp_path, lines, message):
    path = tmp_path / "j.jsonl"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(JournalError, match=message):
        Journal.open(path)


def test_a_journal_is_never_overwritten(tmp_path):
    first = Journal.create(tmp_path / "j.jsonl", {"setup": SETUP})
    first.step(FORWARD)
    with pytest.raises(FileExistsError):
        Journal.create(first.path, {"setup": SETUP})
    second = Journal.create_unique(tmp_path, "j", {"setup": SETUP})
    assert second.path.name == "j-1.jsonl" and Journal.open(first.path).actions == [FORWARD]


@pytest.mark.parametrize(
    "env_id, kwargs",
    [(DUAL, {}), ("CARRT/CascadingLockDoor-v0", {}), ("MiniGrid-DoorKey-8x8-v0", {})],
)
def test_the_frames_are_minigrids_own_pixel_for_pixel(env_id, kwargs):
    """The frames drawn from their tiles are minigrid's get_frame and get_pov_render, along a
    random walk that opens doors and carries keys; each tile is sent once."""
    setup = {**SETUP, "env_id": env_id, "env_kwargs": kwargs, "tile_size": 12}
    game = make_game("minigrid", setup)
    rng = np.random.default_rng(0)
    actions = rng.choice([LEFT, RIGHT, FORWARD, FORWARD, PICKUP, DROP, TOGGLE], size=300)
    for step, action in enumerate(actions):
        if game.ended():
            break
        game.step(int(action))
        if step % 7 == 0 or action in (PICKUP, DROP, TOGGLE):
            frames = {k: game.sheet.image(v) for k, v in game.frames().items()}
            assert np.array_equal(frames["map"], game.base.get_frame(highlight=True, tile_size=12))
            assert np.array_equal(frames["view"], game.base.get_pov_render(8))
    assert len(game.found) > 5
    assert len(game.tiles) == len({t.tobytes() for t in game.tiles}) < 300


# -- the server, through starlette's test client ------------------------------------------------


@pytest.fixture
def served(tmp_path):
    game = make_game("minigrid", SETUP)
    journal = Journal.create(
        tmp_path / "journals" / "j.jsonl", {"game": "minigrid", "setup": SETUP}
    )
    recording = Recording(game, journal, "mine", tmp_path)
    client = TestClient(build_app(recording, TOKEN))
    return recording, client


def post(client, name, body, token=TOKEN):
    content = body if isinstance(body, bytes) else json.dumps(body).encode()
    return client.post(f"/api/{name}?token={token}", content=content)


def start(client):
    answer = post(client, "start", {"session": None})
    assert answer.status_code == 200, answer.text
    return answer.json()["session"]


def unpack(data: bytes) -> tuple[dict, dict[str, np.ndarray]]:
    """The page's websocket answer: its head, and the arrays of the pixels it points to (by
    where they stand: "frames.<name>", "tiles.<index>")."""
    length = int.from_bytes(data[:4], "little")
    head = json.loads(data[4 : 4 + length])
    body = np.frombuffer(data[4 + length :], dtype=np.uint8)
    arrays = {}
    for where in ("frames", "tiles"):
        for name, p in head.get(where, {}).items():
            if "pixels" in p:
                n = p["width"] * p["height"] * 3
                raw = body[p["pixels"] : p["pixels"] + n]
                arrays[f"{where}.{name}"] = raw.reshape(p["height"], p["width"], 3)
    return head, arrays


def socket_send(ws, name: str, body) -> tuple[dict, dict[str, np.ndarray]]:
    ws.send_text(f"{name} {body if isinstance(body, str) else json.dumps(body)}")
    return unpack(ws.receive_bytes())


def test_the_pages_websocket_plays_the_http_messages_with_raw_pixels(served):
    """The page's messages over its websocket: the same answers as by HTTP, the tiles and
    frames as raw pixels after the head, and the same refusals (each changing nothing)."""
    recording, client = served
    with client.websocket_connect(f"/api/socket?token={TOKEN}") as ws:
        head, arrays = socket_send(ws, "start", {"session": None})
        assert head["code"] == 200 and head["steps"] == 0 and head["title"].startswith(DUAL)
        session = head["session"]
        tiles = recording.game.tiles
        assert len(tiles) == len(head["tiles"]) > 0
        assert all(np.array_equal(arrays[f"tiles.{i}"], t) for i, t in enumerate(tiles))
        held = len(tiles)
        head, arrays = socket_send(ws, "key", {"session": session, "key": "ArrowUp", "step": 0})
        assert head["code"] == 200 and head["steps"] == 1 and head["served_ms"] >= 0
        assert recording.journal.actions == [FORWARD]
        # only the tiles the page does not hold yet
        assert sorted(map(int, head["tiles"])) == list(range(held, len(tiles)))
        assert all(np.array_equal(arrays[f"tiles.{i}"], tiles[int(i)]) for i in head["tiles"])
        by_http = as_json(recording.state())
        assert {k: head[k] for k in ("steps", "status", "frames", "ended")} == {
            k: by_http[k] for k in ("steps", "status", "frames", "ended")
        }
        journal = recording.journal.path.read_bytes()
        refusals = [
            ("key", "{not json", 400, "not JSON"),
            ("teleport", "{}", 400, "unknown message 'teleport'"),
            ("key", {"session": session, "key": "q", "step": 1}, 400, "plays no action"),
            ("key", {"session": session, "key": "ArrowUp", "step": 0}, 409, "reload"),
            ("key", {"session": "another", "key": "ArrowUp", "step": 1}, 409, "one recording"),
        ]
        for name, body, code, names in refusals:
            head, arrays = socket_send(ws, name, body)
            assert head["code"] == code and names in head["error"] and not arrays, head
        ws.send_bytes(b"key {}")
        head, _ = unpack(ws.receive_bytes())
        assert head["code"] == 400 and head["error"] == BINARY_FRAME
        assert recording.journal.path.read_bytes() == journal and recording.steps == 1
        head, _ = socket_send(ws, "undo", {"session": session, "step": 1})
        assert head["code"] == 200 and head["steps"] == 0 and recording.journal.actions == []


def test_a_websocket_without_the_token_or_from_another_origin_is_refused(served):
    recording, client = served
    for query in ("", "?token=", "?token=wrong"):
        with pytest.raises(WebSocketDisconnect) as refused:
            with client.websocket_connect(f"/api/socket{query}"):
                pass
        assert refused.value.code == 1008
    # another page (any site the tester has open reaches 127.0.0.1 too), the token guessed
    for origin in ("http://elsewhere.example", "http://testserver.example", "null"):
        with pytest.raises(WebSocketDisconnect):
            with client.websocket_connect(f"/api/socket?token={TOKEN}", headers={"origin": origin}):
                pass
    assert recording.session is None
    with client.websocket_connect(
        f"/api/socket?token={TOKEN}", headers={"origin": "http://testserver"}
    ) as ws:
        head, _ = socket_send(ws, "start", {"session": None})
        assert head["code"] == 200 and recording.session == head["session"]


def test_every_request_without_the_token_gets_a_403(served):
    recording, client = served
    before = recording.journal.path.read_bytes()
    for token in ("", "wrong", TOKEN + "x"):
        query = f"?token={token}" if token else ""
        assert client.get(f"/{query}").status_code == 403
        assert client.get(f"/api/state{query}").status_code == 403
        refused = client.post(f"/api/start{query}", content=b'{"session": null}')
        assert refused.status_code == 403 and "token" in refused.text
    assert recording.session is None and recording.journal.path.read_bytes() == before
    page = client.get(f"/?token={TOKEN}")
    assert page.status_code == 200 and "carrt recorder" in page.text
    assert page.headers["referrer-policy"] == "no-referrer"


@pytest.mark.parametrize(
    "name, body, names",
    [
        ("key", b"{not json", "not JSON"),
        ("key", b"[1, 2]", "JSON object"),
        ("key", {"session": "S", "step": 1}, "missing fields ['key']"),
        ("key", {"session": "S", "key": "ArrowUp", "step": 1, "x": 1}, "unknown fields ['x']"),
        ("key", {"session": "S", "key": 38, "step": 1}, "key.key must be a string, not 38"),
        ("key", {"session": "S", "key": "ArrowUp", "step": True}, "key.step must be an integer"),
        ("key", {"session": "S", "key": "q", "step": 1}, "key 'q' plays no action"),
        ("undo", {"session": "S", "step": "1"}, "undo.step must be an integer"),
        ("teleport", {"session": "S"}, "unknown message 'teleport'"),
        ("key", b"{" + b" " * 5000 + b"}", "more than 4096"),
    ],
)
def test_a_malformed_or_unknown_message_gets_a_400_naming_it_and_changes_nothing(
    served, name, body, names
):
    recording, client = served
    session = start(client)
    assert post(client, "key", {"session": session, "key": "ArrowUp", "step": 0}).status_code == 200
    if isinstance(body, dict) and body.get("session") == "S":
        body = {**body, "session": session}
    journal, state = recording.journal.path.read_bytes(), recording.state()
    answer = post(client, name, body)
    assert answer.status_code == 400 and names in answer.json()["error"], answer.text
    assert recording.journal.path.read_bytes() == journal and recording.state() == state


def test_one_recording_per_server(served):
    recording, client = served
    session = start(client)
    second = post(client, "start", {"session": None})
    assert second.status_code == 409 and "one recording per server" in second.json()["error"]
    other = post(client, "key", {"session": "another", "key": "ArrowUp", "step": 0})
    assert other.status_code == 409 and recording.steps == 0
    # the page that owns it rejoins with its session (a reloaded tab)
    assert post(client, "start", {"session": session}).json()["session"] == session


def test_a_message_from_a_page_that_missed_a_step_is_refused(served):
    recording, client = served
    session = start(client)
    assert post(client, "key", {"session": session, "key": "ArrowUp", "step": 0}).status_code == 200
    again = post(client, "key", {"session": session, "key": "ArrowUp", "step": 0})  # sent twice
    assert again.status_code == 409 and "reload" in again.json()["error"]
    assert recording.journal.actions == [FORWARD]


def test_keys_undo_and_finish_make_the_dataset_named_by_its_content(served, tmp_path):
    recording, client = served
    session = start(client)
    assert post(client, "undo", {"session": session, "step": 0}).status_code == 409
    keys = ["ArrowUp", "ArrowRight", "ArrowUp", "ArrowLeft", "PageUp", "Tab", "Shift"]
    keys += ["PageDown", " ", "Enter", "ArrowUp"]
    for step, key in enumerate(keys):
        answer = post(client, "key", {"session": session, "key": key, "step": step})
        assert answer.status_code == 200 and answer.json()["steps"] == step + 1
    undone = post(client, "undo", {"session": session, "step": len(keys)}).json()
    assert undone["steps"] == len(keys) - 1
    played = [FORWARD, RIGHT, FORWARD, LEFT, PICKUP, PICKUP, DROP, DROP, TOGGLE, DONE]
    assert recording.journal.actions == played
    # undo replays from the start: the same state as the actions played afresh
    fresh = make_game("minigrid", SETUP)
    fresh.play(played)
    assert recording.game.status() == fresh.status()
    for name, frame in recording.game.frames().items():
        again = fresh.frames()[name]
        assert np.array_equal(recording.game.sheet.image(frame), fresh.sheet.image(again))

    answer = post(client, "finish", {"session": session, "step": len(played)})
    assert answer.status_code == 200, answer.text
    finished = answer.json()["finished"]
    path = Path(finished["path"])
    assert re.fullmatch(r"mine-[0-9a-f]{12}", path.name) and path.parent == tmp_path
    demo = load_demo(str(path), env_id=DUAL, instance=DEMO_INSTANCE)
    assert demo.actions == tuple(played) and demo.source == "human"
    assert Journal.open(recording.journal.path).finished == str(path)
    assert finished["commands"]["train"].startswith("python -m carrt.train demo.name=")
    assert f"demo.name={path}" in finished["commands"]["run"]
    late = post(client, "key", {"session": session, "key": "ArrowUp", "step": len(played)})
    assert late.status_code == 409 and "finished" in late.json()["error"]
    # the same recording saved again is the same dataset, kept as it is
    stamp = (path / "data" / "main_data.hdf5").stat().st_mtime_ns
    again = recording.game.save(played, "mine", tmp_path)
    assert again.path == path and "kept" in again.note
    assert (path / "data" / "main_data.hdf5").stat().st_mtime_ns == stamp


def test_a_foreign_dataset_under_the_name_is_never_overwritten(served, tmp_path):
    recording, client = served
    session = start(client)
    post(client, "key", {"session": session, "key": "ArrowUp", "step": 0})
    name = recording.game.save([FORWARD], "mine", tmp_path / "elsewhere").path.name
    shutil.copytree(
        recording.game.save([RIGHT], "other", tmp_path / "elsewhere").path, tmp_path / name
    )
    answer = post(client, "finish", {"session": session, "step": 1})
    assert answer.status_code == 500 and "holds another demonstration" in answer.json()["error"]
    assert "--finish" in answer.json()["error"]
    assert load_demo(str(tmp_path / name)).actions == (RIGHT,)  # untouched
    assert Journal.open(recording.journal.path).finished is None


def test_an_empty_recording_cannot_be_finished(served):
    recording, client = served
    session = start(client)
    answer = post(client, "finish", {"session": session, "step": 0})
    assert answer.status_code == 409 and "at least one action" in answer.json()["error"]


# -- the command line ---------------------------------------------------------------------------


def test_flags_stand_anywhere_among_the_overrides():
    words = ["env=dual_hallway", "demo.name=mine", "instance=1000001"]
    forms = [
        ["--web", "--port", "0", *words],
        [words[0], "--web", words[1], "--port=0", words[2]],
        [*words, "--port", "0", "--web"],
    ]
    for form in forms:
        ns, overrides = record.parse_args(form)
        assert ns.web and ns.port == 0 and overrides == words, form
    assert run_overrides(["env=minigrid", "env.id=MiniGrid-Empty-5x5-v0", "demo.name=x"]) == [
        "env=minigrid",
        "env.id=MiniGrid-Empty-5x5-v0",
    ]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--web", "instance=-1"], "instance=-1 is not valid"),
        (["--web", "demo.name=a/b"], "demo.name='a/b' is not a recording name"),
        (["--web", "out=somewhere"], "out=somewhere is the keyboard recorder's"),
        (["--web", "env.id=CARRT/Nope-v0"], "is not a registered env"),
        (["--web", "--port", "70000"], "--port 70000 is not a port"),
        (["--port", "1", "env=dual_hallway"], "add --web"),
        (["--finish", "nowhere.jsonl"], "no journal at nowhere.jsonl"),
        (["--web", "--bogus"], "unrecognized arguments: --bogus"),
    ],
)
def test_bad_input_gets_one_message_and_writes_nothing(
    tmp_path, monkeypatch, capsys, argv, message
):
    monkeypatch.chdir(tmp_path)
    assert record.main(argv) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert not any(tmp_path.iterdir())


def test_a_missing_websocket_library_is_named_before_anything_is_written(
    tmp_path, monkeypatch, capsys
):
    import carrt.recorder.cli as cli

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli, "find_spec", lambda name: None if name == "wsproto" else object())
    assert record.main(["--web", "env=dual_hallway"]) == 2
    err = capsys.readouterr().err
    assert "needs wsproto" in err and "make setup" in err, err
    assert not any(tmp_path.iterdir())


def test_a_journal_in_use_by_another_recorder_is_refused(tmp_path, capsys):
    journal = Journal.create(tmp_path / "j.jsonl", {"game": "minigrid", "setup": SETUP})
    journal.step(FORWARD)
    held = hold(journal.path)  # as a running recorder holds it
    try:
        for flag in ("--resume", "--finish"):
            assert record.main([flag, str(journal.path)]) == 2
            assert "in use by another recorder" in capsys.readouterr().err
    finally:
        held.release()
    assert Journal.open(journal.path).actions == [FORWARD]
    assert not [p for p in tmp_path.iterdir() if p.is_dir()]  # no dataset


def readme_section() -> str:
    text = (ROOT / "README.md").read_text()
    return text.split("### Recording a demonstration in a browser", 1)[1].split("\n## ", 1)[0]


def readme_blocks() -> list[str]:
    return re.findall(r"```\n(.*?)```", readme_section(), flags=re.S)


def readme_commands(prefix: str) -> list[str]:
    """The README section's commands that start with `prefix`."""
    commands = [line.split("  #", 1)[0].strip() for line in "\n".join(readme_blocks()).splitlines()]
    return [c for c in commands if c.startswith(prefix)]


def shell(script: str, cwd: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    """`script` in bash, with `python` the interpreter running the tests."""
    env = env_vars()
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return subprocess.run(
        ["bash", "-euo", "pipefail", "-c", script],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def workflow_blocks() -> tuple[str, str]:
    """The README's train-and-run block and its comparison block."""
    (train,) = [b for b in readme_blocks() if "python -m carrt.train" in b]
    (compare,) = [b for b in readme_blocks() if "python -m carrt.aggregate" in b]
    return train, compare


def record_as_the_readme_does(cwd: Path) -> str:
    """Every record command of the README, as written, in `cwd`: each `--web` form (flags
    before, between and after the overrides) serves, takes a key and leaves a journal when
    stopped; `--resume` continues the first; `--finish` makes its dataset. Returns what
    `--finish` printed. (The Atari forms: tests/test_record_web_atari.py.)"""
    web = [c for c in readme_commands("python -m carrt.record") if "env=atari" not in c]
    first = None
    for command in web:
        words = shlex.split(command)[3:]
        if "--finish" in words or "--resume" in words:
            continue
        server = Server(words, cwd)
        session = server.post("start", {"session": None}).json()["session"]
        assert server.post("key", {"session": session, "key": "ArrowUp", "step": 0}).is_success
        server.kill(signal.SIGINT)
        assert "--resume" in server.rest() and Journal.open(server.journal).actions == [FORWARD]
        first = first or server.journal
    (resume,) = [c for c in web if "--resume" in c]
    (finish,) = [c for c in web if "--finish" in c]
    assert Path(cwd, shlex.split(resume)[-1]) == first == Path(cwd, shlex.split(finish)[-1])
    server = Server(shlex.split(resume)[3:], cwd)
    assert server.state()["steps"] == 1
    server.kill(signal.SIGINT)
    done = shell(finish, cwd)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_the_readmes_workflow_runs_as_written(tmp_path):
    """Record (every form the README shows), then the README's train and run commands, as
    written; the comparison with its seeds cut to two (the slow test runs it whole)."""
    printed = record_as_the_readme_does(tmp_path)
    path = re.search(r"The dataset: (\S+)", printed).group(1)
    assert load_demo(str(tmp_path / path)).actions == (FORWARD,)
    # what the page and the terminal show is the README's train and run forms
    shown = re.findall(r"(python -m carrt\.(?:train|run) .*)", printed)
    written = readme_commands("python -m carrt.train") + readme_commands(
        "python -m carrt.run planner=ca_rrt env=dual_hallway demo"
    )
    assert [c.replace(path, "$DEMO") for c in shown] == written
    train, compare = workflow_blocks()
    assert compare.count("seed=range(20)") == 2
    done = shell(train + compare.replace("seed=range(20)", "seed=range(2)"), tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "ca_rrt on CARRT/DualHallway-v0" in done.stdout
    summary = (tmp_path / "outputs" / "compare" / "summary.md").read_text()
    assert "ca_rrt [mine]" in summary and "weighted_rrt" in summary


@pytest.mark.slow
def test_the_readmes_comparison_runs_whole(tmp_path):
    record_as_the_readme_does(tmp_path)
    train, compare = workflow_blocks()
    done = shell(train + compare, tmp_path, timeout=3600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "ca_rrt [mine]" in (tmp_path / "outputs" / "compare" / "summary.md").read_text()


def test_help_names_the_browser_recorder():
    proc = subprocess.run(
        [sys.executable, "-m", "carrt.record", "env=dual_hallway", "--help"],
        env=env_vars(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0 and "--web" in proc.stdout and "--resume" in proc.stdout


def test_another_host_is_served_with_a_warning(tmp_path):
    server = Server(["--web", "--host", "127.0.0.2", f"demos_dir={tmp_path}"], tmp_path)
    assert "warning: serving on 127.0.0.2" in "".join(server.output)
    assert server.base.startswith("http://127.0.0.2:") and server.state()["steps"] == 0
    server.kill(signal.SIGTERM)


# -- a real browser -----------------------------------------------------------------------------


def decode(data_url: str) -> np.ndarray:
    return decode_png(base64.b64decode(data_url.split(",", 1)[1]))


def save_screenshot(page, path: Path) -> None:
    """The README's picture of the page; rewritten only when its pixels change."""
    from PIL import Image

    shot = page.screenshot()
    if path.exists():
        old = np.asarray(Image.open(path).convert("RGB"))
        new = np.asarray(Image.open(io.BytesIO(shot)).convert("RGB"))
        if old.shape == new.shape and np.array_equal(old, new):
            return
    path.write_bytes(shot)


# keys as playwright names them, and the action each plays (minigrid's manual control)
KEYS = {
    "ArrowUp": FORWARD,
    "ArrowLeft": LEFT,
    "ArrowRight": RIGHT,
    "Space": TOGGLE,
    "Tab": PICKUP,
    "PageUp": PICKUP,
    "Shift": DROP,
    "PageDown": DROP,
    "Enter": DONE,
}
# a walk on DualHallway's instance 1,000,000 that presses every key of the legend in its start
# room, then opens the right hallway's door and walks in (the screenshot), then turns round
START_ROOM = ["ArrowUp", "ArrowLeft", "ArrowUp", "ArrowUp", "ArrowLeft", "ArrowUp", "Space"]
START_ROOM += ["Tab", "Shift", "PageUp", "PageDown", "Enter"]  # two of them undone
TO_THE_HALLWAY = ["ArrowRight", "ArrowUp", "ArrowUp", "ArrowLeft", "ArrowUp", "ArrowRight"]
TO_THE_HALLWAY += ["ArrowUp", "ArrowLeft", "ArrowUp", "ArrowRight", "Space", "ArrowUp"]
TO_THE_HALLWAY += ["ArrowUp", "ArrowUp", "ArrowUp", "ArrowUp"]
AFTER_RESUME = ["ArrowRight", "ArrowRight", "ArrowUp", "ArrowUp", "ArrowLeft", "ArrowUp"]


def test_a_demonstration_played_in_chromium(browser, tmp_path, capsys):
    # in a dir of its own, so that the page (and the screenshot) shows the default paths
    words = ["--web", "env=dual_hallway", f"instance={DEMO_INSTANCE}", "demo.name=browser"]
    server = Server(words, tmp_path)
    page = open_page(browser, server.url)
    assert page.inner_text("#total") == "213"
    legend = page.inner_text("#legend")
    assert all(word in legend for word in ("Space", "Tab / PgUp", "Shift / PgDn", "Backspace"))
    expected: list[int] = []
    for key in START_ROOM:
        expected.append(KEYS[key])
        press(page, key, len(expected))
    expected = undo_twice(page, expected)
    assert Journal.open(server.journal).actions == expected
    for key in TO_THE_HALLWAY:
        expected.append(KEYS[key])
        press(page, key, len(expected))
    save_screenshot(page, ROOT / "docs" / "recorder.png")

    # refused, each changing nothing: no token, a malformed message, a second recording
    assert httpx.get(f"{server.base}/?token=", timeout=60).status_code == 403
    assert server.post("start", {"session": None}, token="guess").status_code == 403
    malformed = server.post("key", b'{"session": 1, "key": "ArrowUp"}')
    assert malformed.status_code == 400 and "missing fields ['step']" in malformed.json()["error"]
    second = server.post("start", {"session": None})
    assert second.status_code == 409 and "one recording per server" in second.json()["error"]
    stranger = browser.new_page(bypass_csp=True)
    stranger.goto(server.url)  # another browser's page: refused, shown on it
    stranger.wait_for_function("window.carrtSteps === -2")
    assert "one recording per server" in stranger.inner_text("#error")
    assert server.state()["steps"] == len(expected)

    resumed, page = killed_and_resumed(server, browser, page, expected)
    for key in AFTER_RESUME:
        expected.append(KEYS[key])
        press(page, key, len(expected))

    # latency: 100 presses one at a time, left and right
    turns = [(key, KEYS[key]) for key in ["ArrowLeft", "ArrowRight"] * 50]
    key_latencies(page, turns, expected, "recorder", capsys)
    view = decode(page.evaluate("document.getElementById('frame-view').toDataURL()"))

    path, commands, out = finished(page, resumed)
    assert commands[1] in out
    assert commands[1].startswith("python -m carrt.run planner=ca_rrt env=dual_hallway")

    # the dataset: exactly those actions, and the observations minigrid's own step gives
    import minari

    assert path.parent == tmp_path / "outputs" / "demos" and path.name.startswith("browser-")
    demo = load_demo(str(path), env_id=DUAL, instance=DEMO_INSTANCE)
    assert list(demo.actions) == expected
    episode = minari.MinariDataset(path / "data")[0]
    env = gym.make(DUAL, rules="ours")
    obs, _ = env.reset(seed=DEMO_INSTANCE)
    images, directions = [obs["image"]], [obs["direction"]]
    for action in expected:
        obs, *_ = env.step(action)
        images.append(obs["image"])
        directions.append(obs["direction"])
    assert np.array_equal(episode.actions, expected)
    assert np.array_equal(episode.observations["image"], np.stack(images))
    assert np.array_equal(episode.observations["direction"], directions)
    # the page's first-person frame is the view the cloned policy learns from, pixel for pixel
    assert np.array_equal(view, env.unwrapped.get_pov_render(tile_size=8))
    assert isinstance(make_game("minigrid", SETUP), MinigridGame)
