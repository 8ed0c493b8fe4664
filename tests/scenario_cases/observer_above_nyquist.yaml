# expect: 13:51 controllers[0].observer.bandwidth_rad_s.attitude: must be < pi/dt_s = 628.3 rad/s
name: ADRC observer faster than the sample rate allows
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: ADRC
    kind: adrc
    dt_s: 0.005
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
    observer:
      bandwidth_rad_s: {position: 20.0, attitude: 700.0, yaw: 40.0}
