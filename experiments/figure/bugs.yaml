# @package _global_
# Finding bugs (issue #14; Lu et al. 2022 measure game testing on planted bugs): every bug kind
# (conf/bug/) on the paper's DualHallway, Sideways and CascadingLockDoor and on three stock
# minigrid games (experiments/bug_map/), every planner but HS-RRT (it needs a demonstration of
# the map: experiments/figure/bugs_hs_rrt.yaml runs it where there is one), 100 instances, one
# bug planted per run, placed per instance from the seed.
#   python -m carrt.run -m +figure=bugs seed='range(100)'
# A run stops once its bug is found (with a monitor carrt's planners stop there, not at
# saturation: the curve of a bug is its found_at alone), else at the budget: the paper's.
# Its runs live apart from the paper's figures (outputs/bugs/), so that the paper's aggregate
# never mixes them in; `python -m carrt.analysis.bugs` aggregates them.
defaults:
  - _base

figure: bugs
hydra:
  sweep:
    dir: outputs/bugs/${scale}/${figure}
    subdir: ${bug.name}/${env.name}/${planner.name}/seed=${seed}
  sweeper:
    params:
      +bug_map: dual_hallway,sideways,cascading_lock_door,doorkey,unlock_pickup,locked_room
      bug: all
      planner: rrt,weighted_rrt,ca_rrt,ca_rrt_seed_only,ca_rrt_prior_only,go_explore,ca_go_explore,frontier,ca_frontier,oracle
