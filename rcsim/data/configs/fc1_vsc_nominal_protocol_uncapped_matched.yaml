# Chosen by the comparison protocol (fc1_protocol.yaml, docs/tuning.md) without the cap, matched to
#   avsc on every axis: point 19 of 64 Sobol points (seed 17); robust J = 0.36 deg, the worst of 3
#   airframes; per-axis crossovers (roll, yaw, pitch) 2670, 32.48, 1808 rad/s.
# Command: rcsim tune campaigns/fc1_protocol.yaml --out results/protocol
# Date: 2026-12-23T15:15:03+00:00; rcsim 0.2.0, git 0153aab771d2.
description: 'vsc_nominal chosen by the comparison protocol (protocol_uncapped_matched) from fc1_vsc_nominal.yaml: C1 = 6.053, C2 = 1.082, K[0] = 2340, K[1] = 21.94, K[2] = 1555'
flight_condition: fc1
duration_s: 10.0
controller:
  law: vsc_nominal
  C1: 6.052848971234529
  C2: 1.082096258419641
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  K: [2340.099779343644, 21.94455877848082, 1554.7633858222407]
  eps_radps: 0.9
  nominal: {flight_condition: fc1}
  w_scale: 0.0
