# CA-Frontier: CA-RRT's two ideas on the Frontier search. The cloned policy's rollouts are its
# first nodes (CA-RRT's rollouts: the same K x N of pi_BC, counted in env_steps, not
# iterations), and its smoothed probabilities (the hand weights past the smoothing's cutoff)
# order the untried actions within each class (exponential-race keys: each pair first in
# proportion to its probability).
defaults:
  - /schema/planner@_here_: ca_frontier  # its keys and their types
  - _self_
_target_: carrt.planners.ca_frontier
name: ca_frontier
policy:
  _target_: carrt.bc.load_policy
  _recursive_: false
  demo: ${demo}
  bc: ${bc}
  models_dir: ${models_dir}
smoothing: ${smoothing}
fallback: ${weights.per_action}
# CA-RRT's rollouts (conf/planner/ca_rrt.yaml: what they draw from, K and N)
rollout_prior: cloned
rollouts: 8
rollout_steps: 400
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
