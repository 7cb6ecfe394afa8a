# @package _global_
# What every figure of the paper shares: each experiments/figure/<name>.yaml lists this first,
# then its env and its planners. Not a figure of its own.
# seed picks the map instance and the planner's stream: 100 maps, none a demonstration's
# (HS-RRT runs on its demonstration's map, with 100 streams). Budget and smoothing: the paper's.
defaults:
  - override /smoothing: laplace

budget: 20000

hydra:
  sweep:
    # fixed, so that re-running the same command resumes instead of starting over
    dir: outputs/experiments/${scale}/${figure}
    subdir: ${env.name}/${planner.name}/seed=${seed}
