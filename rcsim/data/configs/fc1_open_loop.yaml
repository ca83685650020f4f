# Fig. 1 of the paper: the uncontrolled airframe at FC1 with combined aileron and elevator
# inputs, showing the roll coupling ("rapid divergence of the sideslip angle").
description: "Fig. 1: open-loop FC1, delta_a 20 deg, delta_e -3.1 deg, delta_r 0"
flight_condition: fc1
duration_s: 10.0
controller:
  law: open_loop
  delta_a_deg: 20.0
  delta_r_deg: 0.0
  delta_e_deg: -3.1
