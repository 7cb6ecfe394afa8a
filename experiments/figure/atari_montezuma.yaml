# @package _global_
# The Atari sweep's planners that need Montezuma's demonstration (experiments/figure/atari.yaml
# has the rest): CA-RRT, seeded by rollouts of the policy cloned from it and guided by that
# policy's prior, CA-Go-Explore and CA-Frontier, CA-RRT's two ideas on Go-Explore's archive and
# on Frontier's nodes, and HS-RRT, whose tree starts with the demonstration's states. Only Montezuma
# has a demonstration (demo=montezuma) and a first-person view (the player found from RAM), so
# only Montezuma runs here, at atari.yaml's seeds and budget, so that the report pairs CA-RRT
# with weighted RRT by seed within the same frames ("Real games").
#   python -m carrt.run -m +figure=atari_montezuma
# (`make atari` and `make figures` run it beside atari.yaml, at the Makefile's ATARI_*; README,
# "The Atari experiment", has its cost.)
# HS-RRT replays the demonstration on its instance (conf/planner/hs_rrt.yaml): its runs share
# one instance and differ by their random stream, so its comparison with weighted RRT is
# unpaired.
defaults:
  - _base
  - override /env: atari
  # the hand weights over the 18 actions (HS-RRT's prior, CA-RRT's fallback)
  - override /weights: atari
  - override /demo: montezuma
  - override /bc: cnn_atari

figure: atari_montezuma
budget: 40000
hydra:
  sweep:
    # as atari.yaml's: the game names the dir
    subdir: ${env.game}/${planner.name}/seed=${seed}
  sweeper:
    params:
      +atari_game: montezuma
      seed: range(10)
      planner: ca_rrt,ca_go_explore,ca_frontier,hs_rrt
