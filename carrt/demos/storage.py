"""Demonstrations on disk: one Minari dataset per demonstration, one episode per dataset.

A dataset dir holds Minari's layout, ``<dir>/data/metadata.json`` and ``<dir>/data/main_data.hdf5``,
written by `minari.create_dataset_from_buffers` (no jax needed) and readable by
`minari.MinariDataset(<dir>/data)` or, with ``MINARI_DATASETS_PATH`` pointing at its parent,
`minari.load_dataset(<name>)`. What it holds:

- the episode: observations of every step (``len(actions) + 1``: after reset and after each
  action), the actions, rewards, terminations and truncations, as the real ``env.step`` gave
  them. An observation is minigrid's 7x7x3 ``image`` encoding and its ``direction``; the
  ``mission`` is left out (minigrid's ``MissionSpace`` has no Minari serializer, and our maps'
  missions never change). ``infos["agent_pos"]`` holds the agent's cell at every step, because
  the first-person encoding alone cannot tell two cells of a corridor apart.
- Minari's own fields: the episode's ``seed`` is the instance (``env.reset(seed=instance)``),
  ``env_spec`` is the env's spec with its kwargs, and ``description``, ``author``,
  ``algorithm_name`` and ``requirements`` say who played it and with which versions.
- a ``carrt`` entry in the same metadata.json (Minari keeps extra metadata keys): the env id,
  instance, env kwargs, source ("human" or "scripted"), demonstration name and carrt version,
  which `load_demo` reads back. Nothing lives outside Minari's files.
- An Atari game's demonstration (`env_id` ALE/<Game>-v5) is the same dataset with an Atari
  episode's observations and infos: the first-person view per step, the RAM, the player's
  position, the lives and each screen's digest (carrt.demos.atari says what and why).

`load_demo` verifies what it loads: that the dataset exists and is readable, that it is on the
env and instance asked for, and that replaying its actions through the `Simulator` reproduces
its stored observations, so that a demonstration can never be silently replayed on another map.
An Atari demonstration is replayed through gymnasium's own `env.step` instead
(`carrt.demos.atari.verify_replay`): its RAM, screens, views, positions, lives, rewards and end.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import shutil
import tempfile
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from carrt.checks import integer
from carrt.demos.base import Demonstration
from carrt.sim import Simulator

FORMAT = "carrt.demo/1"
SOURCES = ("human", "scripted")
SHIPPED_DIR = Path(__file__).resolve().parent / "data"
DATA_SUBDIR = "data"
METADATA_FILE = "metadata.json"
MAIN_FILE = "main_data.hdf5"
# Minari's dataset name syntax (minari.dataset.minari_dataset.DATASET_NAME_RE)
_MINARI_NAME = re.compile(r"[-_\w]+")
_VERSIONED = re.compile(r"[-_\w]+?-v\d+")
MAKE_COMMAND = "python -m carrt.demos.make"
RECORD_COMMAND = "python -m carrt.record env=<env> instance=<N> out=<dir>"


class DemoNotFoundError(ValueError):
    """No dataset under the name or path asked for."""


class DemoFileError(ValueError):
    """A dataset's files are missing, truncated, corrupt or not a carrt demonstration."""


class DemoMismatchError(ValueError):
    """A demonstration is not on the env/instance asked for, or does not replay on its own."""


def observation_space() -> spaces.Dict:
    """What is stored per step: minigrid's observation without its mission."""
    return spaces.Dict(
        {
            "image": spaces.Box(0, 255, (7, 7, 3), np.uint8),
            "direction": spaces.Discrete(4),
        }
    )


def _version(package: str) -> str:
    from importlib import metadata

    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "unknown"


def _carrt_version() -> str:
    import carrt

    return carrt.__version__


def shipped_names() -> list[str]:
    """Names of the demonstrations shipped inside the package (carrt/demos/data/)."""
    if not SHIPPED_DIR.is_dir():
        return []
    return sorted(p.name for p in SHIPPED_DIR.iterdir() if (p / DATA_SUBDIR).is_dir())


# -- saving ---------------------------------------------------------------------------------------


def _record_episode(demo: Demonstration) -> dict[str, Any]:
    """Play the demonstration through the real gymnasium env: what is stored is what minigrid
    gives, not what our Simulator computes (loading checks that the two agree)."""
    env = gym.make(demo.env_id, **dict(demo.env_kwargs))
    try:
        obs, _ = env.reset(seed=demo.instance)
        base = env.unwrapped
        images, directions = [obs["image"]], [obs["direction"]]
        positions = [tuple(int(v) for v in base.agent_pos)]
        rewards, terminations, truncations = [], [], []
        n = len(demo.actions)
        for step, action in enumerate(demo.actions):
            if not 0 <= int(action) < env.action_space.n:
                raise ValueError(
                    f"action {action!r} at step {step} is not valid: valid actions are "
                    f"0..{env.action_space.n - 1}"
                )
            obs, reward, terminated, truncated, _ = env.step(int(action))
            images.append(obs["image"])
            directions.append(obs["direction"])
            positions.append(tuple(int(v) for v in base.agent_pos))
            rewards.append(float(reward))
            terminations.append(bool(terminated))
            truncations.append(bool(truncated))
            if (terminated or truncated) and step < n - 1:
                end = "terminated" if terminated else "was truncated"
                raise ValueError(
                    f"the episode {end} at step {step} of {n}: a demonstration cannot go on "
                    "after its episode ends (for truncation, raise the env's max_steps through "
                    "env_kwargs)"
                )
    finally:
        env.close()
    return {
        "observations": {
            "image": np.asarray(images, dtype=np.uint8),
            "direction": np.asarray(directions, dtype=np.int64),
        },
        "actions": np.asarray(demo.actions, dtype=np.int64),
        "rewards": rewards,
        "terminations": terminations,
        "truncations": truncations,
        "infos": {"agent_pos": np.asarray(positions, dtype=np.int64)},
    }


def _describe(demo: Demonstration) -> dict[str, Any]:
    if demo.source == "scripted" and _atari(demo.env_id):
        who = "scripted key presses (carrt.demos.atari.SCRIPT) of the scripted tester, not a person"
        author, algorithm = "carrt scripted tester", "carrt.demos.atari"
    elif demo.source == "scripted":
        who = "the scripted tester (carrt.demos.scripted), not a person"
        author, algorithm = "carrt scripted tester", "carrt.demos.scripted"
    else:
        who = "a person at the keyboard (python -m carrt.record)"
        author, algorithm = "human tester", "human play (carrt.record)"
    return {
        "description": f"carrt demonstration on {demo.env_id} instance {demo.instance}, "
        f"{len(demo.actions)} actions, played by {who}.",
        "author": author,
        "algorithm_name": algorithm,
    }


@contextmanager
def _datasets_root(root: Path) -> Iterator[None]:
    # Minari writes a new dataset under MINARI_DATASETS_PATH/<id>; point it at our temp dir.
    saved = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(root)
    try:
        yield
    finally:
        if saved is None:
            del os.environ["MINARI_DATASETS_PATH"]
        else:
            os.environ["MINARI_DATASETS_PATH"] = saved


def save_demo(demo: Demonstration, path: str | os.PathLike, overwrite: bool = False) -> Path:
    """Write `demo` as a Minari dataset at the dir `path`; returns the path.

    The episode is recorded by playing the actions through the real env on `demo.instance`.
    An existing `path` is refused unless `overwrite=True`; the dataset is written to a temp dir
    beside `path` and renamed into place, so a failed write leaves nothing half-written.
    """
    import minari
    from minari.data_collector import EpisodeBuffer

    if demo.source not in SOURCES:
        raise ValueError(f"demo.source={demo.source!r} is not valid: valid sources are {SOURCES}")
    integer("demo.instance", demo.instance)
    # absolute: Minari joins a relative root onto itself
    path = Path(path).expanduser().resolve()
    if path.exists() and not overwrite:
        raise FileExistsError(
            f"{path} already exists; a demonstration is never overwritten silently: choose "
            "another path, or pass overwrite=True (--force for python -m carrt.demos.make)"
        )
    name = demo.name or path.name
    # Minari 0.5.4 needs a version in a new dataset's id; the dir keeps the name it was given
    # (minari.load_dataset(<dir name>) finds it by its dir, under MINARI_DATASETS_PATH)
    stem = path.name if _MINARI_NAME.fullmatch(path.name) else "carrt_demo"
    dataset_id = stem if _VERSIONED.fullmatch(stem) else f"{stem}-v0"
    atari = _atari(demo.env_id)
    episode = atari.record_episode(demo) if atari else _record_episode(demo)
    spec = gym.spec(demo.env_id)
    spec = dataclasses.replace(spec, kwargs={**spec.kwargs, **dict(demo.env_kwargs)})
    carrt_meta = {
        "format": FORMAT,
        "env_id": demo.env_id,
        "instance": int(demo.instance),
        "env_kwargs": dict(demo.env_kwargs),
        "source": demo.source,
        "name": name,
        "carrt_version": _carrt_version(),
        "observations": atari.OBSERVATIONS
        if atari
        else "minigrid's 7x7x3 image encoding and direction per step (the mission is left out); "
        "infos.agent_pos is the agent's cell",
    }
    if atari:
        carrt_meta["game"] = "atari"
    json.dumps(carrt_meta)  # fail here, before anything is written, on unserializable kwargs

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent))
    try:
        buffer = EpisodeBuffer(
            id=0,
            seed=int(demo.instance),
            observations=episode["observations"],
            actions=episode["actions"],
            rewards=episode["rewards"],
            terminations=episode["terminations"],
            truncations=episode["truncations"],
            infos=episode["infos"],
        )
        with _datasets_root(tmp), warnings.catch_warnings():
            # Minari warns about every optional field left empty (code_permalink, emails, ...)
            warnings.simplefilter("ignore", UserWarning)
            dataset = minari.create_dataset_from_buffers(
                dataset_id=dataset_id,
                buffer=[buffer],
                env=spec,
                action_space=atari.action_space(demo) if atari else spaces.Discrete(7),
                observation_space=atari.observation_space() if atari else observation_space(),
                requirements=[
                    f"carrt=={_carrt_version()}",
                    *(atari.requirements() if atari else [f"minigrid=={_version('minigrid')}"]),
                    f"gymnasium=={_version('gymnasium')}",
                ],
                jpeg_encoding=False,  # lossless: loading compares observations exactly
                **_describe(demo),
            )
            dataset.storage.update_metadata({"carrt": carrt_meta})
        built = tmp / dataset_id
        if atari:  # frames: Minari writes them uncompressed (or as lossy JPEG), h5py reads gzip
            _gzip_hdf5(built / DATA_SUBDIR / MAIN_FILE)
        if path.exists():  # overwrite=True: swap, putting the old one back if that fails
            old = tmp / ".replaced"
            os.rename(path, old)
            try:
                os.rename(built, path)
            except BaseException:
                os.rename(old, path)
                raise
        else:
            os.rename(built, path)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return path


def _gzip_hdf5(file: Path) -> None:
    """Rewrite an HDF5 file with every dataset gzip-compressed, the same groups, data and
    attributes: h5py (and so Minari) reads it as it read the original."""
    import h5py

    packed = file.with_name(file.name + ".gz.tmp")

    def copy(src, dst) -> None:
        dst.attrs.update(dict(src.attrs))
        for key, item in src.items():
            if isinstance(item, h5py.Group):
                copy(item, dst.create_group(key))
            elif item.shape == ():
                dst.create_dataset(key, data=item[()])
                dst[key].attrs.update(dict(item.attrs))
            else:
                dst.create_dataset(
                    key,
                    data=item[()],
                    dtype=item.dtype,
                    maxshape=item.maxshape,
                    chunks=True,
                    compression="gzip",
                    compression_opts=9,
                    shuffle=True,
                )
                dst[key].attrs.update(dict(item.attrs))

    with h5py.File(file, "r") as src, h5py.File(packed, "w") as dst:
        copy(src, dst)
    os.replace(packed, file)


# -- loading --------------------------------------------------------------------------------------


def search_roots() -> list[Path]:
    """Where dataset names are looked up: MINARI_DATASETS_PATH (if set), then the shipped dir."""
    roots = []
    if os.environ.get("MINARI_DATASETS_PATH"):
        roots.append(Path(os.environ["MINARI_DATASETS_PATH"]).expanduser())
    roots.append(SHIPPED_DIR)
    return roots


def _candidates(name: str) -> list[Path]:
    path = Path(name).expanduser()
    out = []
    looks_like_path = path.is_absolute() or os.sep in name or "/" in name or name[:1] in ".~"
    if looks_like_path:
        out.append(path)
    if not path.is_absolute():
        out.extend(root / name for root in search_roots())
    return out


def _fix_for(name: str, root: Path | None = None) -> str:
    """How to get a good dataset under `name`: a missing one (no `root`), or the bad one found
    at `root`."""
    shipped = name in _shipped_table() if root is None else root.parent == SHIPPED_DIR
    if shipped:
        force = "" if root is None else " --force"
        return f"regenerate the shipped demonstrations with `{MAKE_COMMAND}{force}`"
    if root is not None:
        return f"re-record it (`{RECORD_COMMAND}`) or write it again with save_demo"
    return (
        f"record one with `{RECORD_COMMAND}`, generate a scripted one with "
        "carrt.demos.scripted_demo + save_demo, or point MINARI_DATASETS_PATH at the dir that "
        "holds it"
    )


def _shipped_table() -> dict:
    from carrt.demos.shipped import SHIPPED

    return SHIPPED


def find_demo(name: str) -> Path:
    """The dataset dir of `name` (a shipped or MINARI_DATASETS_PATH name, or a path)."""
    if not isinstance(name, str | os.PathLike) or not str(name):
        raise DemoNotFoundError(f"demonstration name {name!r} is not valid: give a name or a path")
    name = str(name)
    candidates = _candidates(name)
    for candidate in candidates:
        if (candidate / DATA_SUBDIR / METADATA_FILE).exists() or (
            candidate / DATA_SUBDIR / MAIN_FILE
        ).exists():
            return candidate
        if candidate.name == DATA_SUBDIR and (candidate / METADATA_FILE).exists():
            return candidate.parent
    looked = ", ".join(str(c) for c in candidates)
    raise DemoNotFoundError(
        f"no demonstration dataset {name!r}: looked for {looked} (a Minari dataset dir holding "
        f"{DATA_SUBDIR}/{METADATA_FILE} and {DATA_SUBDIR}/{MAIN_FILE}). To fix: {_fix_for(name)}. "
        f"Shipped demonstrations: {', '.join(shipped_names()) or 'none (run ' + MAKE_COMMAND + ')'}"
    )


def _read_metadata(data_dir: Path, fix: str) -> dict[str, Any]:
    file = data_dir / METADATA_FILE
    try:
        with open(file) as f:
            metadata = json.load(f)
    except FileNotFoundError:
        raise DemoFileError(f"{file} is missing: the dataset is incomplete; {fix}") from None
    except (OSError, ValueError) as e:
        raise DemoFileError(f"{file} is not readable JSON ({e}): it is corrupt; {fix}") from e
    meta = metadata.get("carrt") if isinstance(metadata, dict) else None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise DemoFileError(
            f"{file} is not the metadata of a carrt demonstration (no 'carrt' entry of format "
            f"{FORMAT!r}); {fix}"
        )
    missing = [k for k in ("env_id", "instance", "env_kwargs", "source") if k not in meta]
    if missing:
        raise DemoFileError(f"{file}: its 'carrt' entry lacks {missing}; {fix}")
    return metadata


def _read_episode(data_dir: Path, fix: str):
    import minari

    file = data_dir / MAIN_FILE
    if not file.exists():
        raise DemoFileError(f"{file} is missing: the dataset is incomplete; {fix}")
    try:
        dataset = minari.MinariDataset(data_dir)
        if dataset.total_episodes != 1:
            raise ValueError(f"it holds {dataset.total_episodes} episodes, not 1")
        episode = dataset[0]
        seed = next(iter(dataset.storage.get_episode_metadata([0]))).get("seed")
    except DemoFileError:
        raise
    except Exception as e:  # h5py raises OSError/KeyError, Minari ValueError/AssertionError
        raise DemoFileError(
            f"cannot read the demonstration in {file}: {type(e).__name__}: {e}. The file is "
            f"truncated or corrupt; {fix}"
        ) from e
    return episode, seed


def _check_episode(episode, file: Path, fix: str) -> tuple[np.ndarray, ...]:
    try:
        actions = np.asarray(episode.actions, dtype=np.int64).reshape(-1)
        image = np.asarray(episode.observations["image"], dtype=np.uint8)
        direction = np.asarray(episode.observations["direction"], dtype=np.int64).reshape(-1)
        agent_pos = np.asarray(episode.infos["agent_pos"], dtype=np.int64)
    except (KeyError, TypeError, ValueError) as e:
        raise DemoFileError(f"{file} lacks part of a carrt demonstration ({e}); {fix}") from e
    n = len(actions)
    if image.shape != (n + 1, 7, 7, 3) or direction.shape != (n + 1,):
        raise DemoFileError(
            f"{file}: {n} actions need {n + 1} observations, found images {image.shape} and "
            f"directions {direction.shape}; {fix}"
        )
    if agent_pos.shape != (n + 1, 2):
        raise DemoFileError(f"{file}: agent_pos has shape {agent_pos.shape}, not {(n + 1, 2)}")
    return actions, image, direction, agent_pos


def verify_replay(
    demo: Demonstration,
    image: np.ndarray,
    direction: np.ndarray,
    agent_pos: np.ndarray,
    where: str = "",
    fix: str = f"re-record it, or regenerate the shipped ones with `{MAKE_COMMAND} --force`",
) -> None:
    """Replay `demo` through the `Simulator` on its instance and compare every step with the
    stored observations; raises DemoMismatchError at the first step that differs."""
    try:
        sim = Simulator.make(demo.env_id, demo.instance, **dict(demo.env_kwargs))
    except ValueError as e:
        raise DemoMismatchError(f"cannot build the env of demonstration {where}: {e}") from e
    env = sim.env

    def differs(step: int) -> str | None:
        obs = env.gen_obs()
        pos = (int(env.agent_pos[0]), int(env.agent_pos[1]))
        if pos != tuple(int(v) for v in agent_pos[step]):
            return f"the agent is at {pos}, the demonstration says {tuple(agent_pos[step])}"
        if int(obs["direction"]) != int(direction[step]):
            return f"the agent faces {obs['direction']}, the demonstration says {direction[step]}"
        if not np.array_equal(obs["image"], image[step]):
            return "its view differs from the stored observation"
        return None

    problem, step = differs(0), 0
    if problem is None:
        for step, action in enumerate(demo.actions, start=1):
            sim.step(int(action))
            problem = differs(step)
            if problem is not None:
                break
    if problem is not None:
        raise DemoMismatchError(
            f"this demonstration does not match its env: replaying {where} on {demo.env_id} "
            f"instance {demo.instance} {'at the start' if step == 0 else f'after step {step}'}: "
            f"{problem}. It was recorded on another instance, env or version of the map; "
            f"{fix}"
        )


def load_demo(
    name: str | os.PathLike,
    env_id: str | None = None,
    instance: int | None = None,
    verify: bool = True,
) -> Demonstration:
    """Load a demonstration by shipped name (e.g. "dual_hallway"), by a name under
    MINARI_DATASETS_PATH, or by the path of its dataset dir.

    `env_id` and `instance`, when given, must be the demonstration's. With `verify` (the
    default) its actions are replayed on its instance and must reproduce its observations.
    """
    root = find_demo(name)
    data_dir = root / DATA_SUBDIR
    # the same files, asked for alike, give the same demonstration: sweep workers load it once
    # (a replayed verification costs as much as a short run)
    key = (str(root.resolve()), _stamp(data_dir), env_id, instance, verify)
    if key in _LOADED:
        return _LOADED[key]
    demo = _load(name, root, data_dir, env_id, instance, verify)
    _LOADED[key] = demo
    return demo


_LOADED: dict[tuple, Demonstration] = {}


def _stamp(data_dir: Path) -> tuple:
    """What identifies a dataset's files on disk: each file's name, size and modification."""
    if not data_dir.is_dir():
        return ()
    return tuple(
        (p.name, p.stat().st_size, p.stat().st_mtime_ns) for p in sorted(data_dir.iterdir())
    )


def _atari(env_id: str):
    """carrt.demos.atari when `env_id` is an ALE game's (imported then: it needs ale-py)."""
    if not str(env_id).startswith("ALE/"):
        return None
    from carrt.demos import atari

    return atari


def _load(name, root: Path, data_dir: Path, env_id, instance, verify: bool) -> Demonstration:
    fix = _fix_for(str(name), root)
    metadata = _read_metadata(data_dir, fix)
    meta = metadata["carrt"]
    episode, seed = _read_episode(data_dir, fix)
    atari = _atari(meta["env_id"])
    if atari:
        actions = np.asarray(episode.actions, dtype=np.int64).reshape(-1)
        stored = atari.check_episode(episode, len(actions))
        if isinstance(stored, str):
            raise DemoFileError(f"{data_dir / MAIN_FILE}: {stored}; {fix}")
    else:
        actions, image, direction, agent_pos = _check_episode(episode, data_dir / MAIN_FILE, fix)

    where = f"{name!r} ({root})"
    if seed is not None and int(seed) != int(meta["instance"]):
        raise DemoMismatchError(
            f"demonstration {where} contradicts itself: its metadata says instance "
            f"{meta['instance']} but its episode was reset with seed {seed}"
        )
    if env_id is not None and env_id != meta["env_id"]:
        raise DemoMismatchError(
            f"demonstration {where} is on env {meta['env_id']}, but env_id={env_id} was asked "
            "for: use a demonstration recorded on that env"
        )
    if instance is not None and int(instance) != int(meta["instance"]):
        raise DemoMismatchError(
            f"demonstration {where} is on instance {meta['instance']}, but instance={instance} "
            "was asked for: a demonstration replays only on the instance it was recorded on"
        )
    if meta["source"] not in SOURCES:
        raise DemoFileError(f"{data_dir / METADATA_FILE}: source {meta['source']!r} is unknown")
    demo = Demonstration(
        env_id=meta["env_id"],
        instance=int(meta["instance"]),
        actions=tuple(int(a) for a in actions),
        source=meta["source"],
        env_kwargs=dict(meta["env_kwargs"]),
        name=root.name,
    )
    if verify and atari:
        problem = atari.verify_replay(demo, stored)
        if problem is not None:
            raise DemoMismatchError(
                f"this demonstration does not replay through gymnasium's env.step: replaying "
                f"{where} on {demo.env_id} (seed {demo.instance}) {problem}; {fix}"
            )
    elif verify:
        verify_replay(demo, image, direction, agent_pos, where, fix)
    return demo


def demo_metadata(name: str | os.PathLike) -> dict[str, Any]:
    """The raw metadata.json of a demonstration dataset (Minari's fields and the carrt entry)."""
    root = find_demo(name)
    return _read_metadata(root / DATA_SUBDIR, _fix_for(str(name), root))


__all__ = [
    "DemoFileError",
    "DemoMismatchError",
    "DemoNotFoundError",
    "demo_metadata",
    "find_demo",
    "load_demo",
    "save_demo",
    "shipped_names",
]
