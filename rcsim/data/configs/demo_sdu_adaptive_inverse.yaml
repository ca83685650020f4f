# The SDU claim (issue 6), the other half: the same reversed-rudder FC1 under
# certainty-equivalence adaptive inversion (the paper's refs. 16-17), starting from the nominal
# B of FC1. Its estimate B_hat must pass through det B_hat = 0 to reach the truth: the
# deflections diverge (saturate at the 30 deg limit) and the run stops when B_hat is singular.
# Pair: demo_sdu_adaptive.yaml. docs/baselines.md.
description: "Demo: adaptive inversion, FC1 with reversed rudder yaw power"
flight_condition: fc1
coefficient_overrides: {n_dr: 6.51}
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
actuators:
  position_limit_deg: [30.0, 30.0, 30.0]
