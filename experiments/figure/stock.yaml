# @package _global_
# Stock minigrid envs, hard ones for exploration, tried as a new user would: every planner on
# 100 instances of each (not a figure of the paper). CA-RRT, CA-Go-Explore and CA-Frontier use
# the DualHallway demonstration (conf/config.yaml's default demo): what a policy cloned on one
# game brings to others. HS-RRT is left out: it replays its demonstration on that
# demonstration's own map.
#   python -m carrt.run -m +figure=stock seed='range(100)'
# (`make figures` runs it after the paper's figures; the output dirs: _base.yaml.)
defaults:
  - _base
  - override /env: minigrid

figure: stock
# A quarter of the paper's budget: Frontier saturates every one of these envs well within it
# (README, "Planners"), and the RRTs' full-budget runs then cost a quarter, so the sweep's time
# is mostly the oracle's search on LockedRoom, which no budget shortens.
budget: 5000
hydra:
  sweep:
    # one env name (minigrid) covers every id: the id names the dir
    subdir: ${env.id}/${planner.name}/seed=${seed}
  sweeper:
    params:
      env.id: MiniGrid-DoorKey-8x8-v0,MiniGrid-FourRooms-v0,MiniGrid-LockedRoom-v0,MiniGrid-MultiRoom-N4-S5-v0,MiniGrid-KeyCorridorS3R3-v0,MiniGrid-ObstructedMaze-1Dlh-v0,MiniGrid-BlockedUnlockPickup-v0,MiniGrid-UnlockPickup-v0
      planner: rrt,weighted_rrt,ca_rrt,go_explore,go_explore_ref_montezuma,go_explore_ref_pitfall,go_explore_ref_downscaled,ca_go_explore,frontier,ca_frontier,oracle
