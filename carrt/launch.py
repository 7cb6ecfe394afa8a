"""Dispatching a sweep's jobs: a pool of worker processes here, array tasks on a Slurm cluster.

The launchers (`hydra_plugins.carrt_sweeps`, selected with `hydra/launcher=local|slurm`) hand
this module a `carrt.jobs.Plan`: every job composed, the complete ones already set aside. What
runs here is only what is left:

- `run_local`: joblib's worker processes (loky's reusable executor, the pool `joblib.Parallel`
  runs on) that each take batches of jobs (the jobs on one map together, and the maps of a
  sweep over seeds several to a batch: a batch is one call to a worker) and keep their
  imports, the cloned policy and its cache of views warm from one job to the next, and from one
  sweep to the next in the same process (`make figures` runs every figure in one). One worker
  runs the jobs in this process.
- `run_submitit`: batches of `runs_per_task` jobs, one batch per task of a submitit job array
  (Slurm, or local processes to try it), each task running its batch in one process.

Both report each outcome as it arrives through `Progress`: one bar for the whole sweep in a
terminal, one line per job otherwise (piped, under CI).
"""

from __future__ import annotations

import importlib
import math
import os
import signal
import sys
import time
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, wait
from concurrent.futures.process import BrokenProcessPool  # loky's breaks subclass it
from contextlib import contextmanager
from pathlib import Path

from carrt import checkpoint, jobs
from carrt.checks import integer
from carrt.jobs import Job, Outcome, Plan
from carrt.sweep import launched, note_failure

# what every run imports, in a worker before its first job: there the first run freezes the
# collector's view of them (carrt.run), and loky's worker runs a full collection between two calls
# at most once a second, which would otherwise walk every module imported later (a run's records
# go through pyarrow.parquet, and pyarrow imports pandas)
PRELOAD = (
    "carrt.envs",
    "carrt.planners",
    "carrt.reach",
    "carrt.sim",
    "carrt.records",
    "yaml",
    "pyarrow.parquet",
    "pandas",
)
# a worker's batch: small enough to keep the workers' loads even and the progress live
MAX_BATCH = 8
# how long a worker idles before it exits: long enough to outlast the planning between two
# sweeps of one process (`make figures`), so that the next sweep finds the workers warm
IDLE_TIMEOUT_S = 300


def workers_for(n_jobs: int) -> int:
    """joblib's convention: n > 0 workers, or -1 for every core, -2 for all but one, ..."""
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs == 0:  # not a range
        raise ValueError(
            f"hydra.launcher.n_jobs={n_jobs!r} is not valid: choose a positive number of "
            "workers, or -1 for one per core (-2 for all cores but one, ...)"
        )
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return n_jobs if n_jobs > 0 else max(1, cores + 1 + n_jobs)


class Progress:
    """What a sweep shows while it runs: a bar in a terminal, one line per job otherwise."""

    def __init__(self, plan: Plan, workers: str, interactive: bool | None = None):
        launched()
        self.plan = plan
        self.ran = 0
        self.failed = 0
        if interactive is None:
            interactive = sys.stderr.isatty() and not os.environ.get("CI")
        self.bar = None
        other = (
            f"; {len(plan.other_code)} of them made by other code than this (their run.json's "
            "`code`): kept, delete their run dirs to run them again"
            if plan.other_code
            else ""
        )
        self._say(
            f"sweep {plan.sweep_dir}: {plan.total} jobs, {len(plan.complete)} complete "
            f"already (not run again{other}), {len(plan.to_run)} to run on {workers}",
            sys.stdout,
        )
        for outcome in plan.refused:
            self.report(outcome)
        if interactive and plan.to_run:
            from tqdm import tqdm

            self.bar = tqdm(total=len(plan.to_run), unit="run", desc="sweep", dynamic_ncols=True)

    @staticmethod
    def _say(line: str, stream) -> None:
        # one write of the whole line: it never interleaves with another process's
        stream.flush()
        os.write(stream.fileno(), (line + "\n").encode())

    def report(self, outcome: Outcome) -> None:
        if outcome.status == "failed":
            self.failed += 1
            note_failure(outcome.line)
            if self.bar is not None:
                self.bar.write(outcome.line, file=sys.stderr)
            else:
                self._say(outcome.line, sys.stderr)
        else:
            self.ran += 1
            if self.bar is None:
                self._say(outcome.line, sys.stdout)
        if self.bar is not None:
            self.bar.update(1)
            if self.failed:
                self.bar.set_postfix(failed=self.failed, refresh=False)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        self._say(
            f"sweep {self.plan.sweep_dir}: {self.plan.total} jobs: {len(self.plan.complete)} "
            f"complete already, {self.ran} ran, {self.failed} failed",
            sys.stdout,
        )


def _lost(batch: Sequence[Job], why: str) -> list[Outcome]:
    """Outcomes of a batch whose process died: what it completed counts, the rest failed."""
    out: list[Outcome] = []
    for job in _incomplete(batch, out.append):
        out.append(Outcome(job.num, "failed", f"FAILED {' '.join(job.overrides)}: {why}"))
    return out


def _worker_init() -> None:
    # Ctrl-C reaches the whole process group: a worker stops at once (a killed job leaves no
    # record, so the next sweep runs it again) and the sweep's own process reports it
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    # so a run there takes no signal: it resumes from its last periodic save (carrt.checkpoint)
    checkpoint.leave_signals_to_the_launcher()
    # what every run needs, imported while the sweep's process still plans and dispatches
    for name in PRELOAD:
        importlib.import_module(name)


MULTIRUN_YAML = "multirun.yaml"  # what Hydra writes into a sweep's dir before it launches


def _entries(folder: Path) -> list[Path]:
    return list(folder.iterdir()) if folder.is_dir() else []


@contextmanager
def warming(n_jobs: int, jobs: int, sweep_dir: Path) -> Iterator[None]:
    """The workers of a new sweep (its dir holds nothing but Hydra's multirun.yaml: every job
    will run) started while the sweep's process composes its jobs, so that their start and
    imports (`PRELOAD`) overlap the composing instead of following it. Within it, as within any
    pool of `run_local`, Ctrl-C and SIGTERM leave no worker. A sweep whose dir holds more
    (re-issued, resumed) starts them only once its plan has jobs to run."""
    workers = min(workers_for(n_jobs), jobs)
    sweep_dir = Path(sweep_dir)
    if workers < 2 or any(p.name != MULTIRUN_YAML for p in _entries(sweep_dir)):
        yield
        return
    with _Pool(workers) as executor:
        executor.submit(int)  # a first call starts every worker
        yield


def run_local(plan: Plan, n_jobs: int, interactive: bool | None = None) -> Progress:
    workers = min(workers_for(n_jobs), max(len(plan.to_run), 1))
    progress = Progress(plan, f"{workers} worker{'s' if workers > 1 else ''}", interactive)
    try:
        if workers == 1:
            for job in plan.to_run:
                progress.report(jobs.execute(job))
        else:
            size = max(1, min(MAX_BATCH, math.ceil(len(plan.to_run) / (4 * workers))))
            _pool(jobs.batches(plan.to_run, size), workers, progress.report)
    finally:
        progress.close()
    return progress


def _terminated(signum, frame):
    raise SystemExit(128 + signum)


def _pool(batches: list[list[Job]], workers: int, report: Callable[[Outcome], None]) -> None:
    """Run the batches in a pool of `workers`, a few batches a worker in flight at a time.

    A worker that dies (killed, out of memory) breaks the pool and the batches in flight with
    it. Their jobs that did not complete are then run one at a time in a worker of their own, so
    that the job whose process dies is the one that fails, and the others are run again; then
    the pool goes on with the rest."""
    todo = deque(batches)
    while todo:
        suspects = _parallel(todo, workers, report)
        if suspects:
            _one_at_a_time(suspects, report)


def _parallel(todo: deque, workers: int, report: Callable[[Outcome], None]) -> list[Job]:
    """Batches from `todo` until it is empty or the pool breaks; the jobs the break left
    incomplete."""
    suspects: list[Job] = []
    with _Pool(workers) as pool:
        pending: dict = {}
        while todo or pending:
            while todo and len(pending) < 2 * workers and not suspects:
                batch = todo.popleft()
                pending[pool.submit(jobs.execute_batch, batch)] = batch
            if not pending:
                break
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                batch = pending.pop(future)
                try:
                    outcomes = future.result()
                except BrokenProcessPool:
                    suspects += _incomplete(batch, report)
                    continue
                except Exception as e:  # the batch could not be sent or returned
                    outcomes = _lost(batch, f"{type(e).__name__}: {e}")
                for outcome in outcomes:
                    report(outcome)
    return suspects


def _one_at_a_time(suspects: list[Job], report: Callable[[Outcome], None]) -> None:
    for job in suspects:
        with _Pool(1) as pool:
            try:
                (outcome,) = pool.submit(jobs.execute_batch, [job]).result()
            except BrokenProcessPool:
                why = "its worker process died running it (killed, or out of memory?)"
                outcome = Outcome(job.num, "failed", f"FAILED {' '.join(job.overrides)}: {why}")
        report(outcome)


def _incomplete(batch: Sequence[Job], report: Callable[[Outcome], None]) -> list[Job]:
    """The jobs of a broken batch that did not complete; those that did are reported."""
    left = []
    for job in batch:
        if jobs.completed(job) is True:
            report(Outcome(job.num, "ran", f"complete: {job.run_dir}"))
        else:
            left.append(job)
    return left


class _Pool:
    """joblib's reusable pool of `workers` processes (loky's executor), which none outlives on
    an interruption (Ctrl-C, SIGTERM) or a break: its workers are then killed (a job they were
    running leaves no record, so the next sweep runs it again). After a sweep that ends well
    they stay, idle, for the next sweep of this process."""

    def __init__(self, workers: int):
        from joblib.externals.loky import get_reusable_executor

        self.executor = get_reusable_executor(
            max_workers=workers, timeout=IDLE_TIMEOUT_S, initializer=_worker_init
        )

    def __enter__(self):
        self.previous = signal.signal(signal.SIGTERM, _terminated)
        return self.executor

    def __exit__(self, kind, error, trace) -> None:
        signal.signal(signal.SIGTERM, self.previous)
        if kind is not None:
            self.executor.shutdown(wait=True, kill_workers=True)


def check_runs_per_task(runs_per_task) -> int:
    """The runs each array task runs, one after the other: a positive integer."""
    return integer("hydra.launcher.runs_per_task", runs_per_task, minimum=1)


def run_submitit(
    plan: Plan,
    *,
    cluster: str,
    folder: str,
    runs_per_task: int,
    parameters: dict,
    interactive: bool | None = None,
    poll_s: float = 1.0,
) -> Progress:
    import submitit

    check_runs_per_task(runs_per_task)
    batches = jobs.batches(plan.to_run, runs_per_task)
    progress = Progress(
        plan, f"{len(batches)} {cluster} task(s) of <= {runs_per_task}", interactive
    )
    try:
        if batches:
            executor = submitit.AutoExecutor(folder=folder, cluster=cluster)
            executor.update_parameters(**parameters)
            submitted = executor.map_array(jobs.execute_batch, batches)
            pending = dict(zip(submitted, batches, strict=True))
            while pending:
                for task in [t for t in pending if t.done()]:
                    batch = pending.pop(task)
                    try:
                        outcomes = task.result()
                    except Exception as e:  # the task died: timeout, preemption, memory
                        outcomes = _lost(batch, f"its {cluster} task ended ({type(e).__name__})")
                    for outcome in outcomes:
                        progress.report(outcome)
                if pending:
                    time.sleep(poll_s)
    finally:
        progress.close()
    return progress
