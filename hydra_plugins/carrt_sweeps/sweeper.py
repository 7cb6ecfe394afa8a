"""carrt's sweeper (`hydra/sweeper=carrt`, the default): Hydra's basic sweeper, whose grid
and `hydra.sweeper.params` it keeps, without composing every job before it launches them.

Hydra's sweeper composes each job of a batch once to check it (`validate_batch_is_legal`), and
its launchers compose it again to run it. carrt's launchers compose each group of jobs before
they run any (`carrt.jobs`), so a job that cannot be composed still stops the sweep before
anything is launched; with them the check is left out. With another launcher it is kept.
"""

from __future__ import annotations

from collections.abc import Sequence

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

from hydra_plugins.carrt_sweeps.launcher import CarrtLauncher


class CarrtSweeper(BasicSweeper):
    def validate_batch_is_legal(self, batch: Sequence[Sequence[str]]) -> None:
        if isinstance(self.launcher, CarrtLauncher):
            return
        super().validate_batch_is_legal(batch)
