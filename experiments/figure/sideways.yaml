# @package _global_
# The paper's Figure 3b: SidewaysDualHallway (no HS-RRT: its demonstration is of another map).
#   python -m carrt.run -m +figure=sideways seed='range(100)'
# (`make figures` runs every figure, resumably; `make figures SCALE=smoke` a small version;
# the budget, smoothing and output dirs every figure shares: _base.yaml.)
defaults:
  - _base
  - override /env: sideways

figure: sideways
hydra:
  sweeper:
    params:
      planner: rrt,weighted_rrt,ca_rrt,go_explore,ca_go_explore,frontier,ca_frontier,oracle
