# @package _global_
# carrt's Go-Explore variant without its door bonus (planner.door_weight=0: no weight for a door
# next to a cell that no state has stood in yet), on every paper map, beside the default's
# (conf/planner/go_explore.yaml). Still carrt's variant, not the reference's selection: the
# reference scripts' presets run in experiments/figure/go_explore_ref.yaml.
#   python -m carrt.run -m +figure=go_explore_no_door_bonus seed='range(100)'
defaults:
  - _base

figure: go_explore_no_door_bonus
variant: door_weight=0
hydra:
  sweeper:
    params:
      env: dual_hallway,sideways,distractors,distractors_obstacles,cascading_lock_door
      planner: go_explore
      planner.door_weight: "0"
