# train/val on one robot, test on the other (FR3-like -> Heal-like)
name: cross_robot
train_robot: fr3
test_robot: heal
seed: 0
val_fraction: 0.1
