# yaml-language-server: $schema=../schema/scenario.schema.json
# Monte Carlo robustness study: 100 samples of parametric uncertainty, turbulence and sensor
# noise, the same 100 realisations for every controller (common random numbers).
name: "Monte Carlo robustness: F450, 100 samples of uncertainty and wind"
description: >
  F450 quadrotor, complete model, helix of radius 2 m at 0.1 m/s climb with a turning heading,
  20 s. Per sample: mass and inertia uniform within +-20 %, b and d within +-10 %, a fresh
  moderate Dryden turbulence on a 2 m/s mean wind, light sensor noise.
seed: 100

airframe: {preset: X4, params: f450}
plant: {model: full}
simulation: {dt_s: 0.001, duration_s: 20.0, history_stride: 5}

reference:
  position: {kind: helix, center_m: [-2.0, 0.0, 1.0], radius_m: 2.0, period_s: 12.0,
             climb_rate_m_s: 0.1, ramp_time_s: 4.0}
  yaw: {kind: rate, rate_deg_s: 10.0, ramp_time_s: 2.0}

x-estimator: &estimator {kind: algebraic, window: 21}

# No gains, sliding terms or observer bandwidths: every controller takes them from the one
# documented rule (docs/tuning.md, "Derived gains"): bandwidths from the airframe's motor lag,
# the controller period and each law's estimator for a phase margin >= 35 deg and a gain
# margin >= 6 dB; position 5x slower than attitude, yaw 2x; K_s from the channel's authority,
# Phi = 3 K_s / w; ADRC observer at 6 w. `mfcbench validate` prints the derived bandwidths.
controllers:
  - {name: PID, kind: pid, dt_s: 0.005}
  - {name: iPID, kind: ipid, dt_s: 0.005, estimator: *estimator}
  - {name: R-MFC, kind: rmfc, dt_s: 0.005, estimator: *estimator}
  - {name: SMC, kind: smc, dt_s: 0.005}
  - {name: SMC-MFC, kind: smc_mfc, dt_s: 0.005, estimator: *estimator}
  - {name: ADRC, kind: adrc, dt_s: 0.005}

disturbances:
  wind:
    - {kind: constant, velocity_m_s: [2.0, 0.0, 0.0]}
    - {kind: dryden, intensity: moderate}
  noise: {position_std_m: 0.005, velocity_std_m_s: 0.01, angle_std_rad: 0.001,
          rate_std_rad_s: 0.002}
  uncertainty: {mass_rel: 0.2, inertia_rel: 0.2, thrust_coeff_rel: 0.1, drag_coeff_rel: 0.1,
                mode: sampled, distribution: uniform}

cases:
  - name: robustness
  # the same samples on realistic sensing: every controller on one EKF estimate (IMU, motion
  # capture and its yaw; docs/sensing.md), the state noise above replaced by the sensors'
  - name: robustness, motion capture EKF
    sensors: {imu: {preset: icm42688}, position: {preset: vicon}, heading: {preset: mocap-yaw}}
    estimation: {kind: ekf}

# The same tuning procedure as the paper study (`make tune STUDY=monte-carlo`, docs/tuning.md):
# the same objective, budget, population and optimiser seed for every controller, trained on
# 4 samples of seed 7 of both cases (noisy ideal state and EKF: one gain set for both kinds of
# sensing); the tuned file (monte-carlo-tuned.yaml) flies the 100 samples of seed 100 of each
# case (1,200 runs), none of which the tuning saw.
tuning:
  objective:
    metric: pos3d.rmse_ss
    penalties: [{metric: run.saturation_fraction, weight: 0.01}]
    aggregate: geomean
  budget: 96
  population: 12
  train: {samples: 4, seed: 7}
  holdout: {samples: 100, seed: 100}
  seed: 0

monte_carlo: {samples: 100}
output: {history_samples: 1}
report: {reference_controller: PID}  # the verdict's ratios are against the PID
