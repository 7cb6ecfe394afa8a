# Go-Explore as its authors ran it without domain knowledge (downscaled frames as cells): the
# selection and archive of uber-research/go-explore's robustified/phase1_downscaled.sh, line 18,
#   main.py --seen_weight=1.0 --reset_cell_on_update --game=generic_$game --state_is_pixels
#           --high_score_weight=0.0 --batch_size=100 --dynamic_state --cell_split_factor=0.125
#           (and the dynamic downscaling's other settings)
# with main.py's defaults (robustified/goexplore_py/main.py) for what the script leaves out:
# the selection is the times seen alone. What differs from the reference: README, "Planners".
#   python -m carrt.run planner=go_explore_ref_downscaled env=dual_hallway seed=0
#   python -m carrt.run planner=go_explore_ref_downscaled env=atari cell=downscaled env.game=Pitfall
defaults:
  - /schema/planner@_here_: go_explore_ref  # its keys and their types
  - _self_
_target_: carrt.planners.GoExplore
name: go_explore_ref_downscaled
# --seen_weight=1.0 (phase1_downscaled.sh 18), power 0.5; chosen and chosen-since-new at
# main.py's weight 0, power 0.5 (main.py 583-587)
seen: [1.0, 0.5]
chosen: [0.0, 0.5]
chosen_since_new: [0.0, 0.5]
# --horiz_weight, --vert_weight at main.py's 0 (main.py 592-593); a frame cell has no position
# for the reference's neighbour term anyway (randselectors.py 203-205)
neighbour_weight: 0.0
vertical_weight: 0.0
# --high_score_weight=0.0 (phase1_downscaled.sh 18), --low_score_weight 0 (main.py 594)
high_score_weight: 0.0
low_score_weight: 0.0
# main.py's 1.0 (main.py 596), and a frame cell has no level term (randselectors.py 246)
low_level_weight: 1.0
door_weight: 0.0  # ours, not the reference's
# the reference's bookkeeping (goexplore.py 916-1008), --reset_cell_on_update and
# --batch_size=100 (phase1_downscaled.sh 18): go_explore_ref_montezuma.yaml says what each does
counting: reference
reset_on_update: true
batch: 100
# the reward accumulated along the path, Montezuma's kind (go_explore_ref_montezuma.yaml says
# how it maps)
score: reward
# The cell. The reference's is the frame downscaled to a size and a number of grey levels that
# it searches for, so that the recent frames make about 0.125 as many cells as frames
# (--dynamic_state, --cell_split_factor=0.125; goexplore.py 443-560), first after 10,000 frames
# (one cell until then: --first_compute_archive_size=1) and again every 10,000,000: sizes fitted
# to Atari's 500,000,000-frame budget, not to a 20,000-step one. Here a minigrid frame at one
# pixel a tile: the position and every object's code (where it lies and its state, a dropped key
# included), all a frame shows but the agent's facing, which no downscaling of a tile keeps
cell: frame
level_in_cell: false  # a frame shows the locks opened already
doors: none  # (a frame holds every door)
done_cell: true  # goexplore.py 404, 952-953
# carrt's explorer on minigrid, as go_explore_ref_montezuma.yaml says why; on Atari main.py
# 547-548's literally (100 steps, a mean repeat of 20, uniform actions)
explore_steps: ${carrt.on_game:8,100}
repeat_prob: ${carrt.on_game:0.0,0.95}
weights: ${carrt.on_game:${weights.per_action},null}
