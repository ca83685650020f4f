# A fighter-class hardware profile, laid over any config with --profile (rcsim run, sweep,
# campaign, tune, margins, frontier; rcsim/io/profile.py). Each value says where it comes from;
# "assumption" marks a value this project chose without a published source for this airframe
# (replace it with your aircraft's). docs/realism.md states what the paper's laws do under it.
name: realistic
description: "Fighter-class hardware: 100 Hz sampled control, one frame of computational delay,
  second-order actuators matched to the F-16 model's 20.2 rad/s first-order ones, F-16 rate and
  position limits, sensor noise"
actuators:
  # Assumption: 100 Hz, a round frame rate for a digital flight control computer. No published
  # frame rate of the paper's aircraft (Rhoads & Schuler's swept-wing fighter) was found.
  sample_rate_hz: 100.0
  # Derived: one frame of computational delay (the command computed from the samples at t_k is
  # applied from t_k + 1/f_s), 1 / 100 Hz; as a Pade approximant of order 4 (docs/actuators.md).
  delay_s: 0.01
  # Derived from the F-16 model of Stevens & Lewis, Aircraft Control and Simulation (2nd ed.,
  # Wiley, 2003; the F-16 data of Nguyen et al., NASA TP-1538, 1979), whose actuators are
  # first-order lags of time constant 0.0495 s (20.2 rad/s): a second-order actuator with the
  # same low-frequency phase lag (2 zeta / omega_n = 0.0495 s) at damping 0.7, omega_n = 28.3
  # rad/s. No published second-order model of this airframe's actuators was found; the
  # first-order original is `lag_s: [0.0495, 0.0495, 0.0495]` (docs/realism.md runs both).
  bandwidth_radps: [28.3, 28.3, 28.3]
  damping: [0.7, 0.7, 0.7]
  # Source: the same F-16 model (Stevens & Lewis, 2003, after NASA TP-1538): rate limits aileron
  # 80 deg/s, rudder 120 deg/s, elevator 60 deg/s; position limits aileron 21.5 deg, rudder 30 deg,
  # elevator 25 deg. Order: (delta_a, delta_r, delta_e). Checked on 2026-12-23 against a public
  # re-implementation of NASA TP-1538's actuator model (first-order lags of 0.0495 s on aileron,
  # rudder and stabilator; rates 80 / 120 / 60 deg/s; positions 21.5 / 30 / 25 deg): the same
  # numbers. The primary sources themselves were not at hand.
  rate_limit_degps: [80.0, 120.0, 60.0]
  position_limit_deg: [21.5, 30.0, 25.0]
  # Assumption: white measurement noise at each sample, 0.01 deg on the angles (phi, alpha, beta,
  # theta) and 0.05 deg/s on the rates (p, q, r), a navigation-grade attitude and rate-gyro level;
  # no published noise figure of this airframe's sensors was found.
  noise: {angles_deg: 0.01, rates_degps: 0.05, seed: 0}
