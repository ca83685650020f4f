# Baseline: certainty-equivalence adaptive feedback linearisation (the paper's refs. 16-17):
# estimate w, B and lambda, invert B_hat. B_hat(0) = FC1's B; w_hat(0) = 0. docs/baselines.md.
description: "Baseline: adaptive inversion at FC1 (B_hat(0) = B of FC1, w_hat(0) = 0)"
flight_condition: fc1
duration_s: 10.0
controller:
  law: adaptive_inverse
  C1: 4.0
  C2: 4.0
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  Gamma_w: 2.0
  Gamma_B: 1.0
  Gamma_lambda2: 20.0
  initial_B: {flight_condition: fc1}
