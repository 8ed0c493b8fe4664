# Tiny tuning study for the plug-in tuning tests: tune.yaml's hover against a wind step with the
# SE(3) plug-in (examples/mfcbench-se3) on a deliberately slow position loop (0.6 rad/s)
# beside the PID; 2 s at 2 ms.
extends: tune.yaml
controllers:
  - name: PID
    kind: pid
    dt_s: 0.01
    gains:
      position: {bandwidth_rad_s: 0.6}
      attitude: {bandwidth_rad_s: 8.0}
      yaw: {bandwidth_rad_s: 4.0}
  - name: SE3
    kind: plugin
    entry: se3
    dt_s: 0.01
    params: {bandwidth_rad_s: {position: 0.6, attitude: 8.0, yaw: 4.0}}
tuning:  # tune.yaml's block (a top-level key replaces the base's), SE3's attitude bounds
  objective: {metric: pos3d.rmse, penalties: [{metric: run.saturation_fraction, weight: 0.01}]}
  budget: 10
  population: 5
  train: {cases: [gust], samples: 2, seed: 11}
  holdout: {cases: [calm], samples: 3, seed: 12}
  seed: 5
  bounds: {gains.position.bandwidth_rad_s: [0.3, 3.0]}
  controller_bounds:
    SE3: {params.bandwidth_rad_s.attitude: [4.0, 16.0]}
