# Issue 17, item 6: the SDU laws' one structural assumption. Every draw scatters FC1's
# coefficients by +-30 % (as fc1_robustness.yaml) and reverses mbar_de, which flips the sign of
# Delta_3 only (d*_3 = mbar_de changes sign).
# The SDU laws keep the designer's signs (nominal FC1's, campaigns/minor_flip/); the baselines
# keep their nominal models (B* = B of FC1; B_hat(0) = B of FC1). docs/realism.md says what each
# law does. The runs stop once they have failed the success criterion (region stop bounds at twice
# its limits, checked every 0.1 s: rcsim.experiments.frontier.stopped): the verdicts are unchanged.
name: fc1_flip_mbar_de
description: "FC1, +-30 % scatter, mbar_de reversed in every draw (a leading minor of B changes sign)"
seed: 20261217
draws: 10
controllers:
  avsc: minor_flip/fc1_avsc.yaml
  adaptive: minor_flip/fc1_adaptive_gamma2_1.yaml
  vsc_nominal_tuned: ../configs/fc1_vsc_nominal_tuned.yaml
  adaptive_inverse_matched: ../configs/fc1_adaptive_inverse_matched.yaml
fixed:
  duration_s: 10.0
  region.deflection_max_deg: 60.0
  region.tracking_max_deg: 2.0
  solver.chunk_s: 0.1
scatter:
  default: {distribution: uniform, relative: 0.3}
sign_flips: {entries: [mbar_de], probability: 1.0, preserve_minor_signs: false}
success: {tracking_tol_deg: 1.0, delta_limit_deg: 30.0}
worst: 3
