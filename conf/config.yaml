# carrt: one exploration run (python -m carrt.run), or a sweep (python -m carrt.run -m ...).
#   python -m carrt.run planner=rrt env=sideways seed=3
#   python -m carrt.run planner=rrt,weighted_rrt env=sideways -m seed='range(100)'
defaults:
  # the schema (carrt/schema.py): Hydra refuses a value of the wrong type when it composes
  - carrt_config
  - _self_
  - demo: dual_hallway
  # every env's keys and defaults, then the env's own
  - env_defaults
  - env: dual_hallway
  - planner: ca_rrt
  - bc: cnn
  - smoothing: laplace
  # the hand-crafted action weights (weighted RRT's, HS-RRT's, CA-RRT's fallback)
  - weights: ours
  # the env's rules: ours, or the authors' (rules=authors; conf/rules/ours.yaml lists them)
  - rules: ours
  # ours, or the paper protocol (the paper's open choices made closest to the paper)
  - protocol: ours
  # planted game bugs (carrt.bugs): none, wall_gap, softlock, key_skip, crash
  - bug: none
  - override hydra/launcher: local
  - override hydra/sweeper: carrt

# Picks the map instance (unless `instance` is set) and, through an independent random stream,
# the planner's randomness.
seed: 0
# The map instance: env.reset(seed=instance). Defaults to the seed, so that a sweep over seeds
# never evaluates two runs on the same map (the paper, Sec. V). HS-RRT fixes it to its
# demonstration's instance.
instance: ${seed}
# Iterations (RRT expansions; Go-Explore steps). The paper runs 20,000.
budget: 20000
# Once every reachable position is found the curve is flat, so stop there.
stop_at_saturation: true
# What a run's records are grouped under besides its env and planner (carrt.aggregate): empty
# for the paper's figures; an experiment that varies something else (weights, a policy's
# training seed, the env's rules) names it here, e.g. `variant: weights=${weights.name}`.
variant: ""
# Where cloned policies are kept (outputs/models/<hash of demo + bc config>.pt)
models_dir: outputs/models
# Progress bar in a single run; a sweep shows one bar for all its jobs in a terminal, and one
# summary line per job otherwise.
progress: true
# coverage.png in the run dir: auto draws it for a single run and leaves it out of a sweep (a
# matplotlib figure costs more than a short run; `python -m carrt.coverage RUN_DIR...` draws
# it afterwards); true or false for always or never. Like `progress`, not part of the hash.
coverage: auto
# A long run saves its search into its run dir (checkpoint.pkl) every this many seconds, and at
# once on SIGTERM, Ctrl-C or SIGUSR2 (Slurm's preemption, submitit's time limit); the same job run
# again resumes from the save, to the record an uninterrupted run gives (carrt/checkpoint.py).
# null: never. The planners whose loops resume: the RRT family's, and Go-Explore's on a game
# (a minigrid run ends long before its first save). Like `progress`, not part of the hash.
checkpoint_every_s: 300

# The experiment a run belongs to (experiments/figure/*.yaml set it) and its scale
# (`make figures SCALE=smoke`); they name the experiment's output dir.
figure: null
scale: full

hydra:
  # experiments/figure/<name>.yaml, selected with +figure=<name>
  searchpath:
    - file://experiments
    - pkg://carrt.games.conf
  run:
    dir: outputs/runs/${now:%Y-%m-%d_%H-%M-%S}_${env.name}_${planner.name}_s${seed}
  sweep:
    dir: outputs/multiruns/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${env.name}/${planner.name}/seed=${seed}_${hydra.job.num}
  job:
    chdir: false
  callbacks:
    # a failing job does not stop a sweep; this lists the failures at its end, exit code 1
    failures:
      _target_: carrt.sweep.FailureReport
