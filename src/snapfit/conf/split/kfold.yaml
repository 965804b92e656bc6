# k folds by trial, stratified by part; test = fold `fold`, val = 10% of the rest
name: kfold
k: 5
fold: 0
seed: 0
val_fraction: 0.1
