dataroot: data/synth
splits: data/synth/splits.json
out: runs/synth
image_size: [32, 64]
range_size: [8, 96]
epochs: 2
lr: 3.0e-4
seed: 1
threads: 1
variant: lcpr
circular_padding: false
validate: true
