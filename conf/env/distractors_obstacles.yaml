# DualHallway + 5 distractor doors + 5 immovable HeavyBalls: the count varies by instance.
name: distractors_obstacles
id: CARRT/DualHallwayObstacles-v0
kwargs: {}
# Laplace smoothing growth per iteration for CA-RRT (the paper: 1e-5 on the DualHallway family,
# 1e-3 on CascadingLockDoor).
smoothing_rate: 1.0e-5
