# expect: 5:15 simulation.duration_s: must be a number (got '10')
name: a quoted number
simulation:
  dt_s: 0.001
  duration_s: "10"
controllers:
  - name: PID
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
