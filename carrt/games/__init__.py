"""Games behind one contract (`carrt.games.contract`): minigrid (`carrt.games.minigrid`, the
Simulator) and Atari through the Arcade Learning Environment (`carrt.games.atari`, imported on
demand: it loads ale-py)."""
