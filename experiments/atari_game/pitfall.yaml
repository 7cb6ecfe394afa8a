# @package _global_
# A game for the Atari sweep (experiments/figure/atari.yaml, `+atari_game=<name>`; not in its
# list): Pitfall!, with Go-Explore's domain-agnostic cell (carrt knows no room byte of it, so
# its runs count cells only).
defaults:
  - override /cell@cell: downscaled
env:
  game: Pitfall
