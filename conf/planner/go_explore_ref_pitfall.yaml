# Go-Explore as its authors ran it on Pitfall with domain-knowledge cells: the selection and
# archive of uber-research/go-explore's robustified/phase1_pitfall.sh, line 17,
#   main.py --seen_weight=1 --chosen_weight=0 --chosen_since_new_weight=0
#           --high_score_weight=0 --horiz_weight=0 --vert_weight=0 --pitfall_treasure_type=none
#           --remember_rooms --reset_cell_on_update --game=pitfall
# with main.py's defaults (robustified/goexplore_py/main.py) for what the script leaves out:
# the selection is the times seen alone. What differs from the reference: README, "Planners".
#   python -m carrt.run planner=go_explore_ref_pitfall env=dual_hallway seed=0
# On Atari it takes a room cell (Venture, PrivateEye): carrt knows no room byte of Pitfall, whose
# room the reference counts along the path (README, "Planners"):
#   python -m carrt.run planner=go_explore_ref_pitfall env=atari env.game=Venture cell=room
defaults:
  - /schema/planner@_here_: go_explore_ref  # its keys and their types
  - _self_
_target_: carrt.planners.GoExplore
name: go_explore_ref_pitfall
# --seen_weight=1, --chosen_weight=0, --chosen_since_new_weight=0 (phase1_pitfall.sh 17), every
# power main.py's 0.5 (main.py 583-587)
seen: [1.0, 0.5]
chosen: [0.0, 0.5]
chosen_since_new: [0.0, 0.5]
# --horiz_weight=0, --vert_weight=0 (phase1_pitfall.sh 17)
neighbour_weight: 0.0
vertical_weight: 0.0
# --high_score_weight=0 (phase1_pitfall.sh 17), --low_score_weight 0 (main.py 594)
high_score_weight: 0.0
low_score_weight: 0.0
# --low_level_weight at main.py's 1.0 (main.py 596): no level term
low_level_weight: 1.0
door_weight: 0.0  # ours, not the reference's
# the reference's bookkeeping (goexplore.py 916-1008), --reset_cell_on_update
# (phase1_pitfall.sh 17; goexplore.py 1003-1008), batches of main.py's 100 (main.py 552):
# conf/planner/go_explore_ref_montezuma.yaml says what each does
counting: reference
reset_on_update: true
batch: 100
# the reward accumulated along the path, Montezuma's kind (go_explore_ref_montezuma.yaml says
# how it maps)
score: reward
# Pitfall's cell: level (always 0: pitfall_env.py 20), treasures (none with
# --pitfall_treasure_type=none), room, x, y (main.py 113-116). A minigrid map's locked door is
# passed only by a state that carries its key, so the cell holds the carried object, as carrt's
# domain-knowledge cell does, and the level (locks opened) as the reference's has one
level_in_cell: true
cell: domain
doors: none
done_cell: true  # goexplore.py 404, 952-953
# carrt's explorer on minigrid, as go_explore_ref_montezuma.yaml says why; on Atari main.py
# 547-548's literally (100 steps, a mean repeat of 20, uniform actions)
explore_steps: ${carrt.on_game:8,100}
repeat_prob: ${carrt.on_game:0.0,0.95}
weights: ${carrt.on_game:${weights.per_action},null}
