# Go-Explore (Ecoffet et al. 2021; for game reachability testing, Lu et al. 2022).
# Cells are (position, carried object); a cell is chosen with weight 1/sqrt(visits + 1),
# restored, and explored for explore_steps random steps that repeat the previous action with
# probability repeat_prob. Each step is one iteration.
defaults:
  - /schema/planner@_here_: go_explore  # its keys and their types
  - _self_
_target_: carrt.planners.GoExplore
name: go_explore
explore_steps: 16
repeat_prob: 0.5
weights: null
