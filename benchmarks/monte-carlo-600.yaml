# The Monte Carlo benchmark of `make bench`: the shipped Monte Carlo study's first case alone
# (scenarios/monte-carlo.yaml, "robustness": 100 samples x 6 controllers = 600 runs on the noisy
# ideal state), the study whose command time the benchmark has measured from the start; the
# shipped study adds the same samples on the EKF (1,200 runs).
extends: ../scenarios/monte-carlo.yaml
cases:
  - name: robustness
