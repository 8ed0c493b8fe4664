# expect: 14:11 controllers[1].dt_s: must be a multiple of simulation.dt_s = 0.001 s (got 0.0025 s
name: controller sample time off the simulation grid
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    dt_s: 0.005
    gains: &gains
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
  - name: PID fast
    kind: pid
    dt_s: 0.0025
    gains: *gains
