# The paper's network (Sec. IV-B): conv + residual block, repeated; two fully connected layers
# of 16; 7 outputs; dropout 0.1. Trained by `python -m carrt.train demo=... bc=cnn`.
name: cnn
model:
  _target_: carrt.bc.PaperCNN
  channels: [8, 16]
  hidden: 16
  dropout: 0.1
epochs: 60
batch_size: 32
lr: 1.0e-3
weight_decay: 0.0
# augmentation: also train on the mirrored views with left/right swapped
mirror: false
seed: 0
