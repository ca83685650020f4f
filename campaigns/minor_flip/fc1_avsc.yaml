# fc1_avsc.yaml with the designer's minor signs fixed at nominal FC1's (Delta_1 < 0, Delta_2 > 0, Delta_3 < 0):
# the SDU laws' one assumption, held while the campaign's draws flip a minor (docs/realism.md).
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
  minor_signs: [-1, 1, -1]
  switching: sat
  eps_radps: 0.9
targets:
  phi_star_deg: 360.0
  alpha_star_deg: 10.0
  lambda_r: 1.5
