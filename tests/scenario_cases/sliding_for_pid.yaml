# expect: 11:5 controllers[0].sliding: unknown field (sliding applies to kinds smc, smc_mfc only)
name: a sliding term on a PID
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
    sliding:
      ks: {position: 1.0, attitude: 30.0, yaw: 10.0}
      boundary_layer: {position: 0.5, attitude: 0.5, yaw: 0.5}
