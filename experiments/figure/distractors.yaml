# @package _global_
# The paper's Figure 4a: DualHallway + Distractors (no HS-RRT: another map).
#   python -m carrt.run -m +figure=distractors seed='range(100)'
# (`make figures` runs every figure, resumably; `make figures SCALE=smoke` a small version;
# the budget, smoothing and output dirs every figure shares: _base.yaml.)
defaults:
  - _base
  - override /env: distractors

figure: distractors
hydra:
  sweeper:
    params:
      planner: rrt,weighted_rrt,ca_rrt,go_explore,ca_go_explore,frontier,ca_frontier,oracle
