# Baseline: sliding-mode control on a nominal model without decomposition (the approach the
# paper contrasts with after Eq. 23): delta = B*^-1 {...}; valid only while ||dB B*^-1|| < 1.
# Nominal B* = FC1's B; w* = 0 (100 % uncertainty in w, as in the paper's AVSC runs).
# UNTUNED: its gains are the AVSC law's (K = 2), which for this law is a z2 loop of 28 1/s, not
# AVSC's 6,700 1/s. The tuned law is fc1_vsc_nominal_tuned.yaml (rcsim tune, docs/tuning.md).
description: "Baseline, untuned (the AVSC gains): nominal VSC at FC1 (B* = B of FC1, w* = 0)"
flight_condition: fc1
duration_s: 10.0
controller:
  law: vsc_nominal
  C1: 10.0
  C2: 20.0
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  K: [2.0, 2.0, 2.0]
  eps_radps: 0.9
  nominal: {flight_condition: fc1}
  w_scale: 0.0
