# Issue 13: one tuning procedure for every law, so that the robustness campaign compares tuned
# controllers (docs/tuning.md). On the nominal FC1 airframe, 10 s of the paper's maneuver, each
# law's free gains are swept through the sweep engine and one rule picks them:
#   rcsim tune campaigns/fc1_tuning.yaml --out results/tuning
# writes configs/<base>_tuned.yaml (and <base>_matched.yaml), the report and the landscapes.
# The structural design (C1, C2, K0, Gamma1, the SDU gamma, the boundary layer eps) stays at each
# base config's (the paper's) values; only the gains the laws' docs call free are swept.
name: fc1_tuning
description: "Every law's free gains on nominal FC1 by one procedure (issue 13)"
fixed:
  duration_s: 10.0
# The campaign's own success measure: peak |phi - phi_ref|, peak |alpha - alpha_ref|, peak |beta|.
objective: {name: J, worst_of: [phi_err_peak_deg, alpha_err_peak_deg, beta_peak_abs_deg]}
constraints:
  - name: peak deflection
    worst_of: [delta_a_peak_abs_deg, delta_r_peak_abs_deg, delta_e_peak_abs_deg]
    max: 30.0
    why: "the campaign's deflection limit"
  - worst_of: [tv_delta_deg]
    max: 80.0
    why: "twice the 41 deg of surface travel the maneuver needs (backstepping with the true parameters):
      more means the surfaces reverse, i.e. oscillate or chatter"
# Within 1 % of the best objective the points are equally good; then the gentlest: the lowest
# z2-loop bandwidth (stiffness_per_s), then the least surface travel (each to 3 significant digits).
near_optimal: 0.01
prefer: [stiffness_per_s, tv_delta_deg]
laws:
  avsc:                       # Eq. 29: the switching gain K (= k [1, 1, 1])
    base: ../configs/fc1_avsc.yaml
    free: {controller.K: 0.01:1000:log:11}
    description: "AVSC (Eq. 29) at FC1, the Fig. 2 design with its switching gain tuned"
  adaptive:                   # Eqs. 35, 37 (gamma2 = 1.00 reading): the adaptation gains
    base: ../configs/fc1_adaptive_gamma2_1.yaml
    free:
      controller.Gamma_a: 0.001:100:log:11
      controller.Gamma_s: 0.01:100:log:5
    description: "Adaptive law (Eqs. 35, 37) at FC1, gamma (1, 1.00, 0.2), adaptation gains tuned"
  vsc_nominal:                # the switching gain K (= k [1, 1, 1]); inside the boundary layer it adds
    base: ../configs/fc1_vsc_nominal.yaml   # K / eps to C2, so it also sets the z2-loop bandwidth
    free: {controller.K: 0.1:100000:log:25}
    description: "Baseline, tuned: nominal VSC at FC1 (B* = B of FC1, w* = 0)"
    match: {reference: avsc, factor: 1.5}
  adaptive_inverse:           # the adaptation gains of w_hat and B_hat (Gamma_lambda2 held at 20)
    base: ../configs/fc1_adaptive_inverse.yaml
    free:
      controller.Gamma_w: 1.0e-6:10:log:15
      controller.Gamma_B: 1.0e-5:10:log:13
    description: "Baseline, tuned: adaptive inversion at FC1 (B_hat(0) = B of FC1, w_hat(0) = 0)"
    # Its adaptation gains do not move the z2 loop's bandwidth at t = 0 (C2 sets it), so the
    # matched choice also sweeps C2.
    match:
      reference: adaptive
      factor: 1.5
      vary: {controller.C2: 4:1024:log:9}
