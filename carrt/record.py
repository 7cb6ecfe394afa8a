"""Record a demonstration by playing a map at the keyboard, in minigrid's window.

    python -m carrt.record env=dual_hallway instance=1000000
    python -m carrt.record env=cascading_lock_door instance=1000001 out=outputs/demos/mine
    python -m carrt.record env=minigrid env.id=MiniGrid-DoorKey-8x8-v0 instance=1000000

Keys, as in minigrid's manual control: left/right turn, up goes forward, space toggles (opens a
door), tab or page-up picks up, shift or page-down drops, enter is `done`. Escape, or closing
the window, ends the recording; every action played is then saved as a Minari dataset at `out`
(default outputs/demos/<env>_<instance>) with source "human", which `carrt.demos.load_demo`
loads by its path. An existing `out` is refused before the window opens, so nothing is ever
overwritten. Record on an instance outside every sweep's seed range (the default, 1_000_000,
is the shipped demonstrations' instance), so that no evaluation run sees the recorded map.

The overrides are Hydra's; `env` is a group of conf/env. Needs a screen: without one it exits
with a message saying how to run it.

In a browser, on a machine without a screen (carrt/recorder/):

    python -m carrt.record --web env=dual_hallway demo.name=mine
    python -m carrt.record --web --port 8765 env=cascading_lock_door instance=1000001
    python -m carrt.record --web env=atari demo.name=mine    (Montezuma's Revenge)
    python -m carrt.record --resume outputs/demos/journals/mine.jsonl
    python -m carrt.record --finish outputs/demos/journals/mine.jsonl

`--web` serves the recording page on 127.0.0.1 (a free port, or `--port N`) and prints its
URL, which carries a random token. The page shows the map and the first-person view the cloned
policy learns from, takes the same keys (the page lists them; Backspace or Ctrl+Z undoes the
last step), counts the steps and the positions found, and its Finish button saves the Minari
dataset `<demos_dir>/<demo.name>-<digest>` (demo.name defaults to <env>_<instance>; the digest
is of the recording's content, as a checkpoint's name is, so no dataset is ever overwritten),
checks that it replays exactly, and shows the commands that train on it and run CA-RRT with
it. On an Atari game (`env=atari`) the page shows the screen and the 56x56 window around the
player, the arrows are the joystick and Space is fire, held together for the combined actions
(UPRIGHT, RIGHTFIRE, ...), N waits a step, and the dataset is replayed through gymnasium's
`env.step`. Every step goes to a journal (`<demos_dir>/journals/*.jsonl`) as it is taken: `--resume
JOURNAL` continues a recording whose server stopped, `--finish JOURNAL` saves it without a
browser. `--host ADDRESS` serves on another address than 127.0.0.1, with a warning. Flags may
stand before, between or after the overrides.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym

from carrt.checks import integer
from carrt.demos import Demonstration, save_demo
from carrt.recorder.config import RecordConfig, compose_config  # noqa: F401  (carrt.record's API)
from carrt.state import ACTION_NAMES, DONE, DROP, FORWARD, LEFT, PICKUP, RIGHT, TOGGLE

# pygame key names -> minigrid actions (minigrid.manual_control.ManualControl's, plus aliases)
KEY_TO_ACTION = {
    "left": LEFT,
    "right": RIGHT,
    "up": FORWARD,
    "space": TOGGLE,
    "tab": PICKUP,
    "page up": PICKUP,
    "pageup": PICKUP,
    "left shift": DROP,
    "right shift": DROP,
    "page down": DROP,
    "pagedown": DROP,
    "return": DONE,
    "enter": DONE,
}
END_KEYS = frozenset({"escape"})
EXIT_USAGE = 2
EXIT_NO_DISPLAY = 2


class Recorder:
    """The recording's event handling, apart from pygame: feed it key names."""

    def __init__(self, env: gym.Env, env_id: str, instance: int, env_kwargs: dict[str, Any]):
        self.env = env
        self.env_id, self.instance, self.env_kwargs = env_id, instance, dict(env_kwargs)
        self.actions: list[int] = []
        self.finished = False
        self.ending = ""
        env.reset(seed=instance)

    def handle_key(self, key: str) -> bool:
        """Act on one key press; returns False once the recording has ended."""
        if self.finished:
            return False
        if key in END_KEYS:
            return self.finish("ended by escape")
        action = KEY_TO_ACTION.get(key)
        if action is None:
            return True
        _, _, terminated, truncated, _ = self.env.step(action)
        self.actions.append(action)
        base = self.env.unwrapped
        pos = tuple(int(v) for v in base.agent_pos)
        print(f"step {len(self.actions)}: {ACTION_NAMES[action]} -> {pos}", flush=True)
        if terminated or truncated:
            return self.finish("the episode terminated" if terminated else "max_steps reached")
        return True

    def finish(self, why: str) -> bool:
        self.finished, self.ending = True, why
        return False

    def demonstration(self, name: str = "") -> Demonstration:
        return Demonstration(
            env_id=self.env_id,
            instance=self.instance,
            actions=tuple(self.actions),
            source="human",
            env_kwargs=dict(self.env_kwargs),
            name=name,
        )

    def run(self) -> None:
        """minigrid's window loop: blocks until escape or the window is closed."""
        import pygame

        self.env.render()
        while not self.finished:
            event = pygame.event.wait()
            if event.type == pygame.QUIT:
                self.finish("window closed")
            elif event.type == pygame.KEYDOWN:
                self.handle_key(pygame.key.name(int(event.key)))


def display_problem() -> str | None:
    """Why no window can be opened here, or None when one can."""
    driver = os.environ.get("SDL_VIDEODRIVER", "").strip().lower()
    if driver in {"dummy", "offscreen"}:
        return f"SDL_VIDEODRIVER={driver} draws to no screen"
    if (
        sys.platform.startswith("linux")
        and not driver
        and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    ):
        return "no display is available (neither DISPLAY nor WAYLAND_DISPLAY is set)"
    try:
        import pygame

        pygame.display.init()
        chosen = pygame.display.get_driver()
    except Exception as e:  # pygame.error: no video device, cannot open the display, ...
        return f"pygame cannot open a window ({e})"
    if chosen in {"dummy", "offscreen"}:  # SDL falls back to these when no screen answers
        pygame.display.quit()
        where = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or "none"
        return f"no screen answers (display {where}; SDL fell back to its {chosen} driver)"
    return None


def no_display_message(reason: str, argv: list[str]) -> str:
    command = " ".join(["python -m carrt.record", *argv]) or "python -m carrt.record"
    return (
        f"carrt.record needs a screen to open minigrid's window, but {reason}. Record in a "
        f"browser instead ({command.replace('carrt.record', 'carrt.record --web', 1)}), or run "
        f"it on a machine with a display (or over ssh -X), or under a virtual X server: "
        f"xvfb-run -a {command}"
    )


def _save_unsaved(demo: Demonstration, out: Path) -> Path:
    """Where a recording goes when its dataset cannot be written: its actions must survive."""
    path = out.parent / f".unsaved-{out.name}-{time.strftime('%Y%m%d-%H%M%S')}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    content = {
        "env_id": demo.env_id,
        "instance": demo.instance,
        "env_kwargs": demo.env_kwargs,
        "actions": list(demo.actions),
    }
    path.write_text(json.dumps(content))
    return path


def parse_args(argv: list[str]) -> tuple[argparse.Namespace, list[str]]:
    """The flags and the Hydra overrides, flags anywhere among them."""
    parser = argparse.ArgumentParser(
        prog="python -m carrt.record", add_help=False, allow_abbrev=False
    )
    parser.add_argument("-h", "--help", action="store_true")
    parser.add_argument("--web", action="store_true", help="record in a browser")
    parser.add_argument("--resume", metavar="JOURNAL", help="continue a browser recording")
    parser.add_argument("--finish", metavar="JOURNAL", help="save a journal as its dataset")
    parser.add_argument("--host", help="the address to serve on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, help="the port to serve on (default: a free one)")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. env=dual_hallway")
    ns = parser.parse_intermixed_args(argv)
    return ns, list(ns.overrides)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        ns, overrides = parse_args(argv)
    except SystemExit as e:  # argparse has printed its message
        return EXIT_USAGE if e.code else 0
    if ns.help:
        print(__doc__)
        return 0
    if ns.web or ns.resume is not None or ns.finish is not None:
        from carrt.recorder.cli import main as web_main

        return web_main(ns, overrides)
    if ns.host is not None or ns.port is not None:
        message = "carrt.record: --host and --port serve the browser recorder: add --web"
        print(message, file=sys.stderr)
        return EXIT_USAGE
    return keyboard(overrides)


def keyboard(argv: list[str]) -> int:
    """The recording in minigrid's window (pygame)."""
    from omegaconf import OmegaConf

    from carrt.recorder.games import demo_overrides

    try:
        cfg = compose_config(argv)
    except Exception as e:  # Hydra's override and composition errors
        print(f"carrt.record: {e}", file=sys.stderr)
        return EXIT_USAGE
    try:
        instance = integer("instance", cfg.instance, minimum=0)
    except ValueError as e:
        print(f"carrt.record: {e}", file=sys.stderr)
        return EXIT_USAGE
    if "game" in cfg.env:  # an Atari game's env (carrt.recorder.cli.game_of)
        print(
            f"carrt.record: env={cfg.env.name} is an Atari game, which minigrid's window does "
            f"not play: record it in the browser, `python -m carrt.record --web "
            f"{' '.join(argv)}`",
            file=sys.stderr,
        )
        return EXIT_USAGE
    out = Path(cfg.out or f"outputs/demos/{cfg.env.name}_{instance}")
    if out.exists():
        print(
            f"carrt.record: {out} already exists and is never overwritten: pass another "
            "out=<dir>, or move it away",
            file=sys.stderr,
        )
        return 1
    problem = display_problem()
    if problem is not None:
        print(no_display_message(problem, argv), file=sys.stderr)
        return EXIT_NO_DISPLAY

    env_kwargs = OmegaConf.to_container(cfg.env.kwargs, resolve=True)
    env = gym.make(
        cfg.env.id,
        render_mode="human",
        tile_size=cfg.tile_size,
        screen_size=cfg.screen_size,
        **env_kwargs,
    )
    recorder = Recorder(env, cfg.env.id, instance, env_kwargs)
    print(f"recording {cfg.env.id} instance {instance}; escape ends and saves to {out}")
    try:
        recorder.run()
    except KeyboardInterrupt:
        recorder.finish("interrupted")
    finally:
        env.close()
    if not recorder.actions:
        print(f"{recorder.ending}: no action was played, nothing saved")
        return 1
    demo = recorder.demonstration(name=out.name)
    try:
        save_demo(demo, out.resolve())  # Minari joins a relative dataset root onto itself
    except Exception as e:
        kept = _save_unsaved(demo, out)
        print(f"carrt.record: could not save {out} ({e}); the actions are in {kept}")
        return 1
    print(
        f"{recorder.ending}: {len(demo.actions)} actions saved to {out}. Load it with "
        f"carrt.demos.load_demo({str(out)!r}), or in a run: "
        f"{demo_overrides(out, cfg.env.id, instance)}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
