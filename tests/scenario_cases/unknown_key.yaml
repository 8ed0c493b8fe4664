# expect: 8:5 controllers[0].dt: unknown field (did you mean 'dt_s'?)
name: unknown key in a controller
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    # typo: dt instead of dt_s
    dt: 0.005
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
