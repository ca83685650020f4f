# Figs. 6-7 of the paper: the FC1 adaptive law (gains unchanged) flown at FC2 (approximate
# data derived from FC1; compare qualitatively), printed gamma = (1, 100, 0.2);
# fc2_adaptive_gamma2_1.yaml runs the alternative reading gamma2 = 1.00.
description: "Figs. 6-7: adaptive law at FC2 (approximate data), printed gamma (1, 100, 0.2)"
flight_condition: fc2
duration_s: 10.0
controller:
  law: adaptive
  C1: 4.0
  C2: 4.0
  K0: [1.0, 1.0, 1.0]   # not restated for the adaptive runs; as Fig. 2
  Gamma1: [20.0, 20.0]
  Gamma_a: 2.0
  Gamma_s: 1.0
  gamma: [1.0, 100.0, 0.2]
targets:
  phi_star_deg: 360.0
  alpha_star_deg: 10.0
  lambda_r: 1.5
