# Chosen by the comparison protocol (fc1_protocol.yaml, docs/tuning.md) without the cap: point 0 of 64
#   Sobol points (seed 17); robust J = 0.1329 deg, the worst of 3 airframes; per-axis crossovers
#   (roll, yaw, pitch) 139.8, 139.4, 152.4 rad/s.
# Command: rcsim tune campaigns/fc1_protocol.yaml --out results/protocol
# Date: 2026-12-23T15:15:03+00:00; rcsim 0.2.0, git 0153aab771d2.
description: 'adaptive_inverse chosen by the comparison protocol (protocol_uncapped) from fc1_adaptive_inverse.yaml: C1 = 17.04, C2 = 120.6, Gamma_w = 3.356e-05, Gamma_B = 2.626e-05'
flight_condition: fc1
duration_s: 10.0
controller:
  law: adaptive_inverse
  C1: 17.03624634775534
  C2: 120.58536874219088
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  Gamma_w: 3.356398480101302e-05
  Gamma_B: 2.625674026646296e-05
  Gamma_lambda2: 20.0
  initial_B: {flight_condition: fc1}
