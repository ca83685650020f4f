# Tuned by rcsim tune from fc1_adaptive_gamma2_1.yaml (free gains: controller.Gamma_a,
#   controller.Gamma_s) on the nominal airframe of the base config; docs/tuning.md.
# Procedure (campaigns/fc1_tuning.yaml): minimise J = max(phi_err_peak_deg, alpha_err_peak_deg,
#   beta_peak_abs_deg) subject to: the run completed; peak deflection = max(delta_a_peak_abs_deg,
#   delta_r_peak_abs_deg, delta_e_peak_abs_deg) <= 30; tv_delta_deg <= 80. Points within 1 % of the
#   best feasible objective are equally good; among them the smallest stiffness_per_s, then
#   tv_delta_deg (to 3 significant digits) is chosen.
# Chosen: Gamma_a = 0.3162, Gamma_s = 100: J = 0.4917 deg; peak deflection 13.16 (margin 16.84);
#   tv_delta_deg 40.38 (margin 39.62); stiffness_per_s 581 1/s.
# Held at the base config's values: C1 4.0, C2 4.0, K0 [1.0, 1.0, 1.0], Gamma1 [20.0, 20.0], gamma
#   [1.0, 1.0, 0.2].
# Command: rcsim tune campaigns/fc1_tuning.yaml --out results/tuning
# Date: 2026-12-14T22:41:30+00:00; rcsim 0.1.0, git 1e33320ae78e.
description: 'Adaptive law (Eqs. 35, 37) at FC1, gamma (1, 1.00, 0.2), adaptation gains tuned (chosen: Gamma_a = 0.3162, Gamma_s = 100; rcsim tune, docs/tuning.md)'
flight_condition: fc1
duration_s: 10.0
controller:
  law: adaptive
  C1: 4.0
  C2: 4.0
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  Gamma_a: 0.31622776601683794
  Gamma_s: 100.0
  gamma: [1.0, 1.0, 0.2]
targets: {phi_star_deg: 360.0, alpha_star_deg: 10.0, lambda_r: 1.5}
