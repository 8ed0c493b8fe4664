# yaml-language-server: $schema=../schema/scenario.schema.json
# The whole-command benchmark (benchmarks/bench_command.py): the study of bench_study.py as a
# scenario file: six controllers, 30 s at 1 kHz, X4, full model, circle with a yaw rate, light
# Dryden turbulence on a 2 m/s wind. Gains derived by the one documented rule (docs/tuning.md).
name: "Benchmark: six controllers, 30 s at 1 kHz"
seed: 1
airframe: {preset: X4}
plant: {model: full}
simulation: {dt_s: 0.001, duration_s: 30.0, history_stride: 10}
reference:
  position: {kind: circle, center_m: [0.0, 0.0, 2.0], radius_m: 1.5, period_s: 10.0,
             ramp_time_s: 3.0}
  yaw: {kind: rate, rate_deg_s: 11.4592, ramp_time_s: 1.0}
x-estimator: &estimator {kind: algebraic, window: 21}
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
    - {kind: dryden, intensity: light}
cases:
  - name: calm-circle
