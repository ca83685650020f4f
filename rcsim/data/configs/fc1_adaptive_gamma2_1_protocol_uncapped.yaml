# Chosen by the comparison protocol (fc1_protocol.yaml, docs/tuning.md) without the cap: point 0 of 64
#   Sobol points (seed 17); robust J = 0.1281 deg, the worst of 3 airframes; per-axis crossovers
#   (roll, yaw, pitch) 2047, 796.8, 39.8 rad/s.
# Command: rcsim tune campaigns/fc1_protocol.yaml --out results/protocol
# Date: 2026-12-23T15:15:03+00:00; rcsim 0.2.0, git 0153aab771d2.
description: 'adaptive chosen by the comparison protocol (protocol_uncapped) from fc1_adaptive_gamma2_1.yaml: C1 = 17.04, C2 = 20.19, gamma[0] = 0.4508, gamma[1] = 0.162, gamma[2] = 17.47, Gamma_a = 0.003109, Gamma_s = 2.455'
flight_condition: fc1
duration_s: 10.0
controller:
  law: adaptive
  C1: 17.03624634775534
  C2: 20.185314498256975
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  Gamma_a: 0.0031086613125898286
  Gamma_s: 2.45498516822221
  gamma: [0.4507604382575993, 0.162039317038992, 17.46809775265392]
targets: {phi_star_deg: 360.0, alpha_star_deg: 10.0, lambda_r: 1.5}
