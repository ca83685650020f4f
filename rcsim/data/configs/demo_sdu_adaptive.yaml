# The SDU claim (issue 6): FC1 with the rudder's yaw power reversed (n_dr = +6.51, not -6.51),
# which flips the sign of Delta_2 = l_da n_dr - n_da l_dr. The paper's adaptive law knows only
# the minors' signs (here: the true ones) and keeps tracking. Deflections limited to 30 deg.
# Pair: demo_sdu_adaptive_inverse.yaml. docs/baselines.md.
description: "Demo: SDU adaptive law, FC1 with reversed rudder yaw power"
flight_condition: fc1
coefficient_overrides: {n_dr: 6.51}
duration_s: 10.0
controller:
  law: adaptive
  C1: 4.0
  C2: 4.0
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  Gamma_a: 2.0
  Gamma_s: 1.0
  gamma: [1.0, 1.0, 0.2]
actuators:
  position_limit_deg: [30.0, 30.0, 30.0]
