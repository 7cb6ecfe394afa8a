# RRT with hand-crafted action weights (Zhan et al. 2018; the paper's "weighted RRT").
# The paper does not publish its weights; these are ours, by domain knowledge:
#   [left, right, forward, pickup, drop, toggle, done]
#   - forward is the only action that moves, so it gets the largest share (0.40);
#   - turning is needed to face doors and corridors: 0.15 each;
#   - toggle opens every door on these maps: 0.15, as likely as a turn;
#   - pickup and drop matter only where there are keys; pickup (0.10) above drop (0.05)
#     because a key is useful carried and a drop mostly undoes a pickup;
#   - done is a no-op in minigrid: 0.
# The same weights are CA-RRT's fallback once its smoothing reaches the cutoff.
_target_: carrt.planners.RRT
name: weighted_rrt
prior:
  _target_: carrt.planners.FixedPrior
  weights: [0.15, 0.15, 0.40, 0.10, 0.05, 0.15, 0.0]
