# yaml-language-server: $schema=../schema/scenario.schema.json
# The airframe gallery: every configuration of the paper's Fig. 2, built by its structural
# operations (mfcbench airframes), flying the same figure-eight with SMC-MFC and every other
# controller of the study. Each preset uses its default parameter set (OS4 for 4 and 8 rotors, RotorS Firefly
# for 6), so the gallery also shows how one tuning rule carries across airframes: the gains
# are derived from each airframe (docs/tuning.md), and `mfcbench tune` tunes the rule itself
# (per-group multipliers shared by every airframe), the same procedure for every controller.
name: "Airframe gallery: every Fig. 2 configuration with SMC-MFC"
description: >
  Figure-eight (a = 1.5 m, b = 0.75 m, period 10 s) at 1.5 m with a slow heading rotation,
  complete model with every effect, light turbulence on a 1 m/s wind. Gains derived from each
  airframe by the same rule (docs/tuning.md).
seed: 2

airframe: {preset: X4}
plant: {model: full}
simulation: {dt_s: 0.001, duration_s: 20.0, history_stride: 5}

reference:
  position: {kind: lemniscate, center_m: [0.0, 0.0, 1.5], a_m: 1.5, b_m: 0.75, period_s: 10.0,
             ramp_time_s: 3.0}
  yaw: {kind: rate, rate_deg_s: 5.0, ramp_time_s: 2.0}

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

# realistic sensing (docs/sensing.md for the presets): one EKF for every controller
sensors: {imu: {preset: icm42688}, position: {preset: vicon}, heading: {preset: mocap-yaw}}
estimation: {kind: ekf}

disturbances:
  wind:
    - {kind: constant, velocity_m_s: [1.0, 0.0, 0.0]}
    - {kind: dryden, intensity: light}

cases:
  - name: "X4"
    airframe: {preset: "X4"}
  - name: "+4"
    airframe: {preset: "+4"}
  - name: "H4"
    airframe: {preset: "H4"}
  - name: "V4"
    airframe: {preset: "V4"}
  - name: "X8-coaxial"
    airframe: {preset: "X8-coaxial"}
  - name: "X6"
    airframe: {preset: "X6"}
  - name: "+6"
    airframe: {preset: "+6"}
  - name: "H6"
    airframe: {preset: "H6"}
  - name: "X8"
    airframe: {preset: "X8"}
  - name: "diamond-8"
    airframe: {preset: "diamond-8"}
  - name: "square-8"
    airframe: {preset: "square-8"}
  - name: "V8"
    airframe: {preset: "V8"}

# One tuning procedure for every controller (`make tune STUDY=airframe-gallery`,
# docs/tuning.md), on the rule: `space: rule` searches per-group multipliers of the derived
# bandwidths (and of ADRC's observer, SMC's K_s and Phi; the MFC window is searched as it is),
# one set for every airframe, each airframe keeping its own derived values scaled alike ("the
# rule, tuned"). Trained on one layout of each parameter set and rotor count (X4 and H4 on the
# OS4, X6 on the Firefly, V8 on the OS4 octo) on 2 turbulence samples; the tuned file
# (airframe-gallery-tuned.yaml) judges every layout, 8 of them never seen, on 100 other samples,
# all on the EKF as trained.
# Objective, budget and population as the other studies'.
tuning:
  space: rule
  objective:
    metric: pos3d.rmse_ss
    penalties: [{metric: run.saturation_fraction, weight: 0.01}]
    aggregate: geomean
  budget: 96
  population: 12
  train: {cases: [X4, H4, X6, V8], samples: 2, seed: 11}
  holdout: {samples: 100, seed: 2}
  seed: 0

monte_carlo: {samples: 1}
output:
  history_samples: 1
  # time plots of one layout per rotor count (4, 6, 8) keep the report near 2 MiB; the
  # verdict and the metric tables cover every layout
  history_cases: [X4, X6, V8]
report: {reference_controller: PID}  # the verdict's ratios are against the PID
