# The readings search of `rcsim readings` (docs/readings.md): the inputs of the paper's cases
# that rcsim had to infer because the paper (or its OCR text) does not print them, the grid
# searched around each current reading, and the open statements of the reproduction report
# the search tries to explain. Schema and validation: rcsim/experiments/reproduction/readings_search.py.
#
# A reading is a set of values of these quantities; every other quantity keeps its current
# reading. It is applied to every case it affects (`laws`: the cases whose controller law is
# one of these; `cases`: these cases by name), after the case's own overrides of
# reproduction.yaml; the cases it does not affect keep their default runs. Every reading is
# scored against all of the paper's reported numbers at once (reproduction.yaml's specs and
# tolerances). `key` is a dotted config key, or aircraft.alpha0_deg (the airframe's reference
# angle of attack, which is part of the aircraft data rather than of the config).
#
# `reduced` runs in CI (tests/test_readings.py), `full` in `rcsim readings --full`
# (benchmarks/readings_full.py). Both exclude the current value, which every grid includes.

explained_by: [matches]   # the verdicts that explain a statement ('close' does not: the
                          # settling rows are 'close' at the current readings already)

statements:
  fig1_beta:
    text: "Fig. 1: sideslip 'to -20 deg' (rcsim at the current readings: {value})"
    rows: [fig1_open_loop_fc1.beta_min_deg]
  avsc_gamma50:
    text: "AVSC with gamma = 50: 'about 1 deg' of sideslip (rcsim: {value})"
    rows: [sensitivity.avsc_gamma_50_50_50.beta_peak_abs_deg]
  adaptive_100_100_1:
    text: "adaptive law with gamma = (100, 100, 1): 'about 0.7 deg' of sideslip (rcsim: {value})"
    rows: [sensitivity.adaptive_gamma_100_100_1.beta_peak_abs_deg]
  settling:
    text: "Figs. 2 and 4: settling 'within 5 s' (rcsim: {value})"
    rows: [fig2_avsc_fc1.settle_within_s, fig4_adaptive_fc1.settle_within_s]

quantities:
  phi_star:
    key: targets.phi_star_deg
    laws: [avsc, adaptive]
    current: 360.0
    reduced: [330.0]
    full: [270.0, 300.0, 330.0, 345.0, 375.0, 390.0, 450.0]
    why: >-
      lost in the OCR text; 360 deg inferred from Fig. 2's peak roll rate (146.5 deg/s =
      0.406 phi* at lambda_r = 1.5); a roll-coupled maneuver of three quarters to one and a
      quarter rolls
  alpha_star:
    key: targets.alpha_star_deg
    laws: [avsc, adaptive]
    current: 10.0
    reduced: [8.0]
    full: [6.0, 8.0, 9.0, 11.0, 12.0, 14.0]
    why: >-
      lost in the OCR text; 10 deg inferred from Fig. 2's elevator (-7.3 deg; the static
      balance gives -6.9 deg at 10 deg), which allows roughly 9 to 11 deg; the grid goes wider
  lambda_r:
    key: targets.lambda_r
    laws: [avsc, adaptive]
    current: 1.5
    reduced: [2.0]
    full: [1.0, 1.25, 1.75, 2.0, 2.25, 2.5, 3.0]
    why: >-
      the command filter's triple pole; 1.5 fits Fig. 2's peak roll rate with phi* = 360 deg,
      'within 5 s' would need a faster filter (the peak rate scales with lambda_r phi*)
  alpha0:
    key: aircraft.alpha0_deg
    laws: [open_loop, avsc, adaptive]
    current: 1.5
    reduced: [0.0]
    full: [0.0, 0.5, 1.0, 2.0, 2.5, 3.0]
    why: >-
      the reference angle of attack of the data; the text gives alpha_r(0) = 1.5 deg, the
      public problem the data come from is written in stability axes (alpha0 = 0); 0 to 3 deg
  K0_adaptive:
    key: controller.K0
    laws: [adaptive]
    current: [1.0, 1.0, 1.0]
    reduced: [[2.0, 2.0, 2.0]]
    full: [[0.25, 0.25, 0.25], [0.5, 0.5, 0.5], [2.0, 2.0, 2.0], [4.0, 4.0, 4.0]]
    why: >-
      not restated for the adaptive runs; Fig. 2's K0 = I assumed; the integral gain of Step 1,
      a factor 4 either way
  C1_adaptive:
    key: controller.C1
    laws: [adaptive]
    current: 4.0
    reduced: [10.0]
    full: [1.0, 2.0, 8.0, 10.0, 20.0]
    why: >-
      the adaptive runs' C1 = 4 as read from the OCR text; Fig. 2's C1 = 10 is the other value
      the paper prints for this gain; 1 to 20 (a factor 4 below and 5 above)
  C2_adaptive:
    key: controller.C2
    laws: [adaptive]
    current: 4.0
    reduced: [20.0]
    full: [1.0, 2.0, 8.0, 10.0, 20.0, 40.0]
    why: >-
      the adaptive runs' C2 = 4 as read from the OCR text; 40 if a digit was lost (as 1.00 may
      have become the printed gamma2 = 100); Fig. 2's C2 = 20 is the other value the paper
      prints for this gain; 1 to 40
  eps:
    key: controller.eps_radps
    laws: [avsc]
    current: 0.9
    reduced: [0.09]
    full: [0.009, 0.03, 0.09, 0.3, 2.7]
    why: >-
      the boundary layer of sat, read as 0.9 (rad/s) from the OCR text; 0.09 and 0.009 if a
      digit or decimal point was lost, up to 2.7; outside 0.009 to 2.7 sat is sgn or linear
      throughout the runs
  gamma2:
    key: "controller.gamma[1]"
    cases: [fig4, fig6, sens_adaptive_gamma3_50]
    current: 100.0
    reduced: [1.0]
    full: [1.0, 10.0]
    why: >-
      the adaptive runs' printed gamma2 = 100 (applied to the cases that use the printed gamma2);
      1.00 if the decimal point was lost (docs/model.md, section 10.4), 10.0 if one digit was
  settle_band:
    key: measure.settle_band
    laws: [avsc, adaptive]
    current: 2pct
    reduced: [1deg, 5pct]
    full: [1deg, 5pct]
    why: >-
      the paper's 'within 5 s' names no band; 2 % of each channel's step (adopted before the
      settling times under it were computed: rcsim.sim.metrics.SETTLE_BAND) and 5 % are the common
      textbook criteria (Ogata, Modern Control Engineering, definitions of transient-response
      specifications), 1 deg the absolute band the report used before (rcsim's time-to-target band);
      a measurement, not an input: the runs are the same
  l_da_scale:
    key: aircraft.l_da_scale
    laws: [open_loop, avsc, adaptive]
    current: 1.0
    reduced: [1.05]
    full: [0.9, 0.95, 1.05, 1.1]
    why: >-
      the aileron's rolling power l_da, a factor on each case's own value; the airframe data are a
      public tabulation of the paper's refs. 35-36, not printed in the paper (docs/model.md, section 3),
      and Fig. 1 sits near the open loop's jump threshold, where the aileron's power decides the
      sideslip; 5-10 % either way
  n_dr_scale:
    key: aircraft.n_dr_scale
    laws: [open_loop, avsc, adaptive]
    current: 1.0
    reduced: [0.95]
    full: [0.9, 0.95, 1.05, 1.1]
    why: >-
      the rudder's yawing power n_dr, as l_da (the rudder is the sideslip's control in the closed
      loops; the open loop holds it at zero); 5-10 % either way
  mbar_de_scale:
    key: aircraft.mbar_de_scale
    laws: [open_loop, avsc, adaptive]
    current: 1.0
    reduced: [1.05]
    full: [0.9, 0.95, 1.05, 1.1]
    why: >-
      the elevator's pitching power mbar_de, as l_da (it sets the elevator each alpha needs, and
      Fig. 1's trim under its -3.1 deg); 5-10 % either way
  fig1_ramp:
    key: controller.ramp_s
    laws: [open_loop]
    current: 0.0
    reduced: [0.5]
    full: [0.1, 0.25, 0.5, 1.0]
    why: >-
      Fig. 1's input timing is not given; steps at t = 0 assumed; a rise of up to 1 s
      (an actuator-like input) is the other common choice
  fig1_hold:
    key: controller.hold_s
    laws: [open_loop]
    current: null
    reduced: [1.0]
    full: [0.5, 1.0, 1.5, 2.0, 3.0, 5.0]
    why: >-
      Fig. 1's inputs held throughout assumed; a pulse (the deflections returned to zero after
      0.5 to 5 s) is the other common choice

# Joint grids of the quantities that interact with an open statement: every combination of
# the values given (the current value included whether listed or not).
joint:
  settling:
    statement: settling
    full: {phi_star: [270.0, 300.0, 330.0], lambda_r: [1.75, 2.0, 2.25, 2.5, 3.0], alpha_star: [8.0, 9.0, 11.0, 12.0],
           settle_band: [1deg, 5pct]}
    reduced: {phi_star: [270.0], lambda_r: [2.0]}
  avsc_gamma50:
    statement: avsc_gamma50
    full: {eps: [0.009, 0.03, 0.09, 0.3, 2.7], alpha_star: [8.0, 9.0, 11.0, 12.0], lambda_r: [1.25, 1.75, 2.0],
           alpha0: [0.0, 3.0]}
  adaptive_100_100_1:
    statement: adaptive_100_100_1
    full: {C1_adaptive: [1.0, 2.0, 8.0, 10.0, 20.0], C2_adaptive: [2.0, 8.0, 10.0, 20.0, 40.0],
           K0_adaptive: [[0.25, 0.25, 0.25], [0.5, 0.5, 0.5], [2.0, 2.0, 2.0], [4.0, 4.0, 4.0]]}
    reduced: {C1_adaptive: [10.0], C2_adaptive: [20.0]}
  adaptive_targets:
    statement: adaptive_100_100_1
    full: {C2_adaptive: [10.0, 20.0, 40.0], alpha_star: [8.0, 12.0], lambda_r: [1.25, 2.0], alpha0: [0.0, 3.0]}
  fig1_beta:
    statement: fig1_beta
    full: {alpha0: [0.0, 0.5, 1.0, 2.0, 2.5, 3.0], fig1_ramp: [0.1, 0.25, 0.5, 1.0],
           fig1_hold: [0.5, 1.0, 1.5, 2.0, 3.0, 5.0]}

# Fig. 1 near the open loop's jump threshold (docs/rolls.md): the case's open loop rerun over
# these values of the aileron and of the aileron's power, each for every run length, over the
# steady rolls; its sideslip minimum, what each run ends about, and when it is near the
# isolated high-roll-rate steady roll (rcsim/experiments/reproduction/fig1_threshold.py).
fig1_threshold:
  case: fig1
  durations_s: [10.0, 60.0]
  curves:
    delta_a_deg: {reduced: {lo: 19.0, hi: 23.0, n: 9}, full: {lo: 19.0, hi: 23.0, n: 81}}
    l_da_scale: {reduced: {lo: 0.9, hi: 1.1, n: 5}, full: {lo: 0.9, hi: 1.1, n: 41}}
  why: >-
    the run's 20 deg lies 1 deg short of the open loop's jump threshold, where the sideslip
    minimum changes by degrees within a hundredth of a degree of aileron or a percent of its
    power; 10 s is the report's run length (the paper gives none), 60 s shows what the runs do
    after it
