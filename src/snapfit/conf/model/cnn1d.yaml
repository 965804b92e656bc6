# the common 1D-CNN of the sensor benchmark (paper Table III); layer sizes are ours
name: cnn1d
width: 32
kernel: 5
head: 32
dropout: 0.2
