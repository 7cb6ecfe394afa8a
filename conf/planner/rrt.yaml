# Vanilla goal-free RRT (Zhan et al. 2018): actions uniform over minigrid's 7.
_target_: carrt.planners.RRT
name: rrt
prior:
  _target_: carrt.planners.FixedPrior
  weights: [1, 1, 1, 1, 1, 1, 1]
