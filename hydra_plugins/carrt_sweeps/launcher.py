"""carrt's Hydra launchers: `hydra/launcher=local` (the default) and `hydra/launcher=slurm`.

They launch carrt's exploration runs (`python -m carrt.run -m ...`) and only those: a job is
composed once per group of overrides and derived for the others (`carrt.jobs`), complete jobs
are skipped before anything is launched, and the rest run in batches in processes that stay
warm (`carrt.launch`): joblib's loky workers here, a submitit job array on Slurm. The other
Hydra launchers (`basic`, `joblib`, `submitit_local`, `submitit_slurm`) still work, one compose
and one Hydra job setup per job, with the same records.

This module is imported whenever Hydra scans its plugins: it imports carrt only when it
launches.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hydra.core.utils import JobReturn, JobStatus
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf


class CarrtLauncher(Launcher):
    """What both launchers share: compose, skip, dispatch (`dispatch` is theirs)."""

    def __init__(self, **params: Any) -> None:
        self.params = params
        self.config: DictConfig | None = None
        self.hydra_context: HydraContext | None = None

    def setup(
        self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig
    ) -> None:
        self.config = config
        self.hydra_context = hydra_context

    def launch(
        self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int
    ) -> Sequence[JobReturn]:
        from carrt import jobs

        assert self.config is not None and self.hydra_context is not None
        try:
            self.check()
        except ValueError as e:  # bad input: one line, before anything is composed or run
            print(f"carrt.run: error: {e}", file=sys.stderr)
            sys.exit(2)
        with self.starting(len(job_overrides)):
            plan = jobs.plan(
                self.hydra_context.config_loader, self.config, job_overrides, initial_job_idx
            )
            plan.sweep_dir.mkdir(parents=True, exist_ok=True)
            self.dispatch(plan)
        # failures are listed by carrt.sweep.FailureReport once the sweep is over
        returns = []
        for overrides in job_overrides:
            ret = JobReturn(overrides=list(overrides), status=JobStatus.COMPLETED)
            ret.return_value = None
            returns.append(ret)
        return returns

    def check(self) -> None:
        """Refuse a launcher setting that cannot work (ValueError naming it)."""

    def dispatch(self, plan) -> None:
        raise NotImplementedError

    def starting(self, jobs: int):
        """What runs beside the composing of `jobs` jobs, until they are dispatched."""
        return contextlib.nullcontext()


class JoblibLauncher(CarrtLauncher):
    """joblib's worker processes on this machine (loky's reusable pool):
    `hydra.launcher.n_jobs` of them (-1: one per core)."""

    def check(self) -> None:
        from carrt import launch

        launch.workers_for(self.params.get("n_jobs", -1))

    def starting(self, jobs: int):
        from carrt import launch

        assert self.config is not None
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        return launch.warming(self.params.get("n_jobs", -1), jobs, sweep_dir)

    def dispatch(self, plan) -> None:
        from carrt import launch

        launch.run_local(plan, self.params.get("n_jobs", -1))


class SlurmLauncher(CarrtLauncher):
    """A submitit job array whose every task runs `hydra.launcher.runs_per_task` runs."""

    def check(self) -> None:
        from carrt import launch

        launch.check_runs_per_task(self.params.get("runs_per_task"))
        clusters = ("slurm", "local", "debug")
        if self.params.get("cluster") not in clusters:
            raise ValueError(
                f"hydra.launcher.cluster={self.params.get('cluster')!r} is not valid: choose "
                "slurm, local (local processes) or debug (in this process)"
            )

    def dispatch(self, plan) -> None:
        from carrt import launch

        params = OmegaConf.to_container(OmegaConf.create(self.params), resolve=True)
        parameters = {
            "timeout_min": params["timeout_min"],
            "cpus_per_task": params["cpus_per_task"],
            "mem_gb": params["mem_gb"],
            "name": params.get("name") or "carrt",
            "slurm_array_parallelism": params["array_parallelism"],
        }
        if params.get("partition"):
            parameters["slurm_partition"] = params["partition"]
        for key, value in (params.get("additional_parameters") or {}).items():
            parameters[f"slurm_{key}"] = value
        launch.run_submitit(
            plan,
            cluster=params["cluster"],
            folder=params["submitit_folder"],
            runs_per_task=params["runs_per_task"],
            parameters=parameters,
        )
