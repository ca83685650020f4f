# The comparison protocol (issue 17; docs/tuning.md, "The comparison protocol"): every law gets
# the same seeded Sobol search with the same number of runs over its declared log ranges, a
# robust objective over a fixed set of the robustness campaign's draws, and one per-axis
# bandwidth cap derived from the actuator bandwidth:
#   rcsim tune campaigns/fc1_protocol.yaml --out results/protocol
#   rcsim tune campaigns/fc1_protocol.yaml --profile profiles/realistic.yaml --out results/protocol_realistic
name: fc1_protocol
description: "Four laws on FC1, the same search, a robust objective and a per-axis bandwidth cap"
seed: 17
budget: 64                 # Sobol points per law: 64 x (1 + 2) = 192 runs for every law
campaign: fc1_robustness.yaml
draws: 2                   # the campaign's draws 0 and 1, besides the nominal airframe
quantile: 1.0              # the worst of the three airframes
# The cap: every axis's crossover at most half the actuator bandwidth. The actuator is the F-16
# model's 20.2 rad/s first-order lag (Stevens & Lewis 2003, profiles/realistic.yaml); at half its
# bandwidth it adds atan(0.5) = 27 deg of phase lag at the crossover, a third of a 80-90 deg margin.
# The factor 2 is this project's choice, stated, not a published rule.
cap: {actuator_radps: 20.2, factor: 2.0}
match: {factor: 2.0, pairs: {vsc_nominal: avsc, adaptive_inverse: adaptive}}
fixed: {duration_s: 10.0}
realistic: ../profiles/realistic.yaml   # the chosen points flown again under realistic hardware
laws:
  avsc:
    base: ../configs/fc1_avsc.yaml
    ranges:
      controller.C1: [1.0, 20.0]
      controller.C2: [0.1, 100.0]
      controller.gamma[0]: [0.1, 100.0]
      controller.gamma[1]: [0.1, 100.0]
      controller.gamma[2]: [0.1, 100.0]
      controller.K: [0.01, 100.0]
    why: "C1 and C2 around the paper's 4-20 (Figs. 2-7), a decade down for slow loops; each gamma_i (it
      scales its axis's z2 loop: the per-axis bandwidths) over the SDU parameters the paper and its
      appendix use (0.1 to 100); K over the former tuning grid (docs/tuning.md)."
  adaptive:
    base: ../configs/fc1_adaptive_gamma2_1.yaml
    ranges:
      controller.C1: [1.0, 20.0]
      controller.C2: [0.1, 100.0]
      controller.gamma[0]: [0.1, 100.0]
      controller.gamma[1]: [0.1, 100.0]
      controller.gamma[2]: [0.1, 100.0]
      controller.Gamma_a: [0.001, 100.0]
      controller.Gamma_s: [0.01, 100.0]
    why: "As avsc for C1, C2 and gamma; the adaptation gains over the former tuning grid."
  vsc_nominal:
    base: ../configs/fc1_vsc_nominal.yaml
    ranges:
      controller.C1: [1.0, 20.0]
      controller.C2: [0.1, 100.0]
      controller.K[0]: [0.1, 100000.0]
      controller.K[1]: [0.1, 100000.0]
      controller.K[2]: [0.1, 100000.0]
    why: "C1, C2 as the SDU laws; each K_i over the former grid (inside the boundary layer it adds K_i/eps
      to C2 on its axis: the per-axis bandwidths)."
  adaptive_inverse:
    base: ../configs/fc1_adaptive_inverse.yaml
    ranges:
      controller.C1: [1.0, 20.0]
      controller.C2: [0.1, 1024.0]
      controller.Gamma_w: [1.0e-6, 10.0]
      controller.Gamma_B: [1.0e-5, 10.0]
    why: "C1 as the others; C2 up to the former matched grid's 1024 (one C2 for the three axes: this law's
      axes have equal bandwidths by construction); the adaptation gains over the former grid."
