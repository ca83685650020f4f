# Chosen by the comparison protocol (fc1_protocol.yaml, docs/tuning.md) under the per-axis cap 10.1
#   rad/s: point 57 of 64 Sobol points (seed 17); robust J = 45.2 deg, the worst of 3 airframes;
#   per-axis crossovers (roll, yaw, pitch) 1.432, 4.398, 0.1079 rad/s.
# Command: rcsim tune campaigns/fc1_protocol.yaml --out results/protocol
# Date: 2026-12-23T15:15:03+00:00; rcsim 0.2.0, git 0153aab771d2.
description: 'adaptive chosen by the comparison protocol (protocol) from fc1_adaptive_gamma2_1.yaml: C1 = 1.483, C2 = 2.824, gamma[0] = 61.75, gamma[1] = 6.657, gamma[2] = 58.29, Gamma_a = 13.46, Gamma_s = 0.8716'
flight_condition: fc1
duration_s: 10.0
controller:
  law: adaptive
  C1: 1.4826208593784462
  C2: 2.823595607160023
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  Gamma_a: 13.457096594991723
  Gamma_s: 0.8716261666423355
  gamma: [61.745321704332376, 6.657377723090742, 58.289075832339584]
targets: {phi_star_deg: 360.0, alpha_star_deg: 10.0, lambda_r: 1.5}
