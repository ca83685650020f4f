# The tables of `rcsim reproduce`: its cases, figures, the reported quantities of the paper
# (rcsim/data/paper_figures.yaml) with the case, measurement and tolerance that judge each,
# and the report's prose as templates. Schema and validation: rcsim/experiments/reproduction/tables.py.
#
# Prose is written as templates: every number in a title, note, claim or reading text is a
# {field} filled from a measurement of this run (rcsim.sim.metrics.MEASUREMENTS, by bare name
# for the row's own case or as cases.<case>.<name>), from paper_figures.yaml (paper.<path>) or
# from a named limit of the row (limits.<name>). tests/test_reproduction_tables.py fails on a
# literal number in any of them. Premises (`when`) are what the wording asserts; a premise
# that stops holding is flagged in the report and fails `rcsim reproduce --check`.

tolerances:
  deflection: {kind: abs, match: 0.5, close: 1.5, unit: deg}     # peak deflections
  rate: {kind: rel, match: 0.05, close: 0.15}                    # peak rates
  bound: {kind: upper, close: 2.0}                               # "within", "less than"
  time_bound: {kind: upper, close: 1.5}                          # "within ... s"
  about: {kind: approx, match: 0.3, close: 2.0}                  # "about"
  claim: {kind: claim}                                           # a predicate
  input: {kind: abs, match: 1.0e-9, close: 1.0e-9, unit: deg}    # an input the run must reproduce
  beta_min: {kind: abs, match: 2.0, close: 5.0, unit: deg}       # Fig. 1's sideslip excursion
  appendix: {kind: rel, match: 0.001, close: 0.05}               # the appendix's printed digits
  appendix_entry: {kind: abs, match: 0.05, close: 0.15}          # an entry printed to 0.1: half a unit
  count: {kind: abs, match: 0.0, close: 0.0}                     # a number of parameters

cases:
  fig1:
    config: fc1_open_loop.yaml
    title: "open loop, FC1, delta_a {delta_a_peak_deg:g} deg, delta_e {delta_e_peak_deg:g} deg"
  fig2:
    config: fc1_avsc.yaml
    title: "adaptive VSC, FC1, gamma {gamma:g}"
  fig2_design:
    config: fc1_avsc.yaml
    overrides: {plant: design}
    title: "the Fig. 2 law on the design model (to separate the effect of the neglected terms)"
  fig3:
    config: fc2_avsc.yaml
    title: "adaptive VSC, FC2 (approximate data), gamma {gamma:g}"
  fig4:
    config: fc1_adaptive.yaml
    title: "adaptive law, FC1, printed gamma {gamma:g}"
  fig4_gamma2_1:
    config: fc1_adaptive_gamma2_1.yaml
    title: "adaptive law, FC1, gamma2 = {gamma.1:.2f} reading, gamma {gamma:g}"
  fig4_appendix:
    config: fc1_adaptive.yaml
    overrides: {controller.gamma: [100.0, 1.0, 0.2]}
    title: "adaptive law, FC1, gamma {gamma:g}: the gamma that reproduces the appendix values"
  fig6:
    config: fc2_adaptive.yaml
    title: "adaptive law, FC2 (approximate data), printed gamma {gamma:g}"
  fig6_gamma2_1:
    config: fc2_adaptive_gamma2_1.yaml
    title: "adaptive law, FC2 (approximate data), gamma2 = {gamma.1:.2f} reading, gamma {gamma:g}"
  sens_avsc_gamma50:
    config: fc1_avsc.yaml
    overrides: {controller.gamma: [50.0, 50.0, 50.0]}
    title: "sensitivity: AVSC, FC1, gamma = {gamma:g}"
  sens_adaptive_100_100_1:
    config: fc1_adaptive.yaml
    overrides: {controller.gamma: [100.0, 100.0, 1.0]}
    title: "sensitivity: adaptive law, FC1, gamma = {gamma:g}"
  sens_adaptive_gamma3_50:
    config: fc1_adaptive.yaml
    overrides: {controller.gamma: [1.0, 100.0, 50.0]}
    title: "sensitivity: adaptive law, FC1, gamma = {gamma:g} (printed gamma1, gamma2)"
  sens_adaptive_gamma3_50_gamma2_1:
    config: fc1_adaptive_gamma2_1.yaml
    overrides: {controller.gamma: [1.0, 1.0, 50.0]}
    title: "sensitivity: adaptive law, FC1, gamma = {gamma:g} (the gamma2 reading)"
  sens_avsc_gamma5:
    config: fc1_avsc.yaml
    overrides: {controller.gamma: [5.0, 5.0, 5.0]}
    title: "sensitivity: AVSC, FC1, gamma = {gamma:g} (between Fig. 2's gamma and the paper's larger example)"
  sens_adaptive_10_100_05:
    config: fc1_adaptive.yaml
    overrides: {controller.gamma: [10.0, 100.0, 0.5]}
    title: "sensitivity: adaptive law, FC1, gamma = {gamma:g} (between Fig. 4's printed gamma and the paper's larger example)"
  fig2_no_integral:
    config: fc1_avsc.yaml
    overrides: {controller.K0: [1.0e-6, 1.0e-6, 1.0e-6]}
    title: "the Fig. 2 law with its integral action K0 nearly off (what the boundary layer alone leaves)"

figures:
  fig1:
    cases: [fig1]
    panels: [angles]
    title: "Fig. 1: open loop, FC1, delta_a {cases.fig1.delta_a_peak_deg:g} deg, delta_e {cases.fig1.delta_e_peak_deg:g} deg"
  fig2:
    cases: [fig2]
    panels: response
    title: "Fig. 2: adaptive VSC (Eq. 29), FC1, gamma {cases.fig2.gamma:g}"
  fig3:
    cases: [fig3]
    panels: response
    title: "Fig. 3: adaptive VSC (Eq. 29), FC2 (approximate data), gamma {cases.fig3.gamma:g}"
  fig4:
    cases: [fig4, fig4_gamma2_1]
    panels: response
    title: "Fig. 4: adaptive law (Eqs. 35, 37), FC1: printed gamma and the gamma2 reading"
  fig5:
    cases: [fig4, fig4_gamma2_1]
    panels: estimates
    title: "Fig. 5: adaptive law, FC1, parameter estimates: printed gamma and the gamma2 reading"
  fig6:
    cases: [fig6, fig6_gamma2_1]
    panels: response
    title: "Fig. 6: adaptive law (Eqs. 35, 37), FC2 (approximate data): printed gamma and the gamma2 reading"
  fig7:
    cases: [fig6, fig6_gamma2_1]
    panels: estimates
    title: "Fig. 7: adaptive law, FC2 (approximate data), parameter estimates: printed gamma and the gamma2 reading"

specs:
  # --- Fig. 1: open loop, FC1 ---------------------------------------------------------------
  - path: "fig1_open_loop_fc1.inputs.delta_{key}_deg"
    keys: [a, r, e]
    case: fig1
    measure: "delta_{key}_peak_deg"
    tolerance: input
  - path: fig1_open_loop_fc1.claims.0
    case: fig1
    tolerance: claim
    limits: {beta_peak_abs_min_deg: 5.0, extrema_min: 4}
    claim:
      all: ["beta_peak_abs_deg > limits.beta_peak_abs_min_deg", "extrema_alpha >= limits.extrema_min",
            "extrema_beta >= limits.extrema_min"]
      shows: "peak abs(beta) {beta_peak_abs_deg:.1f} deg; {extrema_alpha} extrema of alpha, {extrema_beta} of beta in {t_stop_s:g} s"
    note: "'highly coupled and oscillatory' read as peak abs(beta) above {limits.beta_peak_abs_min_deg:g} deg with at least {limits.extrema_min:g} extrema of alpha and of beta"
  - path: fig1_open_loop_fc1.claims.1
    case: fig1
    tolerance: claim
    limits: {beta_below_deg: -5.0, within_s: 3.0}
    claim:
      all: ["beta_min_deg < limits.beta_below_deg", "t_beta_min_s < limits.within_s"]
      shows: "beta falls to {beta_min_deg:.1f} deg at t = {t_beta_min_s:.2f} s"
    note: "'rapid divergence' read as beta below {limits.beta_below_deg:g} deg within {limits.within_s:g} s; the {paper.fig1_open_loop_fc1.beta_min_deg:g} deg is judged in beta_min_deg"
  - path: fig1_open_loop_fc1.beta_min_deg
    case: fig1
    measure: beta_min_deg
    tolerance: beta_min
    note: "rcsim's sideslip falls to {beta_min_deg:.1f} deg once and stays oscillatory; same inputs and FC1 data"

  # --- Fig. 2: AVSC, FC1 --------------------------------------------------------------------
  - path: fig2_avsc_fc1.settle_within_s
    case: fig2
    measure: t_settle_s
    tolerance: time_bound
    note: "rcsim: time after which phi and alpha stay within {settle_band} of their targets ({settle_band_phi_deg:.3g} deg about {phi_star_deg:g} deg, {settle_band_alpha_deg:.2g} deg about {alpha_star_deg:g} deg; why this band: the notes); the command generator alone needs {t_settle_ref_s:.2f} s. Beside it: {t_settle_1deg_s:.2f} s within {settle_band_1deg}, {t_settle_5pct_s:.2f} s within {settle_band_5pct}"
  - {path: fig2_avsc_fc1.beta_peak_abs_max_deg, case: fig2, measure: beta_peak_abs_deg, tolerance: bound}
  - {path: "fig2_avsc_fc1.delta_peak_deg.{key}", keys: [a, r, e], case: fig2, measure: "delta_{key}_peak_deg",
     tolerance: deflection}
  - {path: "fig2_avsc_fc1.rate_peak_degps.{key}", keys: [p, q, r], case: fig2, measure: "{key}_peak_degps",
     tolerance: rate}

  # --- Fig. 3: AVSC, FC2 (approximate data: qualitative) -------------------------------------
  - {path: "fig3_avsc_fc2.delta_peak_deg.{key}", keys: [a, r, e], case: fig3, measure: "delta_{key}_peak_deg",
     tolerance: deflection, qualitative: true, note: "FC2 data approximate (derived from FC1)"}
  - path: fig3_avsc_fc2.claims.0
    case: fig3
    tolerance: claim
    qualitative: true
    limits: {tv_over_peak_max: 4.0}
    claim:
      all: [completed, "tv_over_peak_delta_a <= limits.tv_over_peak_max", "tv_over_peak_delta_r <= limits.tv_over_peak_max",
            "tv_over_peak_delta_e <= limits.tv_over_peak_max", "phi_err_final_deg < band_deg"]
      shows: "{status}; total variation / peak of delta = {tv_over_peak_delta_a:.1f}, {tv_over_peak_delta_r:.1f}, {tv_over_peak_delta_e:.1f} (no chattering if <= {limits.tv_over_peak_max:g})"
    note: "FC2 data approximate (derived from FC1)"

  # --- Fig. 4: adaptive law, FC1 -------------------------------------------------------------
  - path: fig4_adaptive_fc1.settle_within_s
    case: fig4
    measure: t_settle_s
    tolerance: time_bound
    note: "rcsim: time after which phi and alpha stay within {settle_band} of their targets ({settle_band_phi_deg:.3g} deg about {phi_star_deg:g} deg, {settle_band_alpha_deg:.2g} deg about {alpha_star_deg:g} deg; why this band: the notes); the command generator alone needs {t_settle_ref_s:.2f} s. Beside it: {t_settle_1deg_s:.2f} s within {settle_band_1deg}, {t_settle_5pct_s:.2f} s within {settle_band_5pct}"
  - {path: fig4_adaptive_fc1.beta_peak_abs_max_deg, case: fig4, measure: beta_peak_abs_deg, tolerance: bound}
  - {path: "fig4_adaptive_fc1.delta_peak_deg.{key}", keys: [a, r, e], case: fig4, measure: "delta_{key}_peak_deg",
     tolerance: deflection}
  - {path: "fig4_adaptive_fc1.rate_peak_degps.{key}", keys: [p, q, r], case: fig4, measure: "{key}_peak_degps",
     tolerance: rate}
  - path: fig4_adaptive_fc1.claims.0
    case: fig4
    tolerance: claim
    claim:
      like:
        case: fig2
        verdict: close
        within: {deflection: [delta_a_peak_deg, delta_r_peak_deg, delta_e_peak_deg], rate: [p_peak_degps, q_peak_degps, r_peak_degps]}
      shows: "peak delta ({delta_a_peak_deg:.1f}, {delta_r_peak_deg:.1f}, {delta_e_peak_deg:.1f}) deg and p, q, r ({p_peak_degps:.0f}, {q_peak_degps:.1f}, {r_peak_degps:.1f}) deg/s against the adaptive VSC's ({cases.fig2.delta_a_peak_deg:.1f}, {cases.fig2.delta_r_peak_deg:.1f}, {cases.fig2.delta_e_peak_deg:.1f}) and ({cases.fig2.p_peak_degps:.0f}, {cases.fig2.q_peak_degps:.1f}, {cases.fig2.r_peak_degps:.1f}); beyond 'close': {like.failing}"
    note: "printed gamma {gamma:g}; 'somewhat similar' read as every peak deflection and rate of the adaptive run within the report's 'close' tolerance of the adaptive VSC's (Fig. 2, both rcsim's runs); the gamma readings: see the gamma2 section"

  # --- Fig. 5: the estimates at FC1 ----------------------------------------------------------
  - path: "fig5_adaptive_fc1_estimates.panels.{key}"
    keys: {0: w_a10, 1: w_a13, 2: u_s1, 3: w_norm}
    case: fig4
    tolerance: claim
    claim:
      all: ["est_{item}_bounded", "est_{item}_range > 0"]
      shows: "drawn; final {est_{item}_final:.4g} (true {est_{item}_true:.4g}), bounded and time-varying"

  # --- Fig. 6: adaptive law, FC2 (qualitative) -----------------------------------------------
  - {path: "fig6_adaptive_fc2.delta_peak_deg.{key}", keys: [a, r, e], case: fig6, measure: "delta_{key}_peak_deg",
     tolerance: deflection, qualitative: true, note: "FC2 data approximate (derived from FC1)"}
  - path: fig6_adaptive_fc2.claims.0
    case: fig6
    tolerance: claim
    qualitative: true
    limits: {tv_over_peak_max: 4.0}
    claim:
      all: [completed, "tv_over_peak_delta_a <= limits.tv_over_peak_max", "tv_over_peak_delta_r <= limits.tv_over_peak_max",
            "tv_over_peak_delta_e <= limits.tv_over_peak_max", "phi_err_final_deg < band_deg"]
      shows: "{status}; total variation / peak of delta = {tv_over_peak_delta_a:.1f}, {tv_over_peak_delta_r:.1f}, {tv_over_peak_delta_e:.1f} (no chattering if <= {limits.tv_over_peak_max:g})"
    note: "FC2 data approximate (derived from FC1)"

  # --- Fig. 7: the estimates at FC2 (qualitative) --------------------------------------------
  - path: "fig7_adaptive_fc2_estimates.panels.{key}"
    keys: {0: w_a10, 1: w_a13, 2: u_s1, 3: w_norm}
    case: fig6
    tolerance: claim
    qualitative: true
    claim:
      all: ["est_{item}_bounded", "est_{item}_range > 0"]
      shows: "drawn; final {est_{item}_final:.4g} (true {est_{item}_true:.4g}), bounded and time-varying"
    note: "FC2 data approximate (derived from FC1)"

  # --- the sensitivity statements ------------------------------------------------------------
  - path: sensitivity.avsc_gamma_50_50_50.beta_peak_abs_deg
    case: sens_avsc_gamma50
    measure: beta_peak_abs_deg
    tolerance: about
    note: "paper: '{paper.sensitivity.avsc_gamma_50_50_50.note}'"
  - path: sensitivity.adaptive_gamma_100_100_1.beta_peak_abs_deg
    case: sens_adaptive_100_100_1
    measure: beta_peak_abs_deg
    tolerance: about
    note: "paper: '{paper.sensitivity.adaptive_gamma_100_100_1.note}'"
  - path: sensitivity.adaptive_gamma3_50.note
    case: sens_adaptive_gamma3_50
    tolerance: claim
    limits: {alpha_err_peak_min_deg: 1.0}
    claim:
      all: ["alpha_err_peak_deg > limits.alpha_err_peak_min_deg"]
      shows: "peak abs(alpha - alpha_ref) = {alpha_err_peak_deg:.2f} deg"
    note: "printed gamma1, gamma2 with gamma3 = {gamma.2:g}; 'poorly' read as a peak error above {limits.alpha_err_peak_min_deg:g} deg"

  - path: sensitivity.avsc_gamma_shapes_deflections.note
    case: sens_avsc_gamma50
    tolerance: claim
    claim:
      like: {case: fig2, expect: unlike, within: {deflection: [delta_a_peak_deg, delta_r_peak_deg, delta_e_peak_deg]}}
      shows: "peak delta ({delta_a_peak_deg:.2f}, {delta_r_peak_deg:.2f}, {delta_e_peak_deg:.2f}) deg at gamma {gamma:g} against ({cases.fig2.delta_a_peak_deg:.2f}, {cases.fig2.delta_r_peak_deg:.2f}, {cases.fig2.delta_e_peak_deg:.2f}) deg at {cases.fig2.gamma:g}; beyond the deflection match tolerance: {like.failing}"
    note: "'flexibility in shaping the surface deflections' read as a peak deflection moving by more than the report's deflection match tolerance from Fig. 2's gamma to the paper's gamma = {gamma.0:g}"
  - path: sensitivity.avsc_larger_gamma.note
    case: sens_avsc_gamma50
    tolerance: claim
    claim:
      all: ["cases.fig2.beta_peak_abs_deg < cases.sens_avsc_gamma5.beta_peak_abs_deg",
            "cases.sens_avsc_gamma5.beta_peak_abs_deg < beta_peak_abs_deg"]
      shows: "peak abs(beta) {cases.fig2.beta_peak_abs_deg:.3g}, {cases.sens_avsc_gamma5.beta_peak_abs_deg:.3g} and {beta_peak_abs_deg:.3g} deg at gamma {cases.fig2.gamma:g}, {cases.sens_avsc_gamma5.gamma:g} and {gamma:g}"
    note: "a trend: read as the peak sideslip growing from Fig. 2's gamma through an intermediate one to the paper's example"
  - path: sensitivity.avsc_gamma_50_other_responses.note
    case: sens_avsc_gamma50
    tolerance: claim
    claim:
      like:
        case: fig2
        within: {deflection: [delta_a_peak_deg, delta_r_peak_deg, delta_e_peak_deg], rate: [p_peak_degps, q_peak_degps, r_peak_degps]}
      all: ["phi_err_final_deg < band_deg", "alpha_err_final_deg < band_deg"]
      shows: "peak delta ({delta_a_peak_deg:.2f}, {delta_r_peak_deg:.2f}, {delta_e_peak_deg:.2f}) deg and p, q, r ({p_peak_degps:.1f}, {q_peak_degps:.2f}, {r_peak_degps:.2f}) deg/s against Fig. 2's ({cases.fig2.delta_a_peak_deg:.2f}, {cases.fig2.delta_r_peak_deg:.2f}, {cases.fig2.delta_e_peak_deg:.2f}) and ({cases.fig2.p_peak_degps:.1f}, {cases.fig2.q_peak_degps:.2f}, {cases.fig2.r_peak_degps:.2f}), beyond the match tolerances: {like.failing}; but peak abs(phi - phi_r) {phi_err_peak_deg:.2f} deg against {cases.fig2.phi_err_peak_deg:.3f} deg, settled at {t_settle_s:.2f} s against {cases.fig2.t_settle_s:.2f} s"
    note: "'no significant changes in other responses' read as the quantities the paper prints for Fig. 2 (peak deflections and rates) matching Fig. 2's under the report's tolerances, with phi and alpha on target at the end (within {band_deg:g} deg); the roll tracking error, which the paper's plots cannot show at their scale, is not part of it"
  - path: sensitivity.adaptive_larger_gamma.note
    case: sens_adaptive_100_100_1
    tolerance: claim
    claim:
      all: ["cases.fig4.beta_peak_abs_deg < cases.sens_adaptive_10_100_05.beta_peak_abs_deg",
            "cases.sens_adaptive_10_100_05.beta_peak_abs_deg < beta_peak_abs_deg"]
      shows: "peak abs(beta) {cases.fig4.beta_peak_abs_deg:.3g}, {cases.sens_adaptive_10_100_05.beta_peak_abs_deg:.3g} and {beta_peak_abs_deg:.3g} deg at gamma {cases.fig4.gamma:g}, {cases.sens_adaptive_10_100_05.gamma:g} and {gamma:g}; the gamma2 reading {cases.fig4_gamma2_1.gamma:g}: {cases.fig4_gamma2_1.beta_peak_abs_deg:.3g} deg"
    note: "a trend: read as the peak sideslip growing from Fig. 4's printed gamma through an intermediate one to the paper's example"
  - path: sensitivity.adaptive_small_gamma23.note
    case: fig4_gamma2_1
    tolerance: claim
    claim:
      all: ["beta_peak_abs_deg <= paper.fig4_adaptive_fc1.beta_peak_abs_max_deg", "phi_err_final_deg < band_deg",
            "alpha_err_final_deg < band_deg"]
      shows: "gamma {gamma:g}: peak abs(beta) {beta_peak_abs_deg:.3g} deg, at the end abs(phi - phi_r) {phi_err_final_deg:.2g} and abs(alpha - alpha_r) {alpha_err_final_deg:.2g} deg; the printed gamma {cases.fig4.gamma:g}, whose gamma2 is not small: peak abs(beta) {cases.fig4.beta_peak_abs_deg:.3g} deg"
    note: "judged on the gamma2 = {gamma.1:.2f} reading, whose gamma2 and gamma3 are small; 'excellent results' read as Fig. 4's printed sideslip bound held and phi and alpha on target at the end (within {band_deg:g} deg)"

  # --- the SDU decomposition (section III.A) ---------------------------------------------------
  - path: sdu_fc1.claims.0
    case: fig2
    tolerance: claim
    claim:
      all: ["minor_abs_min > 0"]
      shows: "Delta_1, Delta_2, Delta_3 = {minors:.5g}"
    note: "of the true B at {flight_condition} (l_da, l_da n_dr - n_da l_dr, mbar_de Delta_2)"

  # --- the comparison of the two laws (section IV.B) -------------------------------------------
  - path: comparison.adapted_parameters.adaptive
    case: fig4
    measure: n_w_a_hat
    tolerance: count
    note: "rcsim adapts w_a's complete parameterisation, {n_w_a_hat} entries (docs/model.md, section 9.3; the paper's count is its m), and {n_adapted} parameters with lambda_hat and u_s1_hat"
  - path: comparison.adapted_parameters.avsc
    case: fig2
    measure: n_adapted
    tolerance: count
    note: "lambda_hat (Eq. 19), {n_lambda_hat} entries"
  - path: comparison.claims.0
    case: fig2
    tolerance: claim
    limits: {persistence_min: 0.5}
    claim:
      all: ["err_persistence >= limits.persistence_min"]
      shows: "with sat: at the end abs(phi - phi_r) = {phi_err_final_deg:.2g} deg and abs(alpha - alpha_r) = {alpha_err_final_deg:.2g} deg, still falling (persistence {err_persistence:.2f}); with K0 nearly off: abs(alpha - alpha_r) = {cases.fig2_no_integral.alpha_err_final_deg:.2f} deg (persistence {cases.fig2_no_integral.err_persistence:.2f})"
    note: "'may yield': read as a tracking error of phi or alpha that persists in Fig. 2's run, its RMS over the last second at least {limits.persistence_min:g} of its RMS two seconds earlier; the integral term K0 of z1 (Eq. 13) removes the offset the boundary layer leaves, and without it the error persists"

  # --- the appendix (FC1) --------------------------------------------------------------------
  - path: appendix_fc1.u_s1
    case: fig4
    measure: u_s1_true
    tolerance: appendix
    note: "printed gamma {gamma:g}; gamma {cases.fig4_appendix.gamma:g} gives {cases.fig4_appendix.u_s1_true:.5f} (see the gamma2 section)"
  - path: appendix_fc1.w_a_largest_entry
    case: fig4
    measure: w_a_largest
    tolerance: appendix
    note: "printed gamma: {w_a_largest_name}; gamma {cases.fig4_appendix.gamma:g} gives {cases.fig4_appendix.w_a_largest_name} = {cases.fig4_appendix.w_a_largest:.1f} (see the gamma2 section)"
  # every printed entry: the paper does not say which product each is, so the printed values are
  # matched one to one to rcsim's entries, nearest first (scoring.assignments)
  - path: "appendix_fc1.w_a1.{key}"
    keys: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
    case: fig4
    measure: w_a
    assign: true
    tolerance: appendix_entry
    note: "printed gamma; rcsim's entry assigned to it: {assigned.name}"
  - path: "appendix_fc1.w_a2.{key}"
    keys: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
    case: fig4
    measure: w_a
    assign: true
    tolerance: appendix_entry
    note: "printed gamma; rcsim's entry assigned to it: {assigned.name}"
  - path: "appendix_fc1.w_a3.{key}"
    keys: [0, 1, 2, 3, 4]
    case: fig4
    measure: w_a
    assign: true
    tolerance: appendix_entry
    note: "printed gamma; rcsim's entry assigned to it: {assigned.name}"

readings:
  title: "The adaptive law's gamma2: printed {readings.printed.gamma.1:g} or {readings.gamma2_1.gamma.1:.2f}?"
  readings:
    printed: {case: fig4, label: "printed {gamma:g}"}
    gamma2_1: {case: fig4_gamma2_1, label: "gamma2 = {gamma.1:.2f}: {gamma:g}"}
    appendix: {case: fig4_appendix, label: "gamma1/gamma2 = {gamma12_ratio:g}: {gamma:g}"}
  scored:
    fig4_adaptive_fc1: Fig. 4 rows matched
    appendix_fc1: appendix rows matched
  rank_by: fig4_adaptive_fc1
  candidates: [printed, gamma2_1]       # the two readings of the printed text
  paper: >-
    Paper: peak abs(beta) < {paper.fig4_adaptive_fc1.beta_peak_abs_max_deg:g} deg, delta =
    ({paper.fig4_adaptive_fc1.delta_peak_deg.a:g}, {paper.fig4_adaptive_fc1.delta_peak_deg.r:g},
    {paper.fig4_adaptive_fc1.delta_peak_deg.e:g}) deg, p = {paper.fig4_adaptive_fc1.rate_peak_degps.p:g} deg/s;
    appendix u_s1 = {paper.appendix_fc1.u_s1:g}, largest w_a entry {paper.appendix_fc1.w_a_largest_entry:g}.
  text: >-
    The figures support the {ranked.0.label} reading: it matches {ranked.0.matched.fig4_adaptive_fc1} of
    {ranked.0.scored.fig4_adaptive_fc1} of the Fig. 4 quantities (peak abs(beta) {ranked.0.beta_peak_abs_deg:.3g}
    deg against the paper's < {paper.fig4_adaptive_fc1.beta_peak_abs_max_deg:g} deg), the {ranked.1.label}
    reading {ranked.1.matched.fig4_adaptive_fc1} of {ranked.1.scored.fig4_adaptive_fc1} (peak abs(beta)
    {ranked.1.beta_peak_abs_deg:.3g} deg). Neither reproduces the appendix: its u_s1 = {paper.appendix_fc1.u_s1:g}
    and largest entry {paper.appendix_fc1.w_a_largest_entry:g} ({readings.appendix.w_a_largest_name}) need
    gamma1/gamma2 = {readings.appendix.gamma12_ratio:g}, i.e. gamma = {readings.appendix.gamma:g}, which gives
    u_s1 = {readings.appendix.u_s1_true:.5f} and {readings.appendix.w_a_largest:.1f} and matches
    {readings.appendix.matched.appendix_fc1} of the {readings.appendix.scored.appendix_fc1} appendix rows, against
    {readings.printed.matched.appendix_fc1} and {readings.gamma2_1.matched.appendix_fc1} for the printed and the
    gamma2 readings. Most of the entries the appendix prints are zero at its precision, and
    {readings.printed.w_a_entries_printing_zero}, {readings.gamma2_1.w_a_entries_printing_zero} and
    {readings.appendix.w_a_entries_printing_zero} of rcsim's entries print as zero under the three readings, so
    those rows match by chance whatever the gamma; the nonzero entries (such as {paper.appendix_fc1.w_a1.2:g},
    {paper.appendix_fc1.w_a1.5:g} and {paper.appendix_fc1.w_a1.7:g}) tell the readings apart. But gamma =
    {readings.appendix.gamma:g} gives a response unlike Fig. 4 (peak delta_a
    {readings.appendix.delta_a_peak_deg:.0f} deg; {readings.appendix.matched.fig4_adaptive_fc1} of
    {readings.appendix.scored.fig4_adaptive_fc1} Fig. 4 quantities match): the appendix and the figures were
    evidently not computed with the same gamma.
  when:
    - "ranked.0.matched.fig4_adaptive_fc1 > ranked.1.matched.fig4_adaptive_fc1"
    - "readings.printed.matched.appendix_fc1 < readings.appendix.matched.appendix_fc1"
    - "readings.gamma2_1.matched.appendix_fc1 < readings.appendix.matched.appendix_fc1"
    - "readings.appendix.matched.fig4_adaptive_fc1 < ranked.1.matched.fig4_adaptive_fc1"

steady_rolls:
  case: fig1
  paper_beta_deg: paper.fig1_open_loop_fc1.beta_min_deg
  figure: fig1_rolls

notes:
  - text: >-
      Fig. 2/4 settling, the band: the paper does not say what 'within {paper.fig2_avsc_fc1.settle_within_s:g} s'
      means. The report adopts {cases.fig2.settle_band} per channel ({cases.fig2.settle_band_phi_deg:.3g} deg of
      roll, {cases.fig2.settle_band_alpha_deg:.2g} deg of angle of attack): in a control paper an unqualified
      settling time is the textbook one, the time after which the response stays within a percentage of its step
      (Ogata, Modern Control Engineering, definitions of transient-response specifications); of the two common
      percentages this is the stricter one and the one of Ogata's settling-time rule, and a relative band treats
      the roll and the angle-of-attack step alike. The band was chosen, with this reason, before any settling
      time under it was computed. Under it Fig. 2 settles at
      {cases.fig2.t_settle_s:.2f} s and Fig. 4 at {cases.fig4.t_settle_s:.2f} s, and the command generator alone
      (triple pole at -{cases.fig2.lambda_r:g}) needs {cases.fig2.t_settle_ref_s:.2f} s, {values.ref_excess_s:.3f}
      s more than the paper's time. With {cases.fig2.settle_band_5pct} the three are
      {cases.fig2.t_settle_5pct_s:.2f}, {cases.fig4.t_settle_5pct_s:.2f} and {cases.fig2.t_settle_ref_5pct_s:.2f}
      s. With the absolute {cases.fig2.settle_band_1deg} band the report used before they are
      {cases.fig2.t_settle_1deg_s:.2f}, {cases.fig4.t_settle_1deg_s:.2f} and {cases.fig2.t_settle_ref_1deg_s:.2f}
      s: for that band 'within {paper.fig2_avsc_fc1.settle_within_s:g} s' cannot hold, since the filter itself
      needs longer and rcsim's phi tracks phi_r within {cases.fig2.phi_err_peak_deg:.3f} deg throughout (Fig. 2);
      at t = {paper.fig2_avsc_fc1.settle_within_s:g} s phi = {values.phi_at_paper_time:.1f} deg.
    values:
      phi_at_paper_time: {signal_at: phi, case: fig2, t_s: paper.fig2_avsc_fc1.settle_within_s}
      ref_excess_s: "cases.fig2.t_settle_ref_s - paper.fig2_avsc_fc1.settle_within_s"
    when:
      - "values.ref_excess_s > 0"
      - "cases.fig2.t_settle_ref_1deg_s > paper.fig2_avsc_fc1.settle_within_s"
      - "cases.fig4.t_settle_ref_1deg_s > paper.fig4_adaptive_fc1.settle_within_s"
      - "cases.fig2.phi_err_peak_deg < cases.fig2.band_deg"
  - text: >-
      Fig. 2 peak abs(beta): rcsim {cases.fig2.beta_peak_abs_deg:.4f} deg on the full model against the paper's
      bound {paper.fig2_avsc_fc1.beta_peak_abs_max_deg:g} deg. On the design model (no y_da, z_de, no
      dalpha-dependence of G2) the same law gives {cases.fig2_design.beta_peak_abs_deg:.4f} deg, within the
      bound: the terms the design neglects, which the paper also simulates, add the rest.
    when:
      - "cases.fig2.beta_peak_abs_deg > paper.fig2_avsc_fc1.beta_peak_abs_max_deg"
      - "cases.fig2_design.beta_peak_abs_deg <= paper.fig2_avsc_fc1.beta_peak_abs_max_deg"
  - text: >-
      Fig. 3/6 ({cases.fig3.flight_condition}): rcsim's FC2 is FC1 scaled by dynamic pressure, which keeps the
      ratio mbar_alpha/mbar_de; the quasi-static elevator trim -mbar_alpha*dalpha/mbar_de for alpha =
      {cases.fig3.alpha_star_deg:g} deg is {cases.fig2.elevator_trim_deg:.2f} deg at {cases.fig2.flight_condition}
      and {cases.fig3.elevator_trim_deg:.2f} deg at rcsim's {cases.fig3.flight_condition}, so rcsim's peak delta_e
      stays near it ({cases.fig3.delta_e_peak_deg:.2f} deg in Fig. 3, {cases.fig6.delta_e_peak_deg:.2f} deg in
      Fig. 6), while the paper's {paper.fig3_avsc_fc2.delta_peak_deg.e:g} deg implies {values.paper_trim_fraction:.2f}
      times that ratio at its FC2. Qualitative comparison only.
    values:
      paper_trim_fraction: "paper.fig3_avsc_fc2.delta_peak_deg.e / cases.fig3.elevator_trim_deg"
      fig3_excess_deg: "cases.fig3.delta_e_peak_deg - cases.fig3.elevator_trim_deg"
      fig6_excess_deg: "cases.fig6.delta_e_peak_deg - cases.fig6.elevator_trim_deg"
    when:   # "stays near it": within a degree of the quasi-static trim
      - "values.fig3_excess_deg > -1"
      - "values.fig3_excess_deg < 1"
      - "values.fig6_excess_deg > -1"
      - "values.fig6_excess_deg < 1"
  - text: >-
      Fig. 1: the stated inputs with the public FC1 data ({cases.fig1.flight_condition}) give a sideslip excursion
      to {cases.fig1.beta_min_deg:.1f} deg at t = {cases.fig1.t_beta_min_s:.2f} s, not
      {paper.fig1_open_loop_fc1.beta_min_deg:g} deg; the coupled, oscillatory character is reproduced. The
      paper's FC1 table may differ from the public one (docs/model.md, section 3).
    when:
      - "matched.fig1_open_loop_fc1.claims.0"
      - "matched.fig1_open_loop_fc1.beta_min_deg == 0"
  - text: "Fig. 1 as steady rolls (docs/rolls.md, fig1_rolls.png): {analysis.steady_rolls}"
