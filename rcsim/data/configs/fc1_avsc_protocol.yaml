# Chosen by the comparison protocol (fc1_protocol.yaml, docs/tuning.md) under the per-axis cap 10.1
#   rad/s: point 4 of 64 Sobol points (seed 17); robust J = 6.515 deg, the worst of 3 airframes;
#   per-axis crossovers (roll, yaw, pitch) 9.251, 3.542, 7.242 rad/s.
# Command: rcsim tune campaigns/fc1_protocol.yaml --out results/protocol
# Date: 2026-12-23T15:15:03+00:00; rcsim 0.2.0, git 0153aab771d2.
description: 'avsc chosen by the comparison protocol (protocol) from fc1_avsc.yaml: C1 = 7.803, C2 = 7.617, gamma[0] = 46.5, gamma[1] = 66.32, gamma[2] = 80.92, K = 0.06158'
flight_condition: fc1
duration_s: 10.0
controller:
  law: avsc
  C1: 7.8027443314355445
  C2: 7.617370750391497
  K: [0.061584970382545796, 0.061584970382545796, 0.061584970382545796]
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  gamma: [46.504258997138386, 66.32233757506407, 80.92046878109554]
  switching: sat
  eps_radps: 0.9
targets: {phi_star_deg: 360.0, alpha_star_deg: 10.0, lambda_r: 1.5}
