# Knows the map: the expansions that perfect knowledge needs (the union of breadth-first
# shortest paths to every position's first visit). A reference line, not a contender.
_target_: carrt.planners.Oracle
name: oracle
# Bound on the breadth-first search (about 300 bytes a state). CascadingLockDoor-3/-4 exceed any
# practical bound: the oracle stops there with an error.
max_states: 2000000
