# Go-Explore (Ecoffet et al., Nature 2021), its exploration phase with a restorable simulator, as
# game reachability testing runs it (Lu et al. 2022), with the selection its authors ran on
# Montezuma's Revenge with domain-knowledge cells (the reference code's
# robustified/generic_montezuma_domain_knowledge script: --seen_weight=1 --horiz_weight=0.1
# --low_level_weight=0.1 --reset_cell_on_update, the other count weights 0, powers 0.5).
# Each step of an exploration is one iteration. Every rule: carrt/planners/go_explore.py; where
# it deviates from the paper: README, "Planners".
defaults:
  - /schema/planner@_here_: go_explore  # its keys and their types
  - _self_
_target_: carrt.planners.GoExplore
name: go_explore
# Atari's 100 steps at 95% repetition suit frame-level actions; here one action is one cell or
# a quarter turn, and repeating a turn undoes nothing new: 8 steps, no repetition (chosen on
# instances 3000-3039 of the five paper maps, outside every sweep's seeds: 6, 8, 12, 16 and 32
# steps, and 50% repetition, were tried)
explore_steps: 8
repeat_prob: 0.0
# the prior of a new action: the hand weights (null: uniform over the seven actions)
weights: ${weights.per_action}
# [weight, power] of the times seen, times chosen, times chosen since it led to a new cell
seen: [1.0, 0.5]
chosen: [0.0, 0.5]
chosen_since_new: [0.0, 0.5]
# per neighbouring position missing from the archive in the cell's context (Montezuma's
# horizontal weight; one value on a grid whose axes are alike)
neighbour_weight: 0.1
# a cell's weight is multiplied by this per point its state's score lies below the archive's
# best (the reference's level term, the score standing for the level: see go_explore.py)
low_level_weight: 0.1
# a cell whose state is replaced by a better one (a higher score, or as high and shorter)
# counts as never seen nor chosen again
reset_on_update: true
# which doors' states a cell holds: none (Montezuma's cells hold the keys, not the doors),
# adjacent (the doors next to its position) or all (every door opened then copies every cell
# behind it, which the selection spreads over: fewer runs saturate; README, "Planners")
doors: none
