# expect: 5:5 controllers[0].sliding: required field missing
name: SMC without its sliding term
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: SMC
    kind: smc
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
