# expect: 5:20 reference.position.kind: must be one of hover, step, steps, circle, helix, lemniscate, waypoints (got 'square')
name: an unknown reference kind
simulation: {dt_s: 0.001, duration_s: 2.0}
reference:
  position: {kind: square, side_m: 1.0}
controllers:
  - name: PID
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
