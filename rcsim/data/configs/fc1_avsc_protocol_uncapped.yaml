# Chosen by the comparison protocol (fc1_protocol.yaml, docs/tuning.md) without the cap: point 56 of
#   64 Sobol points (seed 17); robust J = 0.1763 deg, the worst of 3 airframes; per-axis crossovers
#   (roll, yaw, pitch) 3260, 27.69, 2769 rad/s.
# Command: rcsim tune campaigns/fc1_protocol.yaml --out results/protocol
# Date: 2026-12-23T15:15:03+00:00; rcsim 0.2.0, git 0153aab771d2.
description: 'avsc chosen by the comparison protocol (protocol_uncapped) from fc1_avsc.yaml: C1 = 12.61, C2 = 9.979, gamma[0] = 0.1425, gamma[1] = 2.593, gamma[2] = 0.1122, K = 0.1379'
flight_condition: fc1
duration_s: 10.0
controller:
  law: avsc
  C1: 12.609963825210935
  C2: 9.978881725684454
  K: [0.1378945145910161, 0.1378945145910161, 0.1378945145910161]
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  gamma: [0.14245076852603267, 2.592683633968419, 0.11222517313661191]
  switching: sat
  eps_radps: 0.9
targets: {phi_star_deg: 360.0, alpha_star_deg: 10.0, lambda_r: 1.5}
