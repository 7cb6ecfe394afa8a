"""Demonstrations: Minari storage and its checks, the scripted tester, the shipped demos, the
Hydra configs and keyboard recording (without a screen)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import hydra
import numpy as np
import pytest
from minigrid.core.world_object import Door

from carrt import record
from carrt.demos import (
    DEMO_INSTANCE,
    SHIPPED,
    DemoFileError,
    DemoMismatchError,
    DemoNotFoundError,
    Demonstration,
    demo_positions,
    load_demo,
    save_demo,
    scripted_demo,
    shipped_names,
)
from carrt.demos.shipped import NOISE
from carrt.demos.storage import MAIN_FILE, SHIPPED_DIR, demo_metadata
from carrt.sim import Simulator
from carrt.state import DROP, FORWARD, LEFT, PICKUP, RIGHT, TOGGLE

ROOT = Path(__file__).resolve().parents[1]
DUAL, CLD = "CARRT/DualHallway-v0", "CARRT/CascadingLockDoor-v0"
SHORT = Demonstration(DUAL, DEMO_INSTANCE, (RIGHT, FORWARD, FORWARD, LEFT, FORWARD), "scripted")


def replay(demo: Demonstration) -> Simulator:
    sim = Simulator.make(demo.env_id, demo.instance, **demo.env_kwargs)
    for action in demo.actions:
        sim.step(action)
    return sim


def dir_bytes(path: Path) -> int:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file())


def edit_metadata(path: Path, **carrt_fields) -> None:
    file = path / "data" / "metadata.json"
    metadata = json.loads(file.read_text())
    metadata["carrt"].update(carrt_fields)
    file.write_text(json.dumps(metadata))


# -- storage ------------------------------------------------------------------------------------


def test_save_load_round_trip(tmp_path):
    demo = Demonstration(CLD, 7, (LEFT, FORWARD, TOGGLE, FORWARD), "human", {}, "mine")
    path = save_demo(demo, tmp_path / "mine")
    assert path == tmp_path / "mine" and (path / "data" / MAIN_FILE).is_file()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp dir left
    loaded = load_demo(str(path), env_id=CLD, instance=7)
    assert loaded == demo
    meta = demo_metadata(str(path))
    assert meta["carrt"]["source"] == "human" and meta["carrt"]["carrt_version"] == "0.1.0"
    assert "person" in meta["description"] and meta["total_steps"] == 4


def test_a_relative_path_is_saved_where_it_points(tmp_path, monkeypatch):
    # the keyboard recorder's default is relative (outputs/demos/...)
    monkeypatch.chdir(tmp_path)
    path = save_demo(SHORT, Path("outputs") / "demos" / "short")
    assert path == tmp_path / "outputs" / "demos" / "short"
    assert (path / "data" / MAIN_FILE).is_file()
    assert (
        load_demo(str(path), env_id=SHORT.env_id, instance=SHORT.instance).actions == SHORT.actions
    )


def test_dataset_is_plain_minari(tmp_path, monkeypatch):
    import minari

    save_demo(SHORT, tmp_path / "short")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    dataset = minari.load_dataset("short")
    episode = dataset[0]
    n = len(SHORT.actions)
    assert list(episode.actions) == list(SHORT.actions)
    assert episode.observations["image"].shape == (n + 1, 7, 7, 3)
    assert len(episode.observations["direction"]) == n + 1
    assert len(episode.rewards) == len(episode.terminations) == len(episode.truncations) == n
    assert dataset.storage.get_episode_metadata([0]).__next__()["seed"] == DEMO_INSTANCE
    assert dataset.env_spec.id == DUAL
    # the observations are what the real env gave, step by step
    env = gym.make(DUAL)
    obs, _ = env.reset(seed=DEMO_INSTANCE)
    assert np.array_equal(obs["image"], episode.observations["image"][0])
    for i, action in enumerate(SHORT.actions, start=1):
        obs, *_ = env.step(action)
        assert np.array_equal(obs["image"], episode.observations["image"][i])
    # and names under MINARI_DATASETS_PATH load by name
    assert load_demo("short").actions == SHORT.actions


def test_save_refuses_to_overwrite(tmp_path):
    path = save_demo(SHORT, tmp_path / "d")
    before = (path / "data" / MAIN_FILE).read_bytes()
    other = Demonstration(DUAL, DEMO_INSTANCE, (LEFT,), "scripted")
    with pytest.raises(FileExistsError, match="overwrite=True"):
        save_demo(other, path)
    assert (path / "data" / MAIN_FILE).read_bytes() == before
    save_demo(other, path, overwrite=True)
    assert load_demo(str(path)).actions == (LEFT,)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d"]


def test_save_rejects_bad_demos(tmp_path):
    with pytest.raises(ValueError, match="source"):
        save_demo(Demonstration(DUAL, 1, (LEFT,), "robot"), tmp_path / "a")
    with pytest.raises(ValueError, match="not valid"):
        save_demo(Demonstration(DUAL, 1, (9,), "human"), tmp_path / "b")
    assert not list(tmp_path.iterdir())  # nothing half-written


def test_missing_name_says_where_and_how(tmp_path):
    with pytest.raises(DemoNotFoundError) as e:
        load_demo("no_such_demo")
    message = str(e.value)
    assert str(SHIPPED_DIR / "no_such_demo") in message
    assert "python -m carrt.record" in message and "dual_hallway" in message
    with pytest.raises(DemoNotFoundError, match=str(tmp_path / "gone")):
        load_demo(str(tmp_path / "gone"))


def test_missing_shipped_demo_names_the_generating_command(monkeypatch, tmp_path):
    monkeypatch.setattr("carrt.demos.storage.SHIPPED_DIR", tmp_path)
    with pytest.raises(DemoNotFoundError, match="python -m carrt.demos.make"):
        load_demo("dual_hallway")


def test_truncated_file_is_a_clear_error(tmp_path):
    original = SHIPPED_DIR / "dual_hallway"
    before = (original / "data" / MAIN_FILE).read_bytes()
    copy = tmp_path / "dual_hallway"
    shutil.copytree(original, copy)
    file = copy / "data" / MAIN_FILE
    with open(file, "r+b") as f:
        f.truncate(len(before) // 2)
    with pytest.raises(DemoFileError) as e:
        load_demo(str(copy))
    assert str(file) in str(e.value) and "truncated or corrupt" in str(e.value)
    assert (original / "data" / MAIN_FILE).read_bytes() == before


def test_corrupt_metadata_is_a_clear_error(tmp_path):
    copy = tmp_path / "d"
    shutil.copytree(SHIPPED_DIR / "dual_hallway", copy)
    (copy / "data" / "metadata.json").write_text('{"total_episodes": 1, "carrt": ')
    with pytest.raises(DemoFileError, match="metadata.json"):
        load_demo(str(copy))


def test_asked_env_and_instance_must_match():
    with pytest.raises(DemoMismatchError, match=f"{DUAL}.*env_id={CLD}"):
        load_demo("dual_hallway", env_id=CLD)
    with pytest.raises(DemoMismatchError, match="instance 1000000.*instance=3"):
        load_demo("dual_hallway", instance=3)


def test_demo_that_does_not_replay_on_its_env_is_refused(tmp_path):
    path = save_demo(SHORT, tmp_path / "d")
    # metadata and episode seed edited alike: the stored views are of instance 1_000_000
    edit_metadata(path, instance=3)
    import h5py

    with h5py.File(path / "data" / MAIN_FILE, "a") as f:
        f["episode_0"].attrs["seed"] = 3
    with pytest.raises(DemoMismatchError, match="does not match its env"):
        load_demo(str(path))
    assert load_demo(str(path), verify=False).instance == 3


def test_demo_whose_metadata_contradicts_its_episode_is_refused(tmp_path):
    path = save_demo(SHORT, tmp_path / "d")
    edit_metadata(path, instance=3)
    with pytest.raises(DemoMismatchError, match="instance 3.*seed 1000000"):
        load_demo(str(path))


def test_demo_stored_for_another_env_is_refused(tmp_path):
    path = save_demo(Demonstration(CLD, DEMO_INSTANCE, (LEFT, FORWARD), "human"), tmp_path / "d")
    edit_metadata(path, env_id=DUAL)
    with pytest.raises(DemoMismatchError, match="does not match its env"):
        load_demo(str(path))


# -- the scripted tester ------------------------------------------------------------------------


def doors_opened(demo: Demonstration) -> list[tuple[int, int]]:
    sim = replay(demo)
    return [
        (i % sim.width, i // sim.width)
        for i, obj in enumerate(sim.env.grid.grid)
        if isinstance(obj, Door) and obj.is_open
    ]


@pytest.mark.parametrize("instance", [DEMO_INSTANCE, 0, 1, 2, 3, 17, 123])
def test_dual_hallway_tester_opens_one_hallway_and_the_final_door(instance):
    demo = scripted_demo(DUAL, instance)
    assert demo.source == "scripted" and demo == scripted_demo(DUAL, instance)  # deterministic
    positions = demo_positions(demo)
    assert 110 <= len(positions) <= 160
    opened = doors_opened(demo)
    # entry (y 7) and exit (y 42) doors of one hallway (x 1-2 or x 5-6), and the final door
    assert sorted(y for _, y in opened) == [7, 42, 49]
    hallway_xs = {x for x, y in opened if y in (7, 42)}
    assert hallway_xs <= {1, 2} or hallway_xs <= {5, 6}
    assert demo.actions.count(TOGGLE) == 3  # each toggle opens a door, none is closed again
    # it walks the hallway's cells (both columns: down one, back up the other) and both rooms
    ys = {y for _, y in positions}
    assert set(range(8, 42)) <= ys and min(ys) == 1 and max(ys) == 49


def test_dual_hallway_tester_covers_about_the_papers_human():
    # the paper's person covered 134 of the 213 positions (Sec. V); both rooms' two rings, one
    # hallway's two columns, its two doors and the final door make about as many
    demo = scripted_demo(DUAL, DEMO_INSTANCE)
    positions = set(demo_positions(demo))
    assert 130 <= len(positions) <= 138
    for top, bottom in ((1, 6), (43, 48)):  # the start room and the last room
        for ring in ((1, 6), (2, 5)):  # outer and inner ring, columns low..high
            low, high = ring
            rows = (top + ring[0] - 1, bottom - ring[0] + 1)
            corners = {(low, rows[0]), (high, rows[0]), (low, rows[1]), (high, rows[1])}
            assert corners <= positions, (top, ring)


def test_dual_hallway_tester_plays_like_a_person():
    demo = scripted_demo(DUAL, DEMO_INSTANCE)
    actions = demo.actions
    assert actions.count(FORWARD) / len(actions) > 0.7
    assert PICKUP not in actions and DROP not in actions
    # never turns back and forth on the spot
    pairs = set(zip(actions, actions[1:], strict=False))
    assert (LEFT, RIGHT) not in pairs and (RIGHT, LEFT) not in pairs


def test_dual_hallway_tester_plays_the_sideways_map():
    demo = scripted_demo("CARRT/SidewaysDualHallway-v0", 5)
    assert 100 <= len(demo_positions(demo)) <= 160
    assert demo.actions.count(TOGGLE) == 3


@pytest.mark.parametrize("env_id", [CLD, "CARRT/CascadingLockDoor-3-v0"])
@pytest.mark.parametrize("instance", [DEMO_INSTANCE, 0, 2, 19, 41])
def test_cascading_lock_door_tester_ends_in_the_last_door_with_every_lock_open(env_id, instance):
    demo = scripted_demo(env_id, instance)
    sim = replay(demo)
    doors = sim.env.doors
    assert all(not d.locks and d.is_open for d in doors)
    assert tuple(int(v) for v in sim.env.agent_pos) == tuple(int(v) for v in doors[-1].cur_pos)
    # the real gymnasium env, step by step, goes through the same cells
    env = gym.make(env_id)
    env.reset(seed=instance)
    check = Simulator.make(env_id, instance)
    for action in demo.actions:
        env.step(action)
        check.step(action)
        assert tuple(env.unwrapped.agent_pos) == check.snapshot()[:2]
    assert tuple(env.unwrapped.agent_pos) == tuple(doors[-1].cur_pos)


@pytest.mark.parametrize("instance", [DEMO_INSTANCE, 0, 2, 19])
def test_cascading_lock_door_tester_looks_round_every_room(instance):
    demo = scripted_demo(CLD, instance)
    positions = set(demo_positions(demo))
    for room in range(2):
        top = room * 7 + 1
        corners = [(1, top), (6, top), (1, top + 5), (6, top + 5)]
        # every corner but one a key may stand on
        assert sum(c in positions for c in corners) >= 3, room


def test_cascading_lock_door_tester_uses_both_keys_as_the_paper_says():
    demo = scripted_demo(CLD, DEMO_INSTANCE)
    # key 0 picked up, door 0 toggled, door 1 toggled (c0 lock), key 0 dropped, key 1 picked
    # up, door 1 toggled again (open)
    used = [a for a in demo.actions if a in (PICKUP, DROP, TOGGLE)]
    assert used == [PICKUP, TOGGLE, TOGGLE, DROP, PICKUP, TOGGLE]


def test_scripted_tester_names_what_it_cannot_play():
    with pytest.raises(ValueError, match="carrt.record"):
        scripted_demo("MiniGrid-Empty-5x5-v0", 0)


# -- the shipped demonstrations -----------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_demo_loads_and_is_small(name):
    env_id, instance, _ = SHIPPED[name]
    assert instance == DEMO_INSTANCE == 1_000_000
    demo = load_demo(name, env_id=env_id, instance=instance)
    assert (demo.name, demo.env_id, demo.source) == (name, env_id, "scripted")
    # what make writes today
    assert demo == scripted_demo(env_id, instance, name=name, noise=NOISE.get(name, 0.0))
    assert dir_bytes(SHIPPED_DIR / name) < 200_000
    meta = demo_metadata(name)
    assert "scripted tester" in meta["description"] and "not a person" in meta["description"]


def test_shipped_names_are_the_generated_ones():
    assert shipped_names() == sorted(SHIPPED)


def test_make_refuses_to_overwrite_and_writes_elsewhere(tmp_path):
    from carrt.demos.make import main

    assert main(["cascading_lock_door", "--out", str(tmp_path)]) == 0
    written = tmp_path / "cascading_lock_door" / "data" / MAIN_FILE
    before = written.stat().st_mtime_ns
    assert main(["cascading_lock_door", "--out", str(tmp_path)]) == 1
    assert written.stat().st_mtime_ns == before
    assert load_demo(str(tmp_path / "cascading_lock_door")).source == "scripted"


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_demo_configs_instantiate(name):
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"demo={name}"])
    demo = hydra.utils.instantiate(cfg.demo)
    assert isinstance(demo, Demonstration)
    assert (demo.env_id, demo.instance, demo.name) == SHIPPED[name][:2] + (name,)


# -- recording by keyboard ----------------------------------------------------------------------


def test_recorder_maps_keys_to_actions_and_ends_on_escape():
    env = gym.make(DUAL)
    recorder = record.Recorder(env, DUAL, DEMO_INSTANCE, {})
    keys = ["right", "up", "up", "left", "a", "space", "tab", "left shift", "escape", "up"]
    results = [recorder.handle_key(k) for k in keys]
    assert results == [True] * 8 + [False, False]
    assert recorder.actions == [RIGHT, FORWARD, FORWARD, LEFT, TOGGLE, PICKUP, DROP]
    demo = recorder.demonstration("x")
    assert demo.source == "human" and demo.instance == DEMO_INSTANCE
    assert replay(demo).snapshot()[:2] == tuple(env.unwrapped.agent_pos)


@pytest.mark.filterwarnings("ignore:The system font")  # minigrid's window title font
def test_recorder_window_loop_reads_pygame_key_presses(monkeypatch):
    import pygame

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")  # a window nobody sees
    pygame.display.init()
    try:
        for key in (pygame.K_UP, pygame.K_RIGHT, pygame.K_SPACE, pygame.K_ESCAPE, pygame.K_UP):
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=key))
        env = gym.make(DUAL, render_mode="human")
        recorder = record.Recorder(env, DUAL, 5, {})
        recorder.run()
        env.close()
    finally:
        pygame.display.quit()
    assert recorder.actions == [FORWARD, RIGHT, TOGGLE] and recorder.ending == "ended by escape"


@pytest.mark.filterwarnings("ignore:The system font")
def test_record_saves_what_was_played(tmp_path, monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setattr(record, "display_problem", lambda: None)

    def play(self):
        for key in ["up", "up", "right", "up", "escape"]:
            self.handle_key(key)

    monkeypatch.setattr(record.Recorder, "run", play)
    out = tmp_path / "rec"
    argv = ["env=dual_hallway", "instance=1000003", f"out={out}"]
    assert record.main(argv) == 0
    demo = load_demo(str(out), env_id=DUAL, instance=1000003)
    assert demo.actions == (FORWARD, FORWARD, RIGHT, FORWARD) and demo.source == "human"
    assert record.main(argv) == 1  # never overwrites


def test_record_composes_every_env_of_conf():
    for env in ("dual_hallway", "cascading_lock_door", "sideways", "minigrid"):
        cfg = record.compose_config([f"env={env}", "instance=1000002"])
        assert cfg.env.name == env and cfg.instance == 1000002 and cfg.out is None
    assert record.main(["instance=-1"]) == record.EXIT_USAGE


def test_record_without_a_display_says_so():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.pop("SDL_VIDEODRIVER", None)
    proc = subprocess.run(
        [sys.executable, "-m", "carrt.record", "env=dual_hallway", "instance=1000001"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode != 0
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, proc.stderr
    assert "needs a screen" in lines[0] and "xvfb-run" in lines[0]
    assert not (ROOT / "outputs" / "demos" / "dual_hallway_1000001").exists()


@pytest.mark.parametrize("env_id", [DUAL, CLD])
def test_the_shipped_demonstrations_end_where_the_authors_rules_end_the_episode(env_id):
    # they end by stepping onto the final door, so that they replay whole under both rule
    # sets, through the same cells on their instance: HS-RRT replays them under either
    demo = scripted_demo(env_id, DEMO_INSTANCE)
    paths = {}
    for rules, ends in (("ours", []), ("authors", [len(demo.actions) - 1])):
        sim = Simulator.make(env_id, DEMO_INSTANCE, rules=rules)
        paths[rules], ended = [sim.agent], []
        for i, action in enumerate(demo.actions):
            if sim.step(action):
                ended.append(i)
            paths[rules].append(sim.agent)
        assert ended == ends, rules
    assert paths["ours"] == paths["authors"]


def test_the_noisy_tester_plays_the_same_states_with_hesitations():
    clean = scripted_demo(DUAL, DEMO_INSTANCE)
    noisy = scripted_demo(DUAL, DEMO_INSTANCE, noise=0.15)
    assert noisy == scripted_demo(DUAL, DEMO_INSTANCE, noise=0.15)  # deterministic
    assert noisy != scripted_demo(DUAL, DEMO_INSTANCE, noise=0.15, noise_seed=1)
    assert len(noisy.actions) > len(clean.actions)
    pairs = set(zip(noisy.actions, noisy.actions[1:], strict=False))
    assert (LEFT, RIGHT) in pairs or (RIGHT, LEFT) in pairs

    def states(demo):
        sim = Simulator.make(demo.env_id, demo.instance)
        out = [sim.snapshot()]
        for action in demo.actions:
            sim.step(action)
            if sim.snapshot() != out[-1]:
                out.append(sim.snapshot())
        return out

    # the hesitations leave the trajectory as it was: every state of the clean play is met,
    # and the same cells in the same order
    clean_states = states(clean)
    noisy_states = states(noisy)
    assert set(clean_states) <= set(noisy_states)
    assert demo_positions(noisy) == demo_positions(clean)
    with pytest.raises(ValueError, match="noise"):
        scripted_demo(DUAL, DEMO_INSTANCE, noise=1.5)
