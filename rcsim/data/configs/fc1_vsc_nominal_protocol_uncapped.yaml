# Chosen by the comparison protocol (fc1_protocol.yaml, docs/tuning.md) without the cap: point 32 of
#   64 Sobol points (seed 17); robust J = 0.1343 deg, the worst of 3 airframes; per-axis crossovers
#   (roll, yaw, pitch) 1680, 5361, 369.7 rad/s.
# Command: rcsim tune campaigns/fc1_protocol.yaml --out results/protocol
# Date: 2026-12-23T15:15:03+00:00; rcsim 0.2.0, git 0153aab771d2.
description: 'vsc_nominal chosen by the comparison protocol (protocol_uncapped) from fc1_vsc_nominal.yaml: C1 = 19.17, C2 = 3.759, K[0] = 1513, K[1] = 4715, K[2] = 277.1'
flight_condition: fc1
duration_s: 10.0
controller:
  law: vsc_nominal
  C1: 19.16898300875244
  C2: 3.759280750881191
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  K: [1513.0778238744801, 4714.618485525824, 277.13994291454225]
  eps_radps: 0.9
  nominal: {flight_condition: fc1}
  w_scale: 0.0
