# The default launcher of multiruns: joblib worker processes, one per core (-1).
# Another count: hydra.launcher.n_jobs=N. Slurm: hydra/launcher=slurm (see slurm.yaml).
defaults:
  - joblib

n_jobs: -1
