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
# Montezuma): 22 (game, planner) pairs. `python -m carrt.bench --only atari_sweep` runs 20,000
# iterations of each pair listed below and prints the CPU time per iteration (here, while other
# sweeps held the 2 cores, load average about 18): ALE's own 4 frames 0.436 ms; the RRTs
# 0.577-0.927 ms, 0.696 on average. At that cost a pair is 10 seeds x 40,000 iterations x 0.696 ms
# = 278 CPU s, 2.3 minutes on 2 cores: the 6 pairs of the two RRTs 13.9 minutes (that measure
# predates Go-Explore on Atari, whose 6 pairs join them below: at the RRTs' cost, 28 minutes for
# the 12), the 22 pairs 51 minutes, the rest of the hour for planners that cost more per iteration (CA-RRT asks
# its network). 10 seeds rather than fewer at a larger budget, so that the 5th and 95th
# percentiles and the paired CIs rest on 10 runs. SCALE=smoke's 48 runs of 1,000 iterations:
# README, "Real games", has their time.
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
      planner: rrt,weighted_rrt,go_explore,go_explore_ref_montezuma
