# expect: 5:53 reference.position.center_m: must have 3 items (got 2)
name: a 2-vector where a 3-vector is expected
simulation: {dt_s: 0.001, duration_s: 2.0}
reference:
  position: {kind: circle, radius_m: 1.0, center_m: [0.0, 1.0], period_s: 8.0}
controllers:
  - name: PID
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
