# @package _global_
# A game for the Atari sweep (experiments/figure/atari.yaml, `+atari_game=<name>`; not in its
# list): Freeway, one screen the chicken crosses, with Go-Explore's domain-agnostic cell (no
# rooms: its runs count cells only).
defaults:
  - override /cell@cell: downscaled
env:
  game: Freeway
