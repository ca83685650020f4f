# Fig. 2 of the paper: adaptive variable structure control (Eq. 29) at FC1, 100 % uncertainty
# in w_a and u_s1 (nominal w_a* = 0, u_s1* = 0).
description: "Fig. 2: AVSC at FC1 (gamma 0.5, 0.5, 0.1; sat, eps 0.9)"
flight_condition: fc1
duration_s: 10.0
controller:
  law: avsc
  C1: 10.0
  C2: 20.0
  K: [2.0, 2.0, 2.0]
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  gamma: [0.5, 0.5, 0.1]
  switching: sat
  eps_radps: 0.9
targets:
  phi_star_deg: 360.0
  alpha_star_deg: 10.0
  lambda_r: 1.5
