# DualHallway + 5 distractor doors in the middle double wall: 218 positions.
name: distractors
id: CARRT/DualHallwayDistractors-v0
kwargs: {}
# Laplace smoothing growth per iteration for CA-RRT (the paper: 1e-5 on the DualHallway family,
# 1e-3 on CascadingLockDoor).
smoothing_rate: 1.0e-5
