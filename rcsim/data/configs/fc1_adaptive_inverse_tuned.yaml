# Tuned by rcsim tune from fc1_adaptive_inverse.yaml (free gains: controller.Gamma_w,
#   controller.Gamma_B) on the nominal airframe of the base config; docs/tuning.md.
# Procedure (campaigns/fc1_tuning.yaml): minimise J = max(phi_err_peak_deg, alpha_err_peak_deg,
#   beta_peak_abs_deg) subject to: the run completed; peak deflection = max(delta_a_peak_abs_deg,
#   delta_r_peak_abs_deg, delta_e_peak_abs_deg) <= 30; tv_delta_deg <= 80. Points within 1 % of the
#   best feasible objective are equally good; among them the smallest stiffness_per_s, then
#   tv_delta_deg (to 3 significant digits) is chosen.
# Chosen: Gamma_w = 0.003162, Gamma_B = 0.0003162: J = 0.8338 deg; peak deflection 14.26 (margin
#   15.74); tv_delta_deg 75.26 (margin 4.739); stiffness_per_s 10.73 1/s.
# Held at the base config's values: C1 4.0, C2 4.0, K0 [1.0, 1.0, 1.0], Gamma1 [20.0, 20.0],
#   Gamma_lambda2 20.0.
# Command: rcsim tune campaigns/fc1_tuning.yaml --out results/tuning
# Date: 2026-12-14T22:41:30+00:00; rcsim 0.1.0, git 1e33320ae78e.
description: 'Baseline, tuned: adaptive inversion at FC1 (B_hat(0) = B of FC1, w_hat(0) = 0) (chosen: Gamma_w = 0.003162, Gamma_B = 0.0003162; rcsim tune, docs/tuning.md)'
flight_condition: fc1
duration_s: 10.0
controller:
  law: adaptive_inverse
  C1: 4.0
  C2: 4.0
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  Gamma_w: 0.0031622776601683794
  Gamma_B: 0.00031622776601683794
  Gamma_lambda2: 20.0
  initial_B: {flight_condition: fc1}
