# Go-Explore as its authors ran it on Montezuma's Revenge with domain-knowledge cells: the
# selection and archive of uber-research/go-explore's robustified/phase1_montezuma.sh, line 17,
#   main.py --seen_weight=1 --high_score_weight=1 --horiz_weight=0.1 --vert_weight=0
#           --low_level_weight=0.1 --remember_rooms --reset_cell_on_update --game=montezuma
# with main.py's defaults (robustified/goexplore_py/main.py) for what the script leaves out.
# Each value cites its line; where a minigrid game has no counterpart, the mapping is written
# down, and README, "Planners", lists what differs from the reference. On Atari it runs with the
# game's cell (cell=montezuma, its default), the ALE's reward and the reference's explorer
# (README, "Real games", Go-Explore on Atari):
#   python -m carrt.run planner=go_explore_ref_montezuma env=dual_hallway seed=0
#   python -m carrt.run planner=go_explore_ref_montezuma env=atari budget=500000 seed=0
defaults:
  - /schema/planner@_here_: go_explore_ref  # its keys and their types
  - _self_
_target_: carrt.planners.GoExplore
name: go_explore_ref_montezuma
# [weight, power] of the count terms, w / (count + 1)^p (randselectors.py 153-154):
# --seen_weight=1 (phase1_montezuma.sh 17), --seen_power 0.5 (main.py 583); chosen and
# chosen-since-new at main.py's defaults, weight 0 and power 0.5 (main.py 584-587)
seen: [1.0, 0.5]
chosen: [0.0, 0.5]
chosen_since_new: [0.0, 0.5]
# per missing neighbour: --horiz_weight=0.1 for the cells left and right, --vert_weight=0 for
# those above and below (phase1_montezuma.sh 17; randselectors.py 229-236); x is minigrid's
# column, y its row, as they are Montezuma's
neighbour_weight: 0.1
vertical_weight: 0.0
# no cell of the same position and level holds more objects: --high_score_weight=1; fewer:
# --low_score_weight 0 (phase1_montezuma.sh 17, main.py 594-595; randselectors.py 206-236).
# Montezuma's cell's "score" is the keys it holds, ordered by their number (convert_score,
# randselectors.py 45-49); here the objects the cell holds (CellAbstraction.objects: the one
# carried, with `doors: none`)
high_score_weight: 1.0
low_score_weight: 0.0
# times --low_level_weight=0.1 per level below the archive's best (phase1_montezuma.sh 17;
# randselectors.py 244-247); the level is the locks opened
low_level_weight: 0.1
# ours, not the reference's (its --door_weight is Fetch's door term, randselectors.py 202)
door_weight: 0.0
# the reference's bookkeeping of an exploration (goexplore.py 916-1008): the chosen cell counts
# as seen; each distinct cell once per exploration; a new cell starts at 1; any cell added or
# improved resets the chosen cell's chosen-since-new (goexplore.py 987)
counting: reference
# --reset_cell_on_update (phase1_montezuma.sh 17, main.py 553): every cell a batch added or
# improved counts as never seen nor chosen once the batch is processed (goexplore.py 1003-1008)
reset_on_update: true
# batches of cells: main.py's --batch_size 100 (main.py 552; goexplore.py 875: 100 cells drawn
# with replacement from one set of weights, randselectors.py 356-360, each explored from the
# state it had then)
batch: 100
# a cell's score is the reward accumulated along the path to it (goexplore.py 927, 978, 992),
# higher first, then shorter (should_accept_cell, optimize_score on: main.py 550, goexplore.py
# 1012-1019). Montezuma pays as a key is taken and a door opened; minigrid's own reward only on
# the step that ends the episode (the DONE cell's), which would leave every state in the
# archive at 0 and no door opened worth keeping. So the reward is Montezuma's kind: 1 for each
# door the path opened and each object it picked up, once each, and 1 per lock opened, never
# taken back (carrt/planners/go_explore.py, CellAbstraction.reward)
score: reward
# Montezuma's cell: level, objects (keys, with --remember_rooms which), room, x, y (main.py
# 103-106): here the level (locks opened) is part of the cell, the carried object is its keys,
# the position its room and x, y, and no door's state is in it, as none is in Montezuma's
level_in_cell: true
cell: domain
doors: none
# every state that ends the game is one DONE cell, never chosen (goexplore.py 404, 952-953;
# randselectors.py 241-242); the position it stands on still counts as found
done_cell: true
# The explorer. The script leaves main.py's: 100 steps, each action repeated a geometric number
# of times of mean 20, drawn uniformly (main.py 547-548, explorers.py 25-41). Those count Atari
# frames, where moving one cell takes many; a minigrid action moves a whole cell or turns, so
# this keeps carrt's explorer (conf/planner/go_explore.yaml): 8 steps, no repetition, the hand
# weights. On Atari (env=atari) the reference's literally, in its own units: 100 steps, repeating
# with 0.95 (a hold of mean 20), uniform over the 18 actions (`carrt.on_game`: minigrid's values
# first, Atari's second; a minigrid config resolves to the values it had, and keeps its hash)
explore_steps: ${carrt.on_game:8,100}
repeat_prob: ${carrt.on_game:0.0,0.95}
weights: ${carrt.on_game:${weights.per_action},null}
