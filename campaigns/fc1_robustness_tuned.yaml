# Issue 13: the robustness campaign of fc1_robustness.yaml (same seed, draws, scatter, sign flips
# and success criterion, so the untuned rows reproduce it) with every law also in its tuned form:
# the gains rcsim tune chose on the nominal airframe by one procedure (campaigns/fc1_tuning.yaml,
# docs/tuning.md), and the two baselines at the SDU laws' z2-loop bandwidth where that differs;
# and (issue 17) the points the comparison protocol chose (campaigns/fc1_protocol.yaml: under the
# per-axis cap, without it, and the uncapped matched pairs), here on all 100 draws.
#   rcsim tune campaigns/fc1_tuning.yaml --out results/tuning     # writes the *_tuned configs
#   rcsim tune campaigns/fc1_protocol.yaml --out results/protocol # writes the *_protocol* configs
#   rcsim campaign campaigns/fc1_robustness_tuned.yaml
name: fc1_robustness_tuned
description: "FC1, +-30 % scatter of every coefficient, sign flips of l_dr and n_da (minors' signs kept); untuned, grid-tuned and protocol-chosen laws"
seed: 20261214
draws: 100
controllers:
  adaptive_paper: ../configs/fc1_adaptive_gamma2_1.yaml
  adaptive_tuned: ../configs/fc1_adaptive_gamma2_1_tuned.yaml
  avsc_paper: ../configs/fc1_avsc.yaml
  avsc_tuned: ../configs/fc1_avsc_tuned.yaml
  adaptive_inverse_untuned: ../configs/fc1_adaptive_inverse.yaml
  adaptive_inverse_tuned: ../configs/fc1_adaptive_inverse_tuned.yaml
  adaptive_inverse_matched: ../configs/fc1_adaptive_inverse_matched.yaml
  vsc_nominal_untuned: ../configs/fc1_vsc_nominal.yaml
  vsc_nominal_tuned: ../configs/fc1_vsc_nominal_tuned.yaml   # also its match to avsc's bandwidth
  avsc_protocol: ../configs/fc1_avsc_protocol.yaml                          # under the cap
  avsc_protocol_uncapped: ../configs/fc1_avsc_protocol_uncapped.yaml
  adaptive_protocol: ../configs/fc1_adaptive_gamma2_1_protocol.yaml
  adaptive_protocol_uncapped: ../configs/fc1_adaptive_gamma2_1_protocol_uncapped.yaml
  vsc_nominal_protocol_uncapped: ../configs/fc1_vsc_nominal_protocol_uncapped.yaml   # none under the cap
  vsc_nominal_protocol_matched: ../configs/fc1_vsc_nominal_protocol_uncapped_matched.yaml
  adaptive_inverse_protocol: ../configs/fc1_adaptive_inverse_protocol.yaml
  adaptive_inverse_protocol_uncapped: ../configs/fc1_adaptive_inverse_protocol_uncapped.yaml
  adaptive_inverse_protocol_matched: ../configs/fc1_adaptive_inverse_protocol_uncapped_matched.yaml
fixed:
  duration_s: 10.0
scatter:
  default: {distribution: uniform, relative: 0.3}
sign_flips: {entries: [l_dr, n_da], probability: 0.2, preserve_minor_signs: true}
success: {tracking_tol_deg: 1.0, delta_limit_deg: 30.0}
worst: 5
