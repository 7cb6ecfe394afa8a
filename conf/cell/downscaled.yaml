# Go-Explore's domain-agnostic cell, for any game: the frame in grey, downscaled to 11 x 8 by
# area averaging, in 8 intensity levels (robustified/goexplore_py/main.py's defaults
# --resize_x 11 --resize_y 8 --max_pix_value 8; carrt/games/cells.py).
#   python -m carrt.run env=atari env.game=Pitfall cell=downscaled planner=rrt budget=2000
defaults:
  - /schema/cell@_here_: cell  # its keys and their types
  - _self_
name: downscaled
kind: downscaled
width: 11
height: 8
levels: 8
# (unused by this kind: the position cells')
x_bin: 8
y_bin: 16
