# Knows the map: the expansions that perfect knowledge needs (the union of breadth-first
# shortest paths to every position's first visit). A reference line, not a contender.
_target_: carrt.planners.Oracle
name: oracle
