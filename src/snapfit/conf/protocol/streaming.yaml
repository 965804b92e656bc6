# every window at stride 1; positive iff lag_min_s <= (window end - onset) <= lag_max_s
name: streaming
window: 50
lag_min_s: 0.0
lag_max_s: 0.25     # the onset lies in the window's most recent 250 ms
stride: 1
