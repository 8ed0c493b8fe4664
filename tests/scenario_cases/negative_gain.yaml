# expect: 13:15 controllers[1].gains.z.kp: must be > 0 (got -1)
name: negative explicit gain
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    gains: {position: {bandwidth_rad_s: 2.0}, attitude: {bandwidth_rad_s: 12.0},
            yaw: {bandwidth_rad_s: 6.0}}
  - name: PID z
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      z: {kp: -1, ki: 8, kd: 6}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
