# Chosen by the comparison protocol (fc1_protocol.yaml, docs/tuning.md) under the per-axis cap 10.1
#   rad/s: point 1 of 64 Sobol points (seed 17); robust J = 21.92 deg, the worst of 3 airframes;
#   per-axis crossovers (roll, yaw, pitch) 5.671, 7.602, 9.315 rad/s.
# Command: rcsim tune campaigns/fc1_protocol.yaml --out results/protocol
# Date: 2026-12-23T15:15:03+00:00; rcsim 0.2.0, git 0153aab771d2.
description: 'adaptive_inverse chosen by the comparison protocol (protocol) from fc1_adaptive_inverse.yaml: C1 = 2.521, C2 = 3.171, Gamma_w = 2.545, Gamma_B = 8.734'
flight_condition: fc1
duration_s: 10.0
controller:
  law: adaptive_inverse
  C1: 2.520687451475421
  C2: 3.1710636654105566
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  Gamma_w: 2.5453638473901927
  Gamma_B: 8.733652407412322
  Gamma_lambda2: 20.0
  initial_B: {flight_condition: fc1}
