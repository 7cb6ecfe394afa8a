"""A sweep's jobs, composed once per group and derived per job: what carrt's launchers run.

Hydra's own launchers compose every job's config from its config files (tens of milliseconds a
job, as long as a short run takes). Most jobs of a sweep differ from one another only in plain
values (`seed=7`), so `plan` composes one job of each group through Hydra's own config loader
and derives the others from it, exactly as Hydra would compose them:

- Two jobs are of one **group** when their overrides agree in everything but the values of
  plain `key=value` changes of keys that are no config group (`planner=`, `+figure=`, `~key`,
  `+key=`, `hydra.*` and dict values are part of the group). Hydra applies plain changes after
  the defaults are composed, one `OmegaConf.update` each, in order, and that is what deriving
  does to the group's config; a job whose changes do not apply in place (a value of another
  kind, a wrong type) is composed the slow way, so that Hydra names what is wrong. The
  equality is the tests' to hold (`tests/test_jobs.py`, field by field against Hydra).
- A job's **config** is the resolved task config (what the run reads, what its record holds and
  its `config_hash` covers), its **saved** config the unresolved one (`.hydra/config.yaml`) and
  its **hydra** node the unresolved Hydra config with the job's number, overrides and output
  dir (`.hydra/hydra.yaml`). Top-level keys that hold no interpolation and no override are the
  same in every job of a group and are resolved once.
- A job whose run dir already holds its complete record (same config hash) is **complete** and
  is never dispatched; one whose run dir holds another config's record is **refused** (it is
  left as it is, and the sweep reports it as failed), and so is a job whose run dir an earlier
  job of the same sweep already takes.

`execute` runs one job in a worker (`carrt.run.run` on the job's config, after writing its
`.hydra/` files) and returns its outcome; it never raises for a failing job.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Override, OverrideType
from omegaconf import DictConfig, ListConfig, OmegaConf, open_dict, read_write
from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

from carrt import provenance, records
from carrt.run import config_hash, root_message, run, summary_line
from carrt.sweep import clear_failure, record_failure

HYDRA_SUBDIR = ".hydra"  # Hydra's default hydra.output_subdir


@dataclass
class Job:
    num: int
    overrides: list[str]
    run_dir: Path
    config: dict[str, Any]
    saved: dict[str, Any]
    hydra: dict[str, Any] | None
    digest: str

    @property
    def map_key(self) -> tuple:
        """The map a job explores: jobs on one map are dispatched together (they share its
        ground truth)."""
        env = self.config.get("env") or {}
        kwargs = json.dumps(env.get("kwargs"), sort_keys=True, default=str)
        return (str(env.get("id")), kwargs, self.config.get("instance"))


@dataclass
class Outcome:
    num: int
    status: str  # "ran" or "failed"
    line: str  # the summary line of a run, or what failed and where its traceback is
    # a failure whose run dir holds its failed.json (one that holds none is noted in-process)
    recorded: bool = False


@dataclass
class Plan:
    sweep_dir: Path
    total: int = 0
    to_run: list[Job] = field(default_factory=list)
    complete: list[Path] = field(default_factory=list)
    refused: list[Outcome] = field(default_factory=list)
    groups: int = 0
    # the complete runs kept whose records name other code than this process's (or none)
    other_code: list[Path] = field(default_factory=list)


# -- composing ------------------------------------------------------------------------------------


class _Overrides:
    """Parsed overrides, each string parsed once per sweep (the parser is slow)."""

    def __init__(self) -> None:
        self._parser = OverridesParser.create()
        self._parsed: dict[str, Override] = {}

    def __call__(self, lines: Sequence[str]) -> list[Override]:
        missing = [line for line in lines if line not in self._parsed]
        if missing:
            for line, parsed in zip(missing, self._parser.parse_overrides(missing), strict=True):
                self._parsed[line] = parsed
        return [self._parsed[line] for line in lines]


def _is_plain(override: Override, is_group) -> bool:
    """A change of a plain value, which Hydra applies after composing the defaults."""
    if override.type != OverrideType.CHANGE or override.package is not None:
        return False
    if override.is_hydra_override() or override.is_sweep_override():
        return False
    key = override.key_or_group
    if is_group(key):
        return False
    return not isinstance(override.value(), dict)


_NOW = re.compile(r"\$\{now:[^${}]*\}")
_ABSENT = object()
_SIMPLE = re.compile(r"\$\{([A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)*)\}")


def _strings(value: Any) -> Iterable[str]:
    if isinstance(value, str):
        yield value
    elif isinstance(value, dict):
        for v in value.values():
            yield from _strings(v)
    elif isinstance(value, list):
        for v in value:
            yield from _strings(v)


def _references(value: Any) -> set[str] | None:
    """The top-level keys `value`'s interpolations read, or None when one of them is more than
    a plain absolute `${a.b}` (a resolver, a relative or nested one): anything may change it."""
    keys: set[str] = set()
    for text in _strings(value):
        if "${" not in text:
            continue
        if "${" in _SIMPLE.sub("", text):
            return None
        keys.update(match.split(".", 1)[0] for match in _SIMPLE.findall(text))
    return keys


def _template(text: Any) -> list | None:
    """A string of literal text and plain `${a.b}` interpolations, cut into its parts (a part
    to look up is a 1-tuple), or None when it holds anything else (OmegaConf resolves it)."""
    if not isinstance(text, str) or "\\" in text:
        return None
    parts: list = []
    pos = 0
    for match in _SIMPLE.finditer(text):
        parts += [text[pos : match.start()], (match.group(1),)]
        pos = match.end()
    parts.append(text[pos:])
    if any("${" in part for part in parts if isinstance(part, str)):
        return None
    return parts


def _interpolate(cfg: DictConfig, parts: list) -> str | None:
    """What OmegaConf makes of a string interpolation: each value's str(), concatenated."""
    out = []
    for part in parts:
        if isinstance(part, tuple):
            value = OmegaConf.select(cfg, part[0], default=_ABSENT, throw_on_missing=True)
            if value is _ABSENT or isinstance(value, DictConfig | ListConfig):
                return None  # OmegaConf resolves it (and names a key that is not there)
            part = str(value)
        out.append(part)
    return "".join(out)


def _volatile(container: dict[str, Any], overridden: set[str]) -> set[str]:
    """The top-level keys whose resolved value can differ between the jobs of a group: those
    overridden, and those whose interpolations read one of them (or anything else that may
    change: the job's own Hydra node, a resolver)."""
    volatile = set(overridden) | {"hydra"}
    reads = {k: _references(v) for k, v in container.items()}
    changed = True
    while changed:
        changed = False
        for key, refs in reads.items():
            if key not in volatile and (refs is None or refs & volatile):
                volatile.add(key)
                changed = True
    return volatile - {"hydra"}


def _resolve_key(cfg: DictConfig, key: str) -> Any:
    """`OmegaConf.to_container(cfg, resolve=True)[key]`, for one top-level key."""
    try:
        value = cfg[key]
    except MissingMandatoryValue:
        return "???"
    if isinstance(value, DictConfig | ListConfig):
        return OmegaConf.to_container(value, resolve=True)
    return value


def _dump_yaml(data: Any) -> str:
    # the C dumper writes what OmegaConf.to_yaml writes, at a fraction of its cost
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    return yaml.dump(
        data, Dumper=dumper, sort_keys=False, default_flow_style=False, allow_unicode=True
    )


class _Group:
    """The composed config of one group of jobs, derived in place for each of its jobs."""

    def __init__(self, cfg: DictConfig, plain_keys: Iterable[str]):
        self.cfg = cfg
        container = OmegaConf.to_container(self.cfg, resolve=False, enum_to_str=True)
        self.hydra = container.pop("hydra")
        self.saved = container
        self.keys = list(plain_keys)
        self.overridden = {key.split(".", 1)[0] for key in self.keys}
        self.volatile = _volatile(container, self.overridden)
        self.constant = {k: _resolve_key(self.cfg, k) for k in container if k not in self.volatile}
        everything = [*_strings(container), *_strings(self.hydra)]
        # the job's overrides in its Hydra node, set only where an interpolation may read them
        self.reads_overrides = any("override" in t for t in everything if "${" in t)
        # `${hydra:...}` reads HydraConfig, which then has to hold each job's own node
        self.reads_hydra_config = any("${hydra:" in t for t in everything)
        self.subdir = _template(self.hydra["sweep"]["subdir"])
        # the sweep dir is the same for every job of the group unless it reads what changes
        # (`${now:...}` is resolved once per sweep: Hydra copies its cache into every job's)
        sweep_dir = self.hydra["sweep"]["dir"]
        refs = _references(_NOW.sub("", str(sweep_dir)))
        self.sweep_dir = None
        if refs is not None and not refs & (self.volatile | {"hydra"}):
            self.sweep_dir = Path(str(self.cfg.hydra.sweep.dir))

    def derive(self, num: int, parsed: list[Override], plain: list[Override]) -> Job | None:
        """The job of these overrides, or None when they do not apply to this group's config
        in place (the caller composes it the slow way, and Hydra names what is wrong)."""
        cfg = self.cfg
        try:
            for override in plain:
                OmegaConf.update(cfg, override.key_or_group, override.value(), merge=True)
        except OmegaConfBaseException:
            return None
        task = [o.input_line for o in parsed if not o.is_hydra_override()]
        dirname = _overrides_dirname(cfg, [o for o in parsed if not o.is_hydra_override()])
        job_id = f"{self.hydra['job']['name']}_{num}"
        with read_write(cfg.hydra), open_dict(cfg.hydra):
            cfg.hydra.job.num = num
            cfg.hydra.job.id = job_id
            if self.reads_overrides:
                cfg.hydra.job.override_dirname = dirname
                cfg.hydra.overrides.task = task
        if self.reads_hydra_config:  # as Hydra's run_job: the job's node, then its dirs
            HydraConfig.instance().set_config(cfg)
        sweep_dir = self.sweep_dir or Path(str(OmegaConf.select(cfg, "hydra.sweep.dir")))
        subdir = _interpolate(cfg, self.subdir) if self.subdir is not None else None
        if subdir is None:
            subdir = str(OmegaConf.select(cfg, "hydra.sweep.subdir"))
        run_dir = sweep_dir / subdir
        output_dir = os.path.abspath(run_dir)
        if self.reads_hydra_config:
            with read_write(cfg.hydra), open_dict(cfg.hydra):
                cfg.hydra.runtime.output_dir = output_dir
            HydraConfig.instance().set_config(cfg)
        config = {
            k: self.constant[k] if k in self.constant else _resolve_key(cfg, k) for k in self.saved
        }
        saved = dict(self.saved)
        if self.overridden:  # as the nodes hold them now, interpolations unresolved
            changed = OmegaConf.masked_copy(cfg, sorted(self.overridden))
            saved.update(OmegaConf.to_container(changed, resolve=False, enum_to_str=True))
        hydra = {
            **self.hydra,
            "job": {**self.hydra["job"], "num": num, "id": job_id},
            "overrides": {**self.hydra["overrides"], "task": task},
            "runtime": {**self.hydra["runtime"], "output_dir": output_dir},
            "sweep": {**self.hydra["sweep"]},
        }
        hydra["job"]["override_dirname"] = dirname
        return Job(num, list(task), run_dir, config, saved, hydra, config_hash(config))


def _overrides_dirname(cfg: DictConfig, overrides: list[Override]) -> str:
    from hydra._internal.config_loader_impl import get_overrides_dirname

    conf = cfg.hydra.job.config.override_dirname
    return get_overrides_dirname(
        overrides=overrides,
        kv_sep=conf.kv_sep,
        item_sep=conf.item_sep,
        exclude_keys=list(conf.exclude_keys),
    )


def compose_job(loader, master: DictConfig, overrides: Sequence[str], num: int) -> Job:
    """A job composed the slow way, as Hydra's launchers compose each: what `jobs` derives."""
    group = _Group(loader.load_sweep_config(master, list(overrides)), plain_keys=())
    return group.derive(num, _Overrides()(list(overrides)), plain=[])


def _group_names(loader, master: DictConfig, overrides: list[str], cfg: DictConfig):
    """Whether a key names a config group: a group of the composed config, or any group of the
    search path (`hydra.searchpath` included, as Hydra composes with it)."""
    chosen = set(cfg.hydra.runtime.choices.keys())
    try:  # the repository Hydra composes from, with the primary config's search path
        _, repository = loader._parse_overrides_and_create_caching_repo(
            master.hydra.job.config_name, overrides
        )
    except AttributeError:  # another Hydra: its loader's repository, without hydra.searchpath
        repository = loader.repository
    known: dict[str, bool] = {}  # a key's answer, looked up once a sweep (every job asks it)

    def is_group(key: str) -> bool:
        if key not in known:
            known[key] = key in chosen or repository.group_exists(key)
        return known[key]

    return is_group


def jobs(
    loader, master: DictConfig, job_overrides: Sequence[Sequence[str]], initial_job_idx: int = 0
) -> tuple[list[Job], int]:
    """Every job of a batch, in order, and how many groups were composed."""
    parse = _Overrides()
    groups: dict[tuple, _Group] = {}
    is_group = None
    out = []
    for idx, overrides in enumerate(job_overrides):
        overrides = list(overrides)
        parsed = parse(overrides)
        composed = None
        if is_group is None:
            composed = loader.load_sweep_config(master, overrides)
            is_group = _group_names(loader, master, overrides, composed)
        plain = [o for o in parsed if _is_plain(o, is_group)]
        plain_ids = {id(o) for o in plain}
        key = tuple(
            ("plain", o.key_or_group) if id(o) in plain_ids else ("fixed", o.input_line)
            for o in parsed
        )
        if key not in groups:
            cfg = composed if composed is not None else loader.load_sweep_config(master, overrides)
            groups[key] = _Group(cfg, [o.key_or_group for o in plain])
        job = groups[key].derive(initial_job_idx + idx, parsed, plain)
        if job is None:
            job = compose_job(loader, master, overrides, initial_job_idx + idx)
            groups[key] = _Group(loader.load_sweep_config(master, overrides), groups[key].keys)
        out.append(job)
    if any(group.reads_hydra_config for group in groups.values()):
        HydraConfig.instance().set_config(master)  # as the sweep had it
    return out, len(groups)


def plan(
    loader, master: DictConfig, job_overrides: Sequence[Sequence[str]], initial_job_idx: int = 0
) -> Plan:
    """The batch's jobs, sorted into complete, refused and to run (dispatched together by map)."""
    batch, groups = jobs(loader, master, job_overrides, initial_job_idx)
    result = Plan(sweep_dir=Path(str(master.hydra.sweep.dir)), total=len(batch), groups=groups)
    code = provenance.code_trees()
    taken: dict[Path, Job] = {}
    for job in batch:
        first = taken.setdefault(job.run_dir, job)
        if first is not job:  # two jobs, one run dir: the later would overwrite the earlier
            result.refused.append(
                Outcome(
                    job.num,
                    "failed",
                    f"REFUSED {' '.join(job.overrides)}: its run dir {job.run_dir} is also that "
                    f"of {' '.join(first.overrides)} in this sweep: make hydra.sweep.subdir tell "
                    "them apart (e.g. with ${hydra.job.num} or the key that differs)",
                )
            )
            continue
        state, record = _completed(job)
        if state is None:
            result.to_run.append(job)
        elif state is True:
            result.complete.append(job.run_dir)
            if not provenance.same_code(record.get("code"), code):
                result.other_code.append(job.run_dir)
        else:
            result.refused.append(Outcome(job.num, "failed", f"REFUSED {state}"))
    return result


def completed(job: Job) -> bool | str | None:
    """True when the job's run dir holds its complete record, None when it holds none, and the
    reason when it holds another config's."""
    return _completed(job)[0]


def _completed(job: Job) -> tuple[bool | str | None, dict]:
    """`completed`, and the record it read (empty when none)."""
    path = job.run_dir / records.RUN_JSON
    if not path.exists():
        return None, {}
    try:
        record = records.read_record(job.run_dir)
    except records.RecordError as e:
        return f"{e}; it is left as it is", {}
    if record["config_hash"] == job.digest:
        return True, record
    return (
        f"{job.run_dir} already holds a complete run of another config (config_hash "
        f"{record['config_hash']}, this one {job.digest}); it is left as it is: choose another "
        "hydra.sweep.dir"
    ), record


def batches(todo: Iterable[Job], size: int) -> list[list[Job]]:
    """Jobs in batches of at most `size`, the jobs on one map together, in sweep order.

    A map's jobs fill batches of their own, and what is left of them (all of them, in a sweep
    over seeds, where each seed is its own map) joins the batch before when it fits: every
    batch is one call to a worker, or one array task, so a sweep of one job a map still goes
    out `size` jobs at a time."""
    by_map: dict[tuple, list[Job]] = {}
    for job in todo:
        by_map.setdefault(job.map_key, []).append(job)
    out: list[list[Job]] = []
    for group in by_map.values():
        for i in range(0, len(group), size):
            chunk = group[i : i + size]
            if out and len(out[-1]) + len(chunk) <= size:
                out[-1] += chunk
            else:
                out.append(chunk)
    return out


# -- running --------------------------------------------------------------------------------------


def write_hydra_files(job: Job) -> None:
    """`.hydra/config.yaml`, `hydra.yaml` and `overrides.yaml`, as Hydra's run_job writes them."""
    if job.hydra is None:
        return
    subdir = job.hydra.get("output_subdir", HYDRA_SUBDIR)
    if subdir is None:
        return
    folder = job.run_dir / subdir
    files = {
        "config.yaml": job.saved,
        "hydra.yaml": {"hydra": job.hydra},
        "overrides.yaml": job.overrides,
    }
    for name, data in files.items():
        # UTF-8, as Hydra writes them
        records.atomic_write_bytes(folder / name, _dump_yaml(data).encode())


def execute(job: Job) -> Outcome:
    """Run one job in this process; a failure is recorded in its run dir and returned."""
    try:
        write_hydra_files(job)
        record = run(job.config, job.run_dir, multirun=True)
        clear_failure(job.run_dir)
    except Exception as e:
        path = record_failure(job.run_dir, job.overrides, e)
        line = f"FAILED {' '.join(job.overrides)}: {root_message(e)} ({path})"
        return Outcome(job.num, "failed", line, recorded=True)
    return Outcome(job.num, "ran", summary_line(record, job.run_dir))


def execute_batch(batch: list[Job]) -> list[Outcome]:
    return [execute(job) for job in batch]
