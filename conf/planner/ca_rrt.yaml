# CA-RRT (the paper, Sec. III): seeded by rollouts of a policy cloned from the demonstration's
# first-person views, then the RRT loop with the policy's smoothed probabilities as its prior,
# and the hand weights once the smoothing reaches its cutoff.
defaults:
  - /schema/planner@_here_: ca_rrt  # its keys and their types
  - _self_
_target_: carrt.planners.ca_rrt
name: ca_rrt
policy:
  # trains on demand (under a file lock) when its checkpoint is missing
  _target_: carrt.bc.load_policy
  _recursive_: false
  demo: ${demo}
  bc: ${bc}
  models_dir: ${models_dir}
smoothing: ${smoothing}
fallback: ${hand_weights}
# K rollouts of N steps (the paper's Algorithm 1 gives neither). Chosen so that the rollouts
# reach about as far as the paper's (~101 of 213 positions on DualHallway, ~83 of 201 on
# Sideways): `python -m carrt.studies --only rollouts` prints how far 8 x 200 reaches with the
# shipped demonstration, beside 4x100, 4x200, 8x100 and 16x100. These 1,600 steps are counted
# in env_steps, not in iterations.
rollouts: 8
rollout_steps: 200
