# Knows the map: the expansions that perfect knowledge needs (the union of breadth-first
# shortest paths to every position's first visit). A reference line, not a contender.
defaults:
  - /schema/planner@_here_: oracle  # its keys and their types
  - _self_
_target_: carrt.planners.Oracle
name: oracle
# Bound on the breadth-first search (about 250 bytes a state: 5M is ~1.3 GB). CascadingLockDoor
# needs up to ~1.7M; the -3/-4 variants exceed any practical bound: the oracle stops there with
# an error naming it.
max_states: 5000000
