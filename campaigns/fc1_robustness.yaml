# Robustness campaign (issue 6): the paper's claim of robustness to 100 % parameter uncertainty,
# tested on 100 perturbed FC1 airframes. Every coefficient is scattered by +-30 % (uniform);
# l_dr and n_da flip sign with probability 0.2, keeping the signs of B's leading minors (the
# SDU laws' one assumption). The same draws for every controller.
name: fc1_robustness
description: "FC1, +-30 % scatter of every coefficient, sign flips of l_dr and n_da (minors' signs kept)"
seed: 20261214
draws: 100
controllers:
  adaptive: ../configs/fc1_adaptive_gamma2_1.yaml
  avsc: ../configs/fc1_avsc.yaml
  adaptive_inverse: ../configs/fc1_adaptive_inverse.yaml
  vsc_nominal: ../configs/fc1_vsc_nominal.yaml
fixed:
  duration_s: 10.0
scatter:
  default: {distribution: uniform, relative: 0.3}
sign_flips: {entries: [l_dr, n_da], probability: 0.2, preserve_minor_signs: true}
success: {tracking_tol_deg: 1.0, delta_limit_deg: 30.0}
worst: 5
