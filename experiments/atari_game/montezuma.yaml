# @package _global_
# A game of the Atari sweep (experiments/figure/atari.yaml, `+atari_game=<name>`): Montezuma's
# Revenge, Go-Explore's benchmark of hard exploration, with Go-Explore's domain-knowledge cell
# (level, room, keys, x and y bins, from RAM).
defaults:
  - override /cell@cell: montezuma
env:
  game: MontezumaRevenge
