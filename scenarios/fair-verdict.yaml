# yaml-language-server: $schema=../schema/scenario.schema.json
# The fair verdict of the paper study: every controller as `mfcbench tune` tuned it
# (paper-study-tuned.yaml: one procedure, the same objective, budget, training runs and seed
# for every controller; record in paper-study-tuning.json), judged on 100 Monte Carlo samples
# the tuning never saw (seed 12; the tuning trained on seed 11), under realistic sensing:
# every controller flies on the same EKF estimate, fed by the same sensor draws, and on a
# vehicle whose parameters are drawn per sample. The two cases are the training cases of the
# paper study (its last two), with other samples.
extends: paper-study-tuned.yaml
name: "Fair verdict: F450 helix, tuned controllers, 100 held-out samples, realistic sensing"
description: >
  The paper study's controllers as tuned by mfcbench tune on the realistic-sensing cases
  (training seed 11), flown on 100 other samples (seed 12) of the same two cases: an IMU with
  motion capture (200 Hz, 5 ms) and its yaw indoors, and an IMU with GNSS (10 Hz, 110 ms),
  magnetometer and barometer outdoors in wind (constant 3 m/s, a 1-cosine gust, moderate
  Dryden turbulence), both through one EKF for every controller; per sample the vehicle's mass
  and inertia are drawn uniform within +-20 %, b and d within +-10 %.
seed: 12

x-sampled: &sampled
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

# the same definitions as the paper study's last two cases (the training cases)
cases:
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

monte_carlo: {samples: 100}
output: {history_samples: 1}
report: {reference_controller: PID}  # paired ratios against the PID
