# @package _global_
# Go-Explore as its authors ran it: the presets of uber-research/go-explore's phase-1 scripts
# (conf/planner/go_explore_ref_{montezuma,pitfall,downscaled}.yaml, each citing its script's
# lines), on every paper map, beside carrt's variant (conf/planner/go_explore.yaml).
#   python -m carrt.run -m +figure=go_explore_ref seed='range(100)'
defaults:
  - _base

figure: go_explore_ref
hydra:
  sweeper:
    params:
      env: dual_hallway,sideways,distractors,distractors_obstacles,cascading_lock_door
      planner: go_explore_ref_montezuma,go_explore_ref_pitfall,go_explore_ref_downscaled
