# yaml-language-server: $schema=../schema/scenario.schema.json
# Rotor failure with re-allocation: a hexarotor and octorotors lose one rotor in flight.
#
# At t = 8 s rotor 1 stops (effectiveness 0) while the vehicle follows a slow circle; the
# allocation switches to the weakened mixer (the fault is assumed detected). The alternating
# hexarotor (PNPNPN) keeps rank 4 but cannot produce every moment with positive speeds after
# the loss (Du et al. 2015): the allocator keeps thrust and roll/pitch and gives up yaw. The
# octorotors have the redundancy to keep all four inputs. A partial loss (50 %) of one hexa
# rotor is the fourth case.
name: "Rotor failure: hexa and octo with re-allocation"
description: >
  Rotor 1 fails at 8 s during a circle of radius 1 m at 2 m (period 12 s). Hexarotor with
  RotorS Firefly parameters, octorotors with OS4 parameters. Complete model, light turbulence.
  Realistic sensing indoors: every controller flies on the same EKF estimate (IMU, motion
  capture and its yaw).
seed: 3

airframe: {preset: X6, params: firefly}
plant: {model: full}
simulation: {dt_s: 0.001, duration_s: 20.0, history_stride: 5}

reference:
  position: {kind: circle, center_m: [-1.0, 0.0, 2.0], radius_m: 1.0, period_s: 12.0,
             ramp_time_s: 3.0}
  yaw: {kind: constant, psi_deg: 0.0}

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
  wind: [{kind: dryden, intensity: light}]
  fault: {time_s: 8.0, rotor: 1, effectiveness: 0.0, reallocate: true}

cases:
  - name: hexa X6 rotor 1 lost
  - name: hexa X6 rotor 1 at 50 %
    disturbances: {fault: {time_s: 8.0, rotor: 1, effectiveness: 0.5, reallocate: true}}
  - name: octo X8 rotor 1 lost
    airframe: {preset: X8, params: os4}
  - name: coaxial X8 rotor 1 lost
    airframe: {preset: X8-coaxial, params: os4}

# The same tuning procedure as the paper study (`make tune STUDY=rotor-failure`,
# docs/tuning.md), trained on 2 turbulence samples (seed 30) of every case; the tuned file
# (rotor-failure-tuned.yaml) flies 100 samples of this study's own seed (3), which the tuning
# never saw, on the EKF as trained. The
# derived values the search starts from are those of the first case's airframe (the hexa).
tuning:
  objective:
    metric: pos3d.rmse_ss
    penalties: [{metric: run.saturation_fraction, weight: 0.01}]
    aggregate: geomean
  budget: 96
  population: 12
  train: {samples: 2, seed: 30}
  holdout: {samples: 100, seed: 3}
  seed: 0

monte_carlo: {samples: 1}
output:
  history_samples: 1
report: {reference_controller: PID}  # the verdict's ratios are against the PID
