# Tuned by rcsim tune from fc1_avsc.yaml (free gains: controller.K) on the nominal airframe of the
#   base config; docs/tuning.md.
# Procedure (campaigns/fc1_tuning.yaml): minimise J = max(phi_err_peak_deg, alpha_err_peak_deg,
#   beta_peak_abs_deg) subject to: the run completed; peak deflection = max(delta_a_peak_abs_deg,
#   delta_r_peak_abs_deg, delta_e_peak_abs_deg) <= 30; tv_delta_deg <= 80. Points within 1 % of the
#   best feasible objective are equally good; among them the smallest stiffness_per_s, then
#   tv_delta_deg (to 3 significant digits) is chosen.
# Chosen: K = 0.01: J = 0.2121 deg; peak deflection 13.13 (margin 16.87); tv_delta_deg 40.89 (margin
#   39.11); stiffness_per_s 6039 1/s.
# Held at the base config's values: C1 10.0, C2 20.0, K0 [1.0, 1.0, 1.0], Gamma1 [20.0, 20.0], gamma
#   [0.5, 0.5, 0.1], eps_radps 0.9, switching sat.
# Command: rcsim tune campaigns/fc1_tuning.yaml --out results/tuning
# Date: 2026-12-14T22:41:30+00:00; rcsim 0.1.0, git 1e33320ae78e.
description: 'AVSC (Eq. 29) at FC1, the Fig. 2 design with its switching gain tuned (chosen: K = 0.01; rcsim tune, docs/tuning.md)'
flight_condition: fc1
duration_s: 10.0
controller:
  law: avsc
  C1: 10.0
  C2: 20.0
  K: [0.01, 0.01, 0.01]
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  gamma: [0.5, 0.5, 0.1]
  switching: sat
  eps_radps: 0.9
targets: {phi_star_deg: 360.0, alpha_star_deg: 10.0, lambda_r: 1.5}
