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
