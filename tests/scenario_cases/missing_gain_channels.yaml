# expect: 8:7 controllers[0].gains: no gains for channel(s) phi, theta
name: no attitude gains
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      yaw: {bandwidth_rad_s: 6.0}
