# CA-Go-Explore: CA-RRT's two ideas on Go-Explore, as CA-Frontier puts them on Frontier. The
# cloned policy's rollouts are the archive's first cells (CA-RRT's rollouts: the same K x N of
# pi_BC, counted in env_steps, not iterations; every state they visit offered to the archive as
# an explored state is), and its smoothed probabilities (the hand weights past the smoothing's
# cutoff) draw each new action of an exploration, at the state the simulator stands at. Every
# rule: carrt/planners/go_explore.py.
defaults:
  - /schema/planner@_here_: ca_go_explore  # its keys and their types
  - _self_
_target_: carrt.planners.ca_go_explore
name: ca_go_explore
policy:
  _target_: carrt.bc.load_policy
  _recursive_: false
  demo: ${demo}
  bc: ${bc}
  models_dir: ${models_dir}
smoothing: ${smoothing}
# the prior once the smoothing reaches its cutoff: the hand weights (go_explore's `weights`)
fallback: ${weights.per_action}
# CA-RRT's rollouts (conf/planner/ca_rrt.yaml: what they draw from, K and N)
rollout_prior: cloned
rollouts: 8
rollout_steps: 400
# Go-Explore's own settings: go_explore's (conf/planner/go_explore.yaml, which says why each),
# chosen on instances 3000-3039 of the five paper maps, not tuned again with the cloned prior;
# on Atari (env=atari, with weights=atari: the fallback's 18) go_explore's there, the
# reference's 100 steps repeating the last action with probability 0.95, each new action
# drawn from the cloned prior (`carrt.on_game`: a minigrid config resolves to the values it
# had, and keeps its hash)
explore_steps: ${carrt.on_game:8,100}
repeat_prob: ${carrt.on_game:0.0,0.95}
seen: [0.1, 0.5]
chosen: [1.0, 0.5]
chosen_since_new: [1.0, 0.5]
neighbour_weight: 1.0
low_level_weight: 0.01
door_weight: 30.0
reset_on_update: false
doors: none
