# The raw cloned probabilities throughout: no smoothing, no switch to the hand weights.
_target_: carrt.planners.NoSmoothing
