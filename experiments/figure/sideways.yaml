# @package _global_
# The paper's Figure 3b: SidewaysDualHallway (HS-RRT cannot run: its demonstration is of another map).
#   python -m carrt.run -m +figure=sideways seed='range(100)'
# (`make figures` runs every figure, resumably; `make figures SCALE=smoke` a small version.)
# seed picks the map instance and the planner's stream: 100 maps, none a demonstration's
# (HS-RRT runs on its demonstration's map, with 100 streams). Budget and smoothing: the paper's.
defaults:
  - override /env: sideways
  - override /smoothing: laplace

figure: sideways
budget: 20000

hydra:
  sweeper:
    params:
      planner: rrt,weighted_rrt,ca_rrt,go_explore,oracle
  sweep:
    # fixed, so that re-running the same command resumes instead of starting over
    dir: outputs/experiments/${scale}/${figure}
    subdir: ${env.name}/${planner.name}/seed=${seed}
