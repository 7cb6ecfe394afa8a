# @package _global_
# A game of the Atari sweep (experiments/figure/atari.yaml, `+atari_game=<name>`): Venture, one
# of the hard-exploration games of Bellemare et al. (2016), a hall and the rooms off it; the
# room cell (room byte 90, x and y bins).
defaults:
  - override /cell@cell: room
env:
  game: Venture
