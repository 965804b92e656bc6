# 80/10/10 by trial, stratified by part; seed null = the split stored with the dataset
name: random
seed: null
