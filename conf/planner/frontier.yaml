# Frontier (ours): best-first over each state's untried actions, the cheapest route to an unknown
# position first; walls learnt by bumping into them. Knows the game's state and rules, not its
# map nor a demonstration (carrt/planners/frontier.py). Each step is one iteration.
defaults:
  - /schema/planner@_here_: frontier  # its keys and their types
  - _self_
_target_: carrt.planners.Frontier
name: frontier
# the actions the rules call no-ops (pickup or toggle with nothing to act on, drop with empty
# hands, done): never tried when coverage is all a run measures, since they change nothing, but
# a bug may live in one (bug=crash: a pickup that crashes the game). auto: tried once per pose
# (position and heading) when the run hunts planted bugs, never otherwise; never; probe: always
noops: auto
# On a game beyond minigrid (env=atari: carrt/planners/game_frontier.py) a pair holds its action,
# the joystick held one way, until the cell changes, the state is terminal, or this many steps
# pass: 32 steps of 4 frames outlast Venture's opening, whose player ignores the joystick for 16
# actions, and a whole on-off cycle of Montezuma's laser barriers, which a held NOOP waits out.
# Minigrid's actions move a whole cell at once: null there, and left out of a minigrid config's
# hash (`carrt.on_game`: minigrid's, then a game's).
hold: ${carrt.on_game:null,32}
