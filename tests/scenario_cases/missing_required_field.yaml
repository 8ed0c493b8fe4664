# expect: 4:3 simulation.duration_s: required field missing (is 'duraton_s' at line 5 a misspelling?)
name: no duration
simulation:
  dt_s: 0.001
  duraton_s: 2.0
controllers:
  - name: PID
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
