# leave one part out: test = every trial of `part`
name: lopo
part: ???
seed: 0
val_fraction: 0.1
