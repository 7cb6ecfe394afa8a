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
# and 32 steps, and repeating with 0.5, saturated no more maps). On Atari (env=atari, with
# weights=atari) the reference's 100 steps at 0.95 (`carrt.on_game`: minigrid's, then Atari's;
# a minigrid config resolves to the values it had)
explore_steps: ${carrt.on_game:8,100}
repeat_prob: ${carrt.on_game:0.0,0.95}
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
# (Montezuma's script weighs horizontal 0.1 and vertical 0)
neighbour_weight: 1.0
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
# which doors' states a cell holds: none (Montezuma's cells hold the keys, not the doors),
# adjacent (the doors next to its position) or all (every door opened then copies every cell
# behind it, which the selection spreads over: fewer runs saturate)
doors: none
# The reference code's own rules (its counting, batches, vertical and score terms, the reward as
# score, the level in the cell, frame cells, the DONE cell) are options of GoExplore at carrt's
# defaults here; the reference scripts' presets set them (conf/planner/go_explore_ref_*.yaml,
# whose schema, go_explore_ref, has their keys: this one keeps its runs' config hashes).
