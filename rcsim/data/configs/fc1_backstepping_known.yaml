# Baseline: the backstepping design with the true aircraft parameters (no adaptation, exact
# cancellation): the ideal the adaptive laws approach. docs/baselines.md.
description: "Baseline: backstepping with the true FC1 parameters"
flight_condition: fc1
duration_s: 10.0
controller:
  law: backstepping_known
  C1: 4.0
  C2: 4.0
  K0: [1.0, 1.0, 1.0]
