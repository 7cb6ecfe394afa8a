# The default launcher of multiruns: carrt's own (hydra_plugins/carrt_sweeps) on joblib's worker
# processes. Each group of jobs that differ only in plain values (seed=...) is composed once,
# complete jobs are skipped before anything is launched, and the rest run in batches on joblib's
# reusable loky workers, which stay warm from one batch (and one sweep of the process) to the next.
#   hydra.launcher.n_jobs=N   workers (-1: one per core, -2: all but one, ...)
# Hydra's own launchers give the same records, a compose and a job setup per job:
# hydra/launcher=basic, joblib, submitit_local.
_target_: hydra_plugins.carrt_sweeps.launcher.JoblibLauncher
n_jobs: -1
