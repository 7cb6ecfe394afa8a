# @package _global_
# Go-Explore with the published selector (planner.door_weight=0: no bonus for a door next to a
# cell), on every paper map, beside the default's, which has one (conf/planner/go_explore.yaml).
#   python -m carrt.run -m +figure=go_explore_published seed='range(100)'
defaults:
  - _base

figure: go_explore_published
variant: door_weight=0
hydra:
  sweeper:
    params:
      env: dual_hallway,sideways,distractors,distractors_obstacles,cascading_lock_door
      planner: go_explore
      planner.door_weight: "0"
