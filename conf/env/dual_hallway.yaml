# The paper's DualHallway (Sec. IV-A): 8 x 50, 213 reachable positions on every instance.
name: dual_hallway
id: CARRT/DualHallway-v0
kwargs: {}
# Laplace smoothing growth per iteration for CA-RRT (the paper: 1e-5 on the DualHallway family,
# 1e-3 on CascadingLockDoor).
smoothing_rate: 1.0e-5
