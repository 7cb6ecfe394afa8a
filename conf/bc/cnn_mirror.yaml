# The paper's network trained on the demonstration and its mirror image (views flipped
# left-right, left and right swapped): twice the data, and no handedness learned from one run.
defaults:
  - cnn
  - _self_
name: cnn_mirror
mirror: true
