# @package _global_
# A game of the Atari sweep (experiments/figure/atari.yaml, `+atari_game=<name>`): Private Eye,
# one of the hard-exploration games of Bellemare et al. (2016), a city of screens side by side;
# the room cell (room byte 92, x and y bins).
defaults:
  - override /cell@cell: room
env:
  game: PrivateEye
