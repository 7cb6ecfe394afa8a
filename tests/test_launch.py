"""What a sweep shows while it runs, and how many workers it takes."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from carrt import launch
from carrt.jobs import Outcome, Plan


def plan(tmp_path: Path, to_run: int, complete: int = 0) -> Plan:
    return Plan(
        sweep_dir=tmp_path,
        total=to_run + complete,
        to_run=[object()] * to_run,
        complete=[tmp_path / str(i) for i in range(complete)],
    )


def outcomes(n: int, failed: int = 0) -> list[Outcome]:
    ran = [Outcome(i, "ran", f"run {i} done") for i in range(n - failed)]
    return ran + [Outcome(n + i, "failed", f"FAILED job {i}") for i in range(failed)]


def test_a_terminal_shows_one_bar_for_the_whole_sweep(tmp_path, capfd):
    progress = launch.Progress(plan(tmp_path, 3, complete=2), "2 workers", interactive=True)
    for outcome in outcomes(3, failed=1):
        progress.report(outcome)
    progress.close()
    out, err = capfd.readouterr()
    assert "5 jobs, 2 complete already (not run again), 3 to run on 2 workers" in out
    assert "5 jobs: 2 complete already, 2 ran, 1 failed" in out
    assert "run 0 done" not in out and "run 0 done" not in err  # the bar, not a line per job
    assert "3/3" in err and "failed=1" in err and "FAILED job 0" in err


def test_piped_a_line_per_job(tmp_path, capfd):
    progress = launch.Progress(plan(tmp_path, 3), "1 worker", interactive=False)
    for outcome in outcomes(3, failed=1):
        progress.report(outcome)
    progress.close()
    out, err = capfd.readouterr()
    assert out.count(" done\n") == 2 and "FAILED job 0" in err
    assert "3/3" not in err
    assert out.splitlines()[-1].endswith("3 jobs: 0 complete already, 2 ran, 1 failed")


@pytest.mark.parametrize("bad", [0, 1.5, "two", True])
def test_a_bad_worker_count_is_named(bad):
    with pytest.raises(ValueError, match=f"n_jobs={bad!r} is not valid"):
        launch.workers_for(bad)


def test_negative_counts_leave_cores_free():
    cores = launch.workers_for(-1)
    assert cores >= 1 and launch.workers_for(3) == 3
    assert launch.workers_for(-2) == max(1, cores - 1)


def _pid() -> int:
    import os

    return os.getpid()


def test_the_workers_are_joblibs_and_stay_warm_from_one_pool_to_the_next():
    # the same loky executor (and so the same worker processes, their imports and caches) is
    # handed to the next batch of batches, as `make figures` runs one sweep after another
    from joblib.externals.loky.reusable_executor import _ReusablePoolExecutor

    with launch._Pool(2) as first:
        pids = {first.submit(_pid).result() for _ in range(8)}
    with launch._Pool(2) as second:
        again = {second.submit(_pid).result() for _ in range(8)}
    assert isinstance(first, _ReusablePoolExecutor) and second is first
    assert again <= pids and len(pids) <= 2


def _collector_after_a_run(config: dict, run_dir: Path) -> tuple[int, int]:
    import gc

    from carrt.run import run

    run(config, run_dir, multirun=True)
    return len(gc.get_objects()), gc.get_freeze_count()


def test_a_worker_leaves_its_collector_next_to_nothing_to_walk(tmp_path):
    # loky's worker runs a full collection between two calls (at most once a second); what it
    # walks is what the worker's first run did not freeze: nearly nothing, when a worker has
    # imported what a run imports (launch.PRELOAD) before that run
    from hydra import compose, initialize_config_dir

    from carrt.run import resolved

    conf = Path(__file__).resolve().parents[1] / "conf"
    with initialize_config_dir(config_dir=str(conf), version_base="1.3"):
        cfg = compose("config", overrides=["planner=weighted_rrt", "seed=0", "budget=300"])
    with launch._Pool(2) as pool:
        tracked, frozen = pool.submit(_collector_after_a_run, resolved(cfg), tmp_path).result()
    assert frozen > 0 and tracked < frozen / 20, (tracked, frozen)


def _alive(pid: int) -> bool:
    """Whether the process runs (a zombie, killed and not yet reaped, does not)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state not in ("Z", "X")


def _gone(pids: set[int], within_s: float = 30.0) -> bool:
    # the killed workers are reaped by loky's own thread, in its time
    deadline = time.monotonic() + within_s
    while any(_alive(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    return not any(_alive(pid) for pid in pids)


def test_a_new_sweeps_workers_start_while_it_plans_and_an_interruption_there_leaves_none(
    tmp_path,
):
    # Hydra writes multirun.yaml into the sweep's dir before it launches: nothing else is there
    (tmp_path / launch.MULTIRUN_YAML).write_text("")
    with pytest.raises(SystemExit):
        with launch.warming(2, 10, tmp_path):
            from joblib.externals.loky import get_reusable_executor

            pids = {get_reusable_executor().submit(_pid).result() for _ in range(8)}
            raise SystemExit(143)  # what SIGTERM raises while the sweep plans (launch._Pool)
    assert pids and _gone(pids)


def test_a_sweep_dir_with_runs_in_it_starts_no_worker_before_its_plan(tmp_path, monkeypatch):
    started = []
    monkeypatch.setattr(launch, "_Pool", lambda workers: started.append(workers))
    (tmp_path / launch.MULTIRUN_YAML).write_text("")
    (tmp_path / "dual_hallway").mkdir()  # a run dir of an earlier issue of the sweep
    with launch.warming(2, 10, tmp_path):
        pass
    with launch.warming(1, 10, tmp_path.parent / "new"):  # one worker: the jobs run here
        pass
    assert started == []
