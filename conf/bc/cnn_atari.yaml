# The paper's network (Sec. IV-B) over an Atari game's first-person view: conv + residual block,
# repeated; two fully connected layers of 16; dropout 0.1. Trained by
#   python -m carrt.train demo=montezuma bc=cnn_atari
# The paper gives nothing for frames; our choices, and why:
# - the input: the frame's 56 x 56 window around the player, RGB (carrt.games.atari.view_window;
#   the player found from RAM), so that the view has the paper's 56 x 56 x 3 shape and the
#   network its input layer unchanged; 3 channels, the frame's colours as they are (no grey, no
#   frame stack: the paper's policy reads one view, and Montezuma's ladders, ropes and skull
#   are told apart by colour);
# - 18 outputs (`model.actions`): the ALE's full action space, in ALE's order, as env=atari
#   plays it (full_action_space: true) and the demonstration stores it;
# - 3 x 3 convolutions of stride 2 over the pixels (`kernels`, `strides`), not minigrid's 8 x 8
#   tiles: a frame has no grid of cells, and the window moves with the player pixel by pixel,
#   so a tile would meet a new pattern at almost every step;
# - channels 8 and 16 and the training recipe: minigrid's (conf/bc/cnn.yaml), the demonstration
#   being of the same order (311 steps).
defaults:
  - /schema/bc@_here_: bc_frames  # its keys and their types
  - _self_
name: cnn_atari
model:
  _target_: carrt.bc.PaperCNN
  channels: [8, 16]
  kernels: [3, 3]
  strides: [2, 2]
  hidden: 16
  dropout: 0.1
  actions: 18
epochs: 60
batch_size: 32
lr: 1.0e-3
weight_decay: 0.0
# minigrid's mirror swaps its left and right turns; a frame's mirror would need every action's
# left and right swapped, and Montezuma's rooms are not symmetric: off
mirror: false
seed: 0
