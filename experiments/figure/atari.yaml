# @package _global_
# Real games (issue #27): every planner that runs on Atari, on three games through the Arcade
# Learning Environment (env=atari), 10 seeds each, at a budget of 40,000 iterations: 160,000
# frames, an iteration being one action of 4 frames (env.frameskip).
#   python -m carrt.run -m +figure=atari
# (`make atari` runs it alone with its analysis, `make figures` with every other experiment;
# `SCALE=smoke`: 4 seeds at 1,000 iterations, the Makefile's ATARI_*_smoke; resumable: a
# complete run dir is not run again, the output dirs are _base.yaml's.)
#
# The games (+atari_game=<name>: experiments/atari_game/, each naming its game and its cell):
# Montezuma's Revenge, with Go-Explore's domain-knowledge cell; Venture and Private Eye, with
# the room cell. The two beside Montezuma are the ones whose room byte carrt knows, so that
# rooms and cells are measured on all three alike; both are hard-exploration games of
# Bellemare et al. (2016), as Pitfall and Freeway are, but carrt knows no room of Pitfall, and
# Freeway is one screen (experiments/atari_game/ has both, to swap in).
#
# The size: at most 60 minutes of 2 cores for the planners the issue names on Atari (rrt,
# weighted_rrt, ca_rrt, go_explore, ca_go_explore, frontier, ca_frontier on every game, HS-RRT on
# Montezuma): 22 (game, planner) pairs. `python -m carrt.bench --only atari_sweep` prints the
# CPU time per iteration of each pair listed here and in atari_montezuma.yaml, and the whole
# sweep's at those costs; README, "The Atari experiment", has what it measured, the arithmetic
# and SCALE=smoke's time. 10 seeds rather than fewer at a larger budget, so that the 5th and
# 95th percentiles and the paired CIs rest on 10 runs.
#
# Adding a planner once it runs on Atari: its name on the planner line below. A planner that
# runs on some of the games only gets a file of its own, named in the Makefile's ATARI:
# experiments/figure/atari_montezuma.yaml runs CA-RRT and HS-RRT, which need Montezuma's
# demonstration.
defaults:
  - _base
  - override /env: atari
  # the hand weights over the 18 actions (weighted RRT's, and CA-RRT's fallback)
  - override /weights: atari

figure: atari
budget: 40000
hydra:
  sweep:
    # env.name is atari for every game: the game names the dir
    subdir: ${env.game}/${planner.name}/seed=${seed}
  sweeper:
    params:
      +atari_game: montezuma,venture,private_eye
      seed: range(10)
      planner: rrt,weighted_rrt,go_explore,go_explore_ref_montezuma,frontier
