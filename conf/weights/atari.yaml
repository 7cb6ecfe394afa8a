# Hand-crafted weights over the ALE's 18 actions (full action space, ALE's order:
#   NOOP FIRE UP RIGHT LEFT DOWN UPRIGHT UPLEFT DOWNRIGHT DOWNLEFT
#   UPFIRE RIGHTFIRE LEFTFIRE DOWNFIRE UPRIGHTFIRE UPLEFTFIRE DOWNRIGHTFIRE DOWNLEFTFIRE)
# for weighted RRT on a platformer, Montezuma's Revenge first (env=atari selects them). By domain
# knowledge of the game, and by what each action does from Montezuma's start (six steps of each,
# the player's RAM position; tests/test_games.py checks the equalities named below):
#   - walking is most of the travel: RIGHT and LEFT get the largest shares (0.17 each);
#   - UP and DOWN climb the ladders and ropes between floors (0.10 each);
#   - jumps cross gaps and the skull: sideways (RIGHTFIRE, LEFTFIRE) 0.08 each, in place
#     (FIRE) 0.06;
#   - NOOP waits (the lasers' and the skull's timing): 0.04;
#   - the rest repeat an action above (from the start each diagonal moved as its horizontal
#     part, UPFIRE as FIRE, DOWNFIRE as DOWN, the diagonal jumps as the sideways ones; a ladder's
#     top or bottom may tell them apart): a small share each, so that none is ruled out: 0.03
#     for the four diagonals, 0.02 for UPFIRE and DOWNFIRE, 0.01 for the four diagonal jumps.
# They sum to 1.
defaults:
  - /schema/weights@_here_: weights  # its keys and their types
  - _self_
name: atari
per_action: [0.04, 0.06, 0.10, 0.17, 0.17, 0.10, 0.03, 0.03, 0.03, 0.03,
             0.02, 0.08, 0.08, 0.02, 0.01, 0.01, 0.01, 0.01]
