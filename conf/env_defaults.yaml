# @package env
# What every env has, and its defaults: conf/config.yaml loads this before the env chosen
# (conf/env/<name>.yaml), whose own values win. Outside conf/env/, so it is no env of its own.
defaults:
  - /schema/env@_here_: env  # its keys and their types
  - _self_
name: ???
id: ???
kwargs: {}
# Laplace smoothing growth per iteration for CA-RRT (smoothing=laplace): the paper's 1e-5 on
# the DualHallway family; conf/env/cascading_lock_door.yaml sets its 1e-3.
smoothing_rate: 1.0e-5
