# Room-aware cell for a game with a room byte (Venture: RAM 90, Private Eye: 92; AtariARI's
# annotations): (room, x // 8, y // 16), the Montezuma cell's grid without its level and keys.
# A game without a room byte carrt knows (Pitfall, Freeway) refuses it.
#   python -m carrt.run env=atari env.game=Venture cell=room planner=rrt budget=2000
defaults:
  - /schema/cell@_here_: cell  # its keys and their types
  - _self_
name: room
kind: room
x_bin: 8
y_bin: 16
# (unused by this kind: the downscaled cell's)
width: 11
height: 8
levels: 8
