# Tiny tuning study on the derived-gains rule (`space: rule`) for the tuning tests: two
# airframes of different motor lag, mass and inertia (the OS4 quadrotor, the Firefly hexarotor)
# hover against a wind step; a PID whose derived bandwidths are deliberately slowed to a
# quarter (rule_scale) and an ADRC on the rule; 2 s at 2 ms.
name: tuning on the rule
seed: 3
airframe: {preset: X4, params: os4}
plant: {model: full}
simulation: {dt_s: 0.002, duration_s: 2.0}
reference:
  position: {kind: hover, point_m: [0.0, 0.0, 1.0]}
controllers:
  - name: PID
    kind: pid
    dt_s: 0.01
    rule_scale: {bandwidth: {position: 0.25}}
  - {name: ADRC, kind: adrc, dt_s: 0.01}
disturbances:
  wind: [{kind: steps, times_s: [0.2], velocities_m_s: [[3.0, 0.0, 0.0]]}]
cases:
  - name: quad
  - name: hexa
    airframe: {preset: X6}
tuning:
  space: rule
  objective: {metric: pos3d.rmse, penalties: [{metric: run.saturation_fraction, weight: 0.01}]}
  budget: 10
  population: 5
  train: {samples: 1, seed: 11}
  holdout: {samples: 1, seed: 12}
  seed: 5
