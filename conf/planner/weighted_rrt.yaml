# RRT with hand-crafted action weights (Zhan et al. 2018; the paper's "weighted RRT").
# The weights and their reasoning: `hand_weights` in conf/config.yaml.
defaults:
  - /schema/planner@_here_: rrt  # its keys and their types
  - _self_
_target_: carrt.planners.RRT
name: weighted_rrt
prior:
  _target_: carrt.planners.FixedPrior
  weights: ${hand_weights}
