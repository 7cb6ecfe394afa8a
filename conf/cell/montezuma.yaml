# Go-Explore's domain-knowledge cell for Montezuma's Revenge: (level, room, keys, x // 8,
# y // 16), read from RAM (carrt/games/cells.py cites the addresses and the bins: Go-Explore's
# 16 x 16 grid on a frame whose x is doubled, robustified/goexplore_py/main.py).
#   python -m carrt.run env=atari cell=montezuma planner=weighted_rrt budget=2000
defaults:
  - /schema/cell@_here_: cell  # its keys and their types
  - _self_
name: montezuma
kind: montezuma
x_bin: 8
y_bin: 16
# (unused by this kind: the downscaled cell's)
width: 11
height: 8
levels: 8
