# @package env
# An Atari 2600 game through the Arcade Learning Environment (carrt/games/atari.py), Montezuma's
# Revenge by default:
#   python -m carrt.run env=atari planner=weighted_rrt weights=atari budget=2000
# (weighted RRT's hand weights over the 18 actions: weights=atari, conf/weights/atari.yaml)
#   python -m carrt.run env=atari env.game=Venture cell=room planner=rrt budget=2000
#   python -m carrt.run env=atari env.id=ALE/Breakout-v5 cell=downscaled planner=rrt budget=2000
# Here, not in conf/env/, because conf/env/ holds the paper's minigrid maps, which the golden
# records and the env-rules tests sweep one by one; carrt's Hydra search path holds this dir too
# (conf/config.yaml, hydra.searchpath).
defaults:
  # what the game's coverage counts (conf/cell/): Go-Explore's Montezuma cell by default; room
  # (Venture, PrivateEye) or downscaled (any game)
  - /cell@_global_.cell: montezuma
  - override /schema/env@_here_: atari  # its keys and their types
  - _self_
name: atari
# one of the games carrt knows the RAM of: MontezumaRevenge, Pitfall, Venture, PrivateEye,
# Freeway; or any ALE game by its id (env.id=ALE/<Game>-v5), whose cell is then downscaled
game: MontezumaRevenge
id: ALE/${env.game}-v5
kwargs: {}
# one action lasts 4 frames, as ALE/<Game>-v5's; an iteration is one action
frameskip: 4
# sticky actions off: every planner here restores states, and the ALE state does not hold the
# last action that sticky actions repeat (a non-zero value is refused)
repeat_action_probability: 0.0
# all 18 joystick actions, whatever the game uses (a weights file names each)
full_action_space: true
# ALE/<Game>-v5's episode limit (30 minutes of play)
max_frames_per_episode: 108000
# ends: a state that lost a life is not expanded (Go-Explore ends an attempt at a death,
# robustified/goexplore_py/montezuma_env.py's step); continues: it is
life_loss: ends
