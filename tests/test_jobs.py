"""A sweep's jobs as carrt's launcher derives them equal the jobs Hydra composes one by one."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hydra import initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import ConfigCompositionException
from hydra.types import RunMode
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from omegaconf import OmegaConf, open_dict, read_write
from omegaconf.errors import InterpolationKeyError

from carrt import jobs, records
from carrt.cli import hydra_argv
from carrt.run import config_hash

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"


@pytest.fixture(scope="module")
def hydra_loader(tmp_path_factory):
    sweep_dir = tmp_path_factory.mktemp("sweep")
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        hydra = GlobalHydra.instance().hydra
        master = hydra.compose_config(
            "config",
            [f"hydra.sweep.dir={sweep_dir}"],
            run_mode=RunMode.MULTIRUN,
            with_log_configuration=False,
        )
        yield hydra.config_loader, master


def reference(loader, master, overrides: list[str], num: int) -> dict:
    """What Hydra's launchers make of one job: its config composed from the files."""
    cfg = loader.load_sweep_config(master, list(overrides))
    with open_dict(cfg):
        cfg.hydra.job.num = num
        cfg.hydra.job.id = f"{cfg.hydra.job.name}_{num}"
    HydraConfig.instance().set_config(cfg)  # as Hydra's run_job does
    run_dir = Path(str(cfg.hydra.sweep.dir)) / str(OmegaConf.select(cfg, "hydra.sweep.subdir"))
    with read_write(cfg.hydra), open_dict(cfg):
        cfg.hydra.runtime.output_dir = os.path.abspath(run_dir)
    HydraConfig.instance().set_config(cfg)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    saved = OmegaConf.to_container(cfg, resolve=False, enum_to_str=True)
    resolved.pop("hydra")
    return {
        "config": resolved,
        "saved": {k: v for k, v in saved.items() if k != "hydra"},
        "hydra": saved["hydra"],
        "run_dir": run_dir,
        "digest": config_hash(resolved),
    }


def check(loader, master, batch: list[list[str]]) -> list[jobs.Job]:
    derived, _ = jobs.jobs(loader, master, batch)
    assert [j.num for j in derived] == list(range(len(batch)))
    for job, overrides in zip(derived, batch, strict=True):
        ref = reference(loader, master, overrides, job.num)
        assert job.config == ref["config"], overrides
        assert job.saved == ref["saved"], overrides
        assert job.hydra == ref["hydra"], overrides
        assert job.run_dir == ref["run_dir"], overrides
        assert job.digest == ref["digest"], overrides
        assert job.overrides == [o for o in overrides if not o.startswith("hydra")]
    return derived


SWEEPS = {
    "seeds": [["planner=weighted_rrt", f"seed={s}"] for s in range(4)],
    "planners and seeds": [
        [f"planner={p}", "env=sideways", f"seed={s}", "budget=500"]
        for p in ("rrt", "ca_rrt", "go_explore")
        for s in (0, 3)
    ],
    "a figure": [
        ["+figure=cascading_lock_door", f"planner={p}", f"seed={s}", "scale=smoke"]
        for p in ("hs_rrt", "ca_rrt")
        for s in (1, 2)
    ],
    "lists, nested keys and interpolations": [
        [f"weights.per_action=[1,1,{s},1,1,1,0]", f"planner.prior.weights=[{s},1,1,1,1,1,1]"]
        + ["planner=rrt", f"instance={s + 10}", "seed=${instance}"]
        for s in (1, 2, 3)
    ],
    "dict values and deletions": [
        ["env=minigrid", "env.id=MiniGrid-Empty-5x5-v0", "++env.kwargs.size=6", "seed=1"],
        ["env=minigrid", "env.id=MiniGrid-Empty-5x5-v0", "++env.kwargs.size=7", "seed=2"],
        ["planner=rrt", "planner.prior={weights: [1,1,2,1,1,1,0]}", "seed=1"],
        ["planner=rrt", "planner.prior={weights: [1,1,3,1,1,1,0]}", "seed=2"],
        ["~scale", "seed=1"],
        ["~scale", "seed=2"],
    ],
    "a sweep dir that reads a swept key": [
        ["+figure=sideways", "planner=rrt", "seed=1", f"scale={s}"] for s in ("smoke", "full")
    ]
    + [["hydra.sweep.dir=/tmp/carrt-test-jobs/${budget}", f"budget={b}"] for b in (100, 200)],
    "Hydra's own resolver": [
        ["+tag=${hydra:runtime.choices.planner}", f"planner={p}", f"seed={s}"]
        for p in ("rrt", "oracle")
        for s in (0, 1)
    ]
    + [
        ["hydra.sweep.subdir=${hydra:runtime.choices.planner}/${seed}", f"seed={s}"] for s in (0, 1)
    ],
    "values of another kind or type in one group": [
        ["coverage=[1,2]", "seed=1"],
        ["coverage=x", "seed=2"],
        ["seed='5'"],
        ["seed=6"],
        ["scale=1"],
        ["scale=two"],
    ],
}


@pytest.mark.parametrize("name", SWEEPS)
def test_derived_jobs_are_the_jobs_hydra_composes(hydra_loader, name):
    check(*hydra_loader, SWEEPS[name])


def test_a_bad_value_in_a_later_job_gets_hydras_message(hydra_loader):
    with pytest.raises(ConfigCompositionException, match="budget=abc"):
        jobs.jobs(*hydra_loader, [["budget=5"], ["budget=abc"]])


def test_a_subdir_that_reads_nothing_is_refused_as_hydra_refuses_it(hydra_loader):
    batch = [["hydra.sweep.subdir=${planner.nam}/${seed}", f"seed={s}"] for s in (1, 2)]
    with pytest.raises(InterpolationKeyError, match="planner.nam"):
        jobs.jobs(*hydra_loader, batch)


def test_two_jobs_of_one_run_dir_the_later_is_refused(hydra_loader):
    subdir = "hydra.sweep.subdir=${planner.name}/${seed}"
    batch = [[subdir, "planner=rrt", "seed=0", f"budget={b}"] for b in (100, 300)]
    plan = jobs.plan(*hydra_loader, batch)
    assert len(plan.to_run) == 1 and plan.to_run[0].config["budget"] == 100
    (refused,) = plan.refused
    assert refused.num == 1 and "budget=300" in refused.line and "budget=100" in refused.line


def test_a_group_is_composed_once(hydra_loader):
    batch = [[f"planner={p}", f"seed={s}"] for p in ("rrt", "weighted_rrt") for s in range(5)]
    derived, groups = jobs.jobs(*hydra_loader, batch)
    assert groups == 2 and len({j.digest for j in derived}) == 10


OVERRIDES = st.lists(
    st.sampled_from(
        [
            "budget=333",
            "budget=334",
            "stop_at_saturation=false",
            "instance=7",
            "planner=rrt",
            "planner=ca_rrt",
            "env=distractors",
            "smoothing=none",
            "weights.per_action=[1,2,3,4,5,6,0]",
            "planner.name=renamed",
            "models_dir=elsewhere",
            "progress=false",
        ]
    ),
    max_size=4,
    unique=True,
)


@settings(
    max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(common=OVERRIDES, seeds=st.lists(st.integers(0, 50), min_size=1, max_size=3))
def test_any_mix_of_overrides_derives_as_hydra_composes(hydra_loader, common, seeds):
    batch = [[*common, f"seed={s}"] for s in seeds] + [[f"seed={seeds[0]}", *common]]
    check(*hydra_loader, batch)


def test_complete_jobs_are_found_and_others_refused(hydra_loader, tmp_path):
    loader, master = hydra_loader
    batch = [["planner=rrt", f"seed={s}", "budget=50"] for s in range(3)]
    derived, _ = jobs.jobs(loader, master, batch)
    assert [jobs.completed(j) for j in derived] == [None] * 3
    jobs.execute(derived[0])
    assert jobs.completed(derived[0]) is True
    # the same run dir asked for by another config: refused, and left as it is
    other, _ = jobs.jobs(loader, master, [["planner=rrt", "seed=0", "budget=51"]])
    before = (derived[0].run_dir / records.RUN_JSON).read_bytes()
    reason = jobs.completed(other[0])
    assert isinstance(reason, str) and "another config" in reason
    plan = jobs.plan(loader, master, [["planner=rrt", "seed=0", "budget=51"], *batch[1:]])
    assert [o.status for o in plan.refused] == ["failed"] and len(plan.to_run) == 2
    assert (derived[0].run_dir / records.RUN_JSON).read_bytes() == before


def test_a_job_writes_what_hydra_writes(hydra_loader):
    loader, master = hydra_loader
    job = jobs.jobs(loader, master, [["planner=weighted_rrt", "seed=4", "budget=40"]])[0][0]
    outcome = jobs.execute(job)
    assert outcome.status == "ran", outcome.line
    hydra_dir = job.run_dir / ".hydra"
    ref = reference(loader, master, job.overrides, job.num)
    assert OmegaConf.to_container(OmegaConf.load(hydra_dir / "config.yaml")) == ref["saved"]
    assert OmegaConf.load(hydra_dir / "overrides.yaml") == job.overrides
    hydra_yaml = OmegaConf.to_container(OmegaConf.load(hydra_dir / "hydra.yaml"))
    assert hydra_yaml == {"hydra": ref["hydra"]}
    record = records.read_record(job.run_dir)
    assert record["config_hash"] == job.digest and record["config"] == job.config


def test_a_failing_job_is_recorded_not_raised(hydra_loader):
    loader, master = hydra_loader
    job = jobs.jobs(loader, master, [["planner=hs_rrt", "seed=0", "instance=0", "budget=40"]])[0]
    outcome = jobs.execute(job[0])
    assert outcome.status == "failed" and outcome.recorded
    assert "HS-RRT" in outcome.line and (job[0].run_dir / "failed.json").exists()


def test_batches_keep_the_jobs_on_one_map_together(hydra_loader):
    loader, master = hydra_loader
    batch = [
        [f"planner={p}", f"seed={s}"] for p in ("rrt", "weighted_rrt", "go_explore") for s in (0, 1)
    ]
    derived, _ = jobs.jobs(loader, master, batch)

    def seeds(size):
        return [[j.config["seed"] for j in g] for g in jobs.batches(derived, size=size)]

    assert seeds(4) == [[0, 0, 0], [1, 1, 1]]
    assert seeds(8) == [[0, 0, 0, 1, 1, 1]]  # one call, each map's jobs side by side
    assert seeds(2) == [[0, 0], [0], [1, 1], [1]]
    assert sorted(j.num for g in jobs.batches(derived, size=2) for j in g) == list(range(6))


def test_batches_pack_the_maps_of_a_sweep_over_seeds(hydra_loader):
    # each seed is its own map: a batch of one job each would cost a call to a worker (an array
    # task on Slurm) a job
    loader, master = hydra_loader
    derived, _ = jobs.jobs(loader, master, [["planner=rrt", f"seed={s}"] for s in range(10)])
    groups = jobs.batches(derived, size=4)
    assert [[j.num for j in g] for g in groups] == [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9]]


# -- the command line ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "argv, expected",
    [
        (["planner=rrt", "-m", "seed=range(3)"], ["planner=rrt", "seed=range(3)", "-m"]),
        (["-m", "a=1", "b=2"], ["a=1", "b=2", "-m"]),
        (["a=1", "b=2", "--multirun"], ["a=1", "b=2", "--multirun"]),
        (["a=1", "--cfg", "job", "b=2"], ["a=1", "b=2", "--cfg", "job"]),
        (["a=1", "-c", "job", "--resolve", "b=2"], ["a=1", "b=2", "-c", "job", "--resolve"]),
        (["--info", "a=1"], ["a=1", "--info"]),
        (["a=1", "--info", "config", "b=2"], ["a=1", "b=2", "--info", "config"]),
        (["a=1", "--cfg=hydra", "b=2"], ["a=1", "b=2", "--cfg=hydra"]),
        (["-cn", "other", "a=1"], ["a=1", "-cn", "other"]),
        (["a=1", "--", "-m"], ["a=1", "--", "-m"]),
        (["planner=rrt", "--multi", "seed=1"], ["planner=rrt", "seed=1", "--multi"]),
        (["a=1", "--cf", "job", "b=2"], ["a=1", "b=2", "--cf", "job"]),
    ],
)
def test_flags_go_after_the_overrides(argv, expected):
    assert hydra_argv(argv) == expected
