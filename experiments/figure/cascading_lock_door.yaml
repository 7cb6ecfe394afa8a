# @package _global_
# The paper's Figure 5: CascadingLockDoor (its own demonstration).
#   python -m carrt.run -m +figure=cascading_lock_door seed='range(100)'
# (`make figures` runs every figure, resumably; `make figures SCALE=smoke` a small version;
# the budget, smoothing and output dirs every figure shares: _base.yaml.)
defaults:
  - _base
  - override /env: cascading_lock_door

figure: cascading_lock_door
hydra:
  sweeper:
    params:
      planner: rrt,weighted_rrt,ca_rrt,hs_rrt,go_explore,ca_go_explore,frontier,ca_frontier,oracle
