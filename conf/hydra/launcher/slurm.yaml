# The paper sweep on a Slurm cluster, through hydra-submitit-launcher:
#   python -m carrt.run -m hydra/launcher=slurm hydra.launcher.partition=<yours> \
#     +figure=dual_hallway seed='range(100)'
# One job = one exploration run: one core, well under 1 GB (the oracle on CascadingLockDoor is the
# largest, ~1.3 GB at its 5M-state bound), seconds to a minute. CA-RRT's first job trains the
# policy (a few seconds, under a file lock in models_dir: put models_dir on a shared filesystem,
# e.g. models_dir=$PWD/outputs/models) and the others read it.
defaults:
  - submitit_slurm

partition: null          # your partition (sinfo); null = the cluster's default
timeout_min: 30          # per job
cpus_per_task: 1         # the planners are single-threaded; torch is set to one thread
mem_gb: 2
array_parallelism: 256   # jobs of the array running at once
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
