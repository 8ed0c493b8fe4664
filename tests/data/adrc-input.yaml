# Short ADRC runs for the observer-input test (tests/test_mfc_input.py): an F450 (15 ms motor
# lag) hovering against a wind step, ADRC on derived gains and on explicit gains and observer.
# tests/data/adrc-commanded-reference.csv holds the metrics of this file flown before ADRC's
# observer had an input choice (the commanded input): `observer.input: commanded` must give
# them again.
name: adrc observer input
seed: 4
airframe: {preset: X4, params: f450}
plant: {model: full}
simulation: {dt_s: 0.001, duration_s: 2.0}
reference:
  position: {kind: step, start_m: [0.0, 0.0, 1.0], end_m: [0.5, 0.0, 1.2], t0_s: 0.2, duration_s: 1.0}
controllers:
  - {name: ADRC derived, kind: adrc, dt_s: 0.005}
  - name: ADRC given
    kind: adrc
    dt_s: 0.005
    gains:
      position: {bandwidth_rad_s: 1.0}
      attitude: {bandwidth_rad_s: 5.0}
      yaw: {bandwidth_rad_s: 2.5}
    observer:
      bandwidth_rad_s: {position: 6.0, attitude: 30.0, yaw: 15.0}
disturbances:
  wind: [{kind: steps, times_s: [0.5], velocities_m_s: [[3.0, 0.0, 0.0]]}]
output: {history_samples: 0}
