# SidewaysDualHallway: DualHallway rotated 90 degrees and one cell narrower (50 x 7), 201.
name: sideways
id: CARRT/SidewaysDualHallway-v0
kwargs: {}
# Laplace smoothing growth per iteration for CA-RRT (the paper: 1e-5 on the DualHallway family,
# 1e-3 on CascadingLockDoor).
smoothing_rate: 1.0e-5
