# expect: 12:37 controllers[0].sliding.ks.attitude: must be > 0 (got 0)
name: zero sliding gain
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: SMC-MFC
    kind: smc_mfc
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
    sliding:
      ks: {position: 1.0, attitude: 0, yaw: 10.0}
      boundary_layer: {position: 0.5, attitude: 0.5, yaw: 0.5}
