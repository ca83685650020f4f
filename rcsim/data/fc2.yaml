# rcsim aircraft parameter file: flight condition 2 of Lee, Nambisan & Singh.
# No public source of the paper's FC2 table was found: FC2 is DERIVED from FC1 in code
# (rcsim.aircraft.derive_by_dynamic_pressure) by the rule below. It is an approximation.
name: FC2
description: "M = 0.7, sea level (APPROXIMATION derived from FC1 by dynamic-pressure scaling)"
approximate: true
provenance: >-
  APPROXIMATION. The paper's FC2 coefficients are not publicly available. Derived from FC1
  (M = 0.9, 20,000 ft) by dynamic-pressure scaling with Mach-independent non-dimensional
  coefficients, rho 0.0012673 -> 0.0023769 slug/ft^3, V 933.2 -> 781.5 ft/s (SPEC section 3).
  Comparisons with the paper's FC2 figures are qualitative only.
derived_from: fc1
scaling:
  rho_from_slugft3: 0.0012673
  rho_to_slugft3: 0.0023769
  V_from_ftps: 933.2
  V_to_ftps: 781.5
  # How the force terms z_alpha, z_de, y_beta, y_da, y_dr scale. SPEC section 3 says "with rho";
  # their definition (force over mass and speed, 1/s: rho V^2 S C / (2 m V)) scales with rho*V.
  # rcsim follows the dimensional analysis (rho_V); "rho" reproduces SPEC's literal rule.
  force_terms: rho_V
alpha0_deg: 1.5
theta0_deg: 0.0
