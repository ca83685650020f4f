# Baseline: certainty-equivalence adaptive feedback linearisation (the paper's refs. 16-17):
# estimate w, B and lambda, invert B_hat. B_hat(0) = FC1's B; w_hat(0) = 0. docs/baselines.md.
# UNTUNED: its gains are the paper's adaptive-law gains (Gamma_w 2, Gamma_B 1), not tuned for it.
# The tuned law is fc1_adaptive_inverse_tuned.yaml, and fc1_adaptive_inverse_matched.yaml at the
# adaptive law's z2-loop bandwidth (rcsim tune, docs/tuning.md).
description: "Baseline, untuned (the adaptive law's gains): adaptive inversion at FC1 (B_hat(0) = B of FC1, w_hat(0) = 0)"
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
