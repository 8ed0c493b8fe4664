# expect: 6:17 plant.effects.gyroscopic: must be true or false (got 1)
name: an integer for a boolean
plant:
  model: full
  effects:
    gyroscopic: 1
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
