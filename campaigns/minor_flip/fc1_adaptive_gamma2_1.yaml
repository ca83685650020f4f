# fc1_adaptive_gamma2_1.yaml with the designer's minor signs fixed at nominal FC1's (Delta_1 < 0, Delta_2 > 0, Delta_3 < 0):
# the SDU laws' one assumption, held while the campaign's draws flip a minor (docs/realism.md).
description: "Figs. 4-5: adaptive law at FC1, alternative reading gamma (1, 1.00, 0.2)"
flight_condition: fc1
duration_s: 10.0
controller:
  law: adaptive
  C1: 4.0
  C2: 4.0
  K0: [1.0, 1.0, 1.0]   # not restated for the adaptive runs; as Fig. 2
  Gamma1: [20.0, 20.0]
  Gamma_a: 2.0
  Gamma_s: 1.0
  gamma: [1.0, 1.0, 0.2]   # alternative reading of the printed gamma2 = 100
  minor_signs: [-1, 1, -1]
targets:
  phi_star_deg: 360.0
  alpha_star_deg: 10.0
  lambda_r: 1.5
