# SnapNet ablation (paper Table V): no_cnn
name: snapnet_no_cnn
d_c: 32       # conv channels (1 -> 32)
kernel: 3     # conv kernel k
d_h: 32       # GRU width
d_att: 32     # attention projection width
head: 64      # head 32 -> 64 -> 1
dropout: 0.2
