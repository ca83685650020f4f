# Figs. 4-5 of the paper, alternative reading of the SDU parameters: gamma2 = 1.00 instead of
# the printed 100 (SPEC section 10: the text calls small gamma2 excellent and gamma2 = 100
# large). Otherwise identical to fc1_adaptive.yaml.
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
targets:
  phi_star_deg: 360.0
  alpha_star_deg: 10.0
  lambda_r: 1.5
