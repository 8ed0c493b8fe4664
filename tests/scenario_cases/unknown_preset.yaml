# expect: 4:11 airframe.preset: must be one of X4, +4, H4
name: a preset that does not exist
airframe:
  preset: X5
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
