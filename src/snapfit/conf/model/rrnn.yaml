# R-RNN baseline (Cui et al. 2023), reconstructed: residual stacked GRUs over all channels
name: rrnn
width: 64
layers: 3
head: 64
dropout: 0.2
