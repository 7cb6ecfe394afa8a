# The paper's schedule (Sec. IV-B): p'(a) = (p(a) + alpha) / (1 + 7 alpha),
# alpha = alpha0 + rate * iteration; at alpha >= cutoff the hand weights take over.
# The rate is the env's (1e-5 on the DualHallway family, 1e-3 on CascadingLockDoor).
defaults:
  - /schema/smoothing@_here_: laplace  # its keys and their types
  - _self_
_target_: carrt.planners.LaplaceSmoothing
alpha0: 0.1
rate: ${env.smoothing_rate}
cutoff: 0.5
