# Chosen by the comparison protocol (fc1_protocol.yaml, docs/tuning.md) without the cap, matched to
#   adaptive on every axis: point 20 of 64 Sobol points (seed 17); robust J = 0.2971 deg, the worst of
#   3 airframes; per-axis crossovers (roll, yaw, pitch) 283.3, 282.8, 297.9 rad/s.
# Command: rcsim tune campaigns/fc1_protocol.yaml --out results/protocol
# Date: 2026-12-23T15:15:03+00:00; rcsim 0.2.0, git 0153aab771d2.
description: 'adaptive_inverse chosen by the comparison protocol (protocol_uncapped_matched) from fc1_adaptive_inverse.yaml: C1 = 8.249, C2 = 273.5, Gamma_w = 0.05092, Gamma_B = 0.006398'
flight_condition: fc1
duration_s: 10.0
controller:
  law: adaptive_inverse
  C1: 8.248508845313589
  C2: 273.4507195218996
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  Gamma_w: 0.05092066079000778
  Gamma_B: 0.006397996379012451
  Gamma_lambda2: 20.0
  initial_B: {flight_condition: fc1}
