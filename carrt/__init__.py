"""carrt: RRT-family planners for automated game-state exploration.

Implements "Efficient Exploration via First-Person Behavior Cloning Assisted Rapidly-Exploring
Random Trees" (CA-RRT) with its environments, baselines and experiments.
"""

__version__ = "0.1.0"
