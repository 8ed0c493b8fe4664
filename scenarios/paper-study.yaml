# yaml-language-server: $schema=../schema/scenario.schema.json
# The default study (`make run`): the paper's method on a low-cost quadrotor.
#
# Controllers are designed on the simplified model (eq. 19) and flown first on it, then on the
# complete model of eqs. (1)-(10) with every effect on (hub forces and moment, gyroscopic and
# flapping moments, frame drag, first-order motors). 3-D navigation along a climbing helix
# while the heading turns. One case per disturbance type of the paper, then all combined.
#
# Fair tuning (docs/tuning.md), the same rule for every controller:
#   - PID polynomial s^3 + K_D s^2 + K_P s + K_I with a triple pole at -w per channel group,
#     every law (ADRC included); w derived from the F450 (15 ms motor lag), the controller
#     period and each law's estimator so that every loop keeps a phase margin >= 35 deg and a
#     gain margin >= 6 dB (`mfcbench validate` prints the bandwidths);
#   - one controller period dt = 5 ms for all (it is also the MFC estimation delay);
#   - MFC estimators: the algebraic (Fliess-Join) window of 21 samples (T = 0.1 s); iPID with
#     the paper's constant alpha (the nominal hover value of beta);
#   - sliding gains K_s from the channel's authority (10 % position and yaw, 1.25 % roll and
#     pitch), boundary layers Phi = 3 K_s / w; ADRC observer at 6 w on the measured rate.
name: "F450 quadrotor: helix with yaw, simplified then complete model"
description: >
  DJI F450 parameters (bobzwik/Quadcopter_SimCon), X4 layout. Helix of radius 2 m, period 12 s,
  climbing at 0.1 m/s, heading turning at 10 deg/s, 30 s. Cases: the simplified model nominal
  and with parametric uncertainty; then the complete model nominal, with parametric
  uncertainty, wind (constant 3 m/s, a 1-cosine gust, moderate Dryden turbulence), sensor
  noise, and everything combined; then realistic sensing through one EKF for every controller:
  motion capture indoors, GNSS outdoors in wind.
seed: 2018

airframe: {preset: X4, params: f450}
plant: {model: full}
simulation: {dt_s: 0.001, duration_s: 30.0, history_stride: 5}  # one row per controller sample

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

x-uncertainty: &uncertainty
  # heavier, more inertia, weaker propellers than the controllers believe
  mass_rel: 0.2
  inertia_rel: 0.2
  thrust_coeff_rel: 0.1
  drag_coeff_rel: 0.1
  mode: fixed
  corner: {mass: 1.0, inertia_x: 1.0, inertia_y: 1.0, inertia_z: 1.0, thrust_coeff: -1.0,
           drag_coeff: 1.0}
x-sampled: &sampled
  # the vehicle flown differs from the nominal one by a draw per Monte Carlo sample
  mass_rel: 0.2
  inertia_rel: 0.2
  thrust_coeff_rel: 0.1
  drag_coeff_rel: 0.1
  mode: sampled
  distribution: uniform
x-wind: &wind
  - {kind: constant, velocity_m_s: [3.0, 0.0, 0.0]}
  - {kind: gust, start_s: 15.0, length_s: 2.0, amplitude_m_s: [0.0, 3.0, 0.0]}
  - {kind: dryden, intensity: moderate}
x-noise: &noise
  position_std_m: 0.01
  velocity_std_m_s: 0.02
  angle_std_rad: 0.002
  rate_std_rad_s: 0.005

cases:
  - name: simplified nominal
    plant: {model: simplified}
  - name: simplified uncertainty
    plant: {model: simplified}
    disturbances: {uncertainty: *uncertainty}
  - name: full nominal
  - name: full uncertainty
    disturbances: {uncertainty: *uncertainty}
  - name: full wind
    disturbances: {wind: *wind}
  - name: full noise
    disturbances: {noise: *noise}
  - name: full combined
    disturbances: {uncertainty: *uncertainty, wind: *wind, noise: *noise}
  # realistic sensing (appended: the cases above keep their seeds); every controller flies on
  # the same estimator, fed by the same sensor draws (docs/sensing.md for the presets)
  - name: full mocap EKF
    description: indoor flight on an IMU and motion capture (200 Hz, 5 ms) with its yaw, EKF
    sensors: {imu: {preset: icm42688}, position: {preset: vicon}, heading: {preset: mocap-yaw}}
    estimation: {kind: ekf}
  - name: full GNSS outdoor
    description: outdoor flight in wind on an IMU, GNSS (10 Hz, 110 ms), magnetometer and
      barometer, EKF
    disturbances: {wind: *wind}
    sensors: {imu: {preset: icm42688}, position: {preset: ublox-m8},
              heading: {preset: magnetometer}, baro: {preset: ms5611}}
    estimation: {kind: ekf}
  # the two realistic-sensing cases on a vehicle that is not the nominal one: parameters drawn
  # per Monte Carlo sample (uniform: mass, inertia +-20 %, b, d +-10 %). The tuning trains on
  # them (tuning.train) and the fair verdict (scenarios/fair-verdict.yaml) judges on 100
  # held-out samples of the same two cases.
  - name: mocap EKF uncertain
    description: motion capture indoors, EKF, parameters sampled per sample
    disturbances: {uncertainty: *sampled}
    sensors: {imu: {preset: icm42688}, position: {preset: vicon}, heading: {preset: mocap-yaw}}
    estimation: {kind: ekf}
  - name: GNSS outdoor uncertain
    description: GNSS outdoors in wind, EKF, parameters sampled per sample
    disturbances: {wind: *wind, uncertainty: *sampled}
    sensors: {imu: {preset: icm42688}, position: {preset: ublox-m8},
              heading: {preset: magnetometer}, baro: {preset: ms5611}}
    estimation: {kind: ekf}

# One tuning procedure for every controller (`make tune STUDY=paper-study`, docs/tuning.md):
# differential evolution with the same objective, budget, population, training runs and seed
# for every controller, on the realistic-sensing cases with sampled parameters. The objective
# is the steady-state 3-D RMSE plus 1 cm per unit of saturated time, aggregated by the
# geometric mean (the indoor errors are millimetres, the outdoor ones about a metre: each
# training run counts by its relative change). The tuned file (paper-study-tuned.yaml) flies
# this study at its own seed (2018, not a training seed); the verdict on 100 held-out samples
# is scenarios/fair-verdict.yaml (seed 12).
tuning:
  objective:
    metric: pos3d.rmse_ss
    penalties: [{metric: run.saturation_fraction, weight: 0.01}]
    aggregate: geomean
  budget: 96
  population: 12
  train: {cases: [mocap EKF uncertain, GNSS outdoor uncertain], samples: 4, seed: 11}
  holdout: {samples: 1, seed: 2018}
  seed: 0

monte_carlo: {samples: 1}
output:
  history_samples: 1
report: {reference_controller: PID}  # the verdict's ratios are against the PID
