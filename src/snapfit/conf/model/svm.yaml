# SVM baseline (Doltsinis et al. 2019), reconstructed: window features + RBF SVC
name: svm
C: 1.0
gamma: scale
max_train: 6000   # SVC is quadratic in N: a seeded sample in the classes' proportions
