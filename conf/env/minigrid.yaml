# Any stock minigrid env: python -m carrt.run env=minigrid env.id=MiniGrid-KeyCorridorS6R3-v0
name: minigrid
id: MiniGrid-DoorKey-8x8-v0
kwargs: {}
# Laplace smoothing growth per iteration for CA-RRT (the paper: 1e-5 on the DualHallway family,
# 1e-3 on CascadingLockDoor).
smoothing_rate: 1.0e-5
