# @package _global_
# The paper's Figure 3a: DualHallway.
#   python -m carrt.run -m +figure=dual_hallway seed='range(100)'
# (`make figures` runs every figure, resumably; `make figures SCALE=smoke` a small version;
# the budget, smoothing and output dirs every figure shares: _base.yaml.)
defaults:
  - _base
  - override /env: dual_hallway

figure: dual_hallway
hydra:
  sweeper:
    params:
      planner: rrt,weighted_rrt,ca_rrt,hs_rrt,go_explore,ca_go_explore,frontier,ca_frontier,oracle
