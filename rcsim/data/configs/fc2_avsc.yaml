# Fig. 3 of the paper: the FC1 AVSC law (gains unchanged) flown at FC2. FC2 data are an
# approximation derived from FC1 (rcsim/data/fc2.yaml): compare with the paper qualitatively.
description: "Fig. 3: AVSC at FC2 (approximate data) with the FC1 gains"
flight_condition: fc2
duration_s: 10.0
controller:
  law: avsc
  C1: 10.0
  C2: 20.0
  K: [2.0, 2.0, 2.0]
  K0: [1.0, 1.0, 1.0]
  Gamma1: [20.0, 20.0]
  gamma: [0.5, 0.5, 0.1]
  switching: sat
  eps_radps: 0.9
targets:
  phi_star_deg: 360.0
  alpha_star_deg: 10.0
  lambda_r: 1.5
