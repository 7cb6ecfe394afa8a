# The default sweeper: Hydra's basic sweeper (the grid of the command line and of
# hydra.sweeper.params), which with carrt's launchers does not compose every job twice
# (hydra_plugins/carrt_sweeps/sweeper.py). hydra/sweeper=basic is Hydra's own.
_target_: hydra_plugins.carrt_sweeps.sweeper.CarrtSweeper
max_batch_size: null
params: null
