# Figs. 4-5 of the paper: the adaptive law (Eqs. 35, 37) at FC1 with the printed SDU design
# parameters gamma = (1, 100, 0.2). The printed gamma2 = 100 is doubtful (SPEC section 10):
# fc1_adaptive_gamma2_1.yaml runs the alternative reading gamma2 = 1.00.
description: "Figs. 4-5: adaptive law at FC1, printed gamma (1, 100, 0.2)"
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
  gamma: [1.0, 100.0, 0.2]
targets:
  phi_star_deg: 360.0
  alpha_star_deg: 10.0
  lambda_r: 1.5
