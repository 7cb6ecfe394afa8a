# The raw cloned probabilities throughout: no smoothing, no switch to the hand weights.
defaults:
  - /schema/smoothing@_here_: none  # its keys and their types
  - _self_
_target_: carrt.planners.NoSmoothing
