# @package _global_
# The paper's Figure 4b: DualHallway + Distractors & Obstacles (no HS-RRT: another map).
#   python -m carrt.run -m +figure=distractors_obstacles seed='range(100)'
# (`make figures` runs every figure, resumably; `make figures SCALE=smoke` a small version;
# the budget, smoothing and output dirs every figure shares: _base.yaml.)
defaults:
  - _base
  - override /env: distractors_obstacles

figure: distractors_obstacles
hydra:
  sweeper:
    params:
      planner: rrt,weighted_rrt,ca_rrt,go_explore,ca_go_explore,frontier,ca_frontier,oracle
