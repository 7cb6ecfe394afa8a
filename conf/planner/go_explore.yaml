# carrt's variant of Go-Explore (Ecoffet et al., Nature 2021), ours: its exploration phase with
# a restorable simulator, as game reachability testing runs it (Lu et al. 2022), with the
# reference code's kinds of rule (robustified/goexplore_py: its WeightedSelector's terms,
# should_accept_cell, the level term) and values tuned here. Each step of an exploration is one
# iteration. Every rule: carrt/planners/go_explore.py; where it deviates from the reference:
# README, "Planners"; Go-Explore as its authors ran it: conf/planner/go_explore_ref_*.yaml.
# The values below were chosen on instances 3000-3039 of the five paper maps, outside every
# sweep's seeds.
defaults:
  - /schema/planner@_here_: go_explore  # its keys and their types
  - _self_
_target_: carrt.planners.GoExplore
name: go_explore
# Atari's 100 steps at 95% repetition suit frame-level actions; here one action is one cell or
# a quarter turn, and repeating a turn undoes nothing new: 8 steps, no repetition (6, 12, 16
# and 32 steps, and repeating with 0.5, saturated no more maps)
explore_steps: 8
repeat_prob: 0.0
# the prior of a new action: the hand weights (null: uniform over the seven actions)
weights: ${weights.per_action}
# [weight, power] of the times seen, times chosen, times chosen since it led to a new cell:
# the reference selector class's default weights (randselectors.py 53) with main.py's default
# powers (0.5), which no script runs together; the weights of its Montezuma domain-knowledge
# script (seen 1, the others 0, neighbour 0.1) saturated fewer CascadingLockDoor runs
seen: [0.1, 0.5]
chosen: [1.0, 0.5]
chosen_since_new: [1.0, 0.5]
# per neighbouring position missing from the archive in the cell's context, on both axes
# (vertical_weight null; Montezuma's script weighs horizontal 0.1 and vertical 0)
neighbour_weight: 1.0
vertical_weight: null
# the reference's high/low score terms (randselectors.py get_pos_weight): none here
high_score_weight: 0.0
low_score_weight: 0.0
# a cell's weight is multiplied by this per level (lock opened) its state lies below the
# archive's best: the reference's level term (its Montezuma script's 0.1; 0.01 saturated more
# CascadingLockDoor runs)
low_level_weight: 0.01
# per door next to the cell's position that no state has stood in yet (ours, not the paper's:
# every wall next to a position is a missing neighbour too, so the neighbour term cannot tell a
# door from a wall; without it (0) fewer Distractors runs saturate:
# experiments/figure/go_explore_no_door_bonus.yaml, in REPORT.md as go_explore [door_weight=0])
door_weight: 30.0
# a cell whose state is replaced by a better one (a higher score, or as high and shorter)
# counts as never seen nor chosen again, at once (with counting: reference, as the reference's
# --reset_cell_on_update does it: once its batch is processed, new cells too); off: it re-chose
# every cell a door opened elsewhere made better
reset_on_update: false
# carrt's counting: every step in a known cell adds 1 to its times seen, a new cell starts at
# 0, chosen-since-new restarts on a new cell only (reference: the reference's bookkeeping)
counting: carrt
# a state's score is its progress (doors open, locks opened, an object carried); reward: the
# reward accumulated along the path, the reference's (each door opened and object picked up
# paying once, as Montezuma's keys and doors do)
score: progress
# cells drawn per selection, from one set of weights (the reference draws 100)
batch: 1
# whether the level (locks opened) is part of a cell (the reference's Montezuma cell has it)
level_in_cell: false
# domain: the position, the object carried and the doors per `doors`; frame: every object's
# code (the downscaled preset's)
cell: domain
# every state that ends the game one DONE cell (the reference's), or a cell of its own
done_cell: false
# which doors' states a cell holds: none (Montezuma's cells hold the keys, not the doors),
# adjacent (the doors next to its position) or all (every door opened then copies every cell
# behind it, which the selection spreads over: fewer runs saturate)
doors: none
