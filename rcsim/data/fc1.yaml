# rcsim aircraft parameter file: flight condition 1 of Lee, Nambisan & Singh.
# Units: rad, rad/s, s (coefficients); ft/s (V_ftps); deg (alpha0_deg, theta0_deg).
name: FC1
description: "M = 0.9, H = 20,000 ft (the paper's OCR text prints 'M=9')"
approximate: false
provenance: >-
  Rhoads & Schuler swept-wing fighter as tabulated for the "aircraft stability problem" of
  Mehra, Kessel & Carroll (ONR CR-215-248-1, 1977) and Melhem & Rheinboldt (Computing 29, 1982),
  who take it from Schy & Hannah (J. Aircraft 14(4), 1977); public copy: J. Burkardt's test_con
  problem 6. m_alphadot is negative (the source writes the q-equation term as +0.173*p*beta);
  y_dr = 0 as the paper states; V from the standard atmosphere (a = 1036.9 ft/s at 20,000 ft).
  Checked against the paper's appendix: (l_dr - 0.01*n_da)/l_da = 0.16650 (paper u_s1 = 0.1665).
V_ftps: 933.2
alpha0_deg: 1.5
theta0_deg: 0.0
coefficients:
  l_beta: -9.99
  l_q: 0.107
  l_r: 0.126
  l_betaalpha: -684.4
  l_ralpha: 8.39
  l_p: -3.933
  i1: 0.727
  l_da: -45.83
  l_alphada: 63.5
  l_dr: -7.64
  mbar_alpha: -22.95
  mbar_q: -0.987
  m_alphadot: -0.173
  i2: 0.949
  mbar_de: -28.37
  n_beta: 5.67
  n_r: -0.235
  n_p: 0.002
  n_palpha: -1.578
  n_q: 0.0
  i3: 0.716
  n_da: -0.921
  n_alphada: 1.132
  n_dr: -6.51
  z_alpha: -1.0
  z_de: -0.168
  y_beta: -0.196
  y_da: -0.0071
  y_dr: 0.0
