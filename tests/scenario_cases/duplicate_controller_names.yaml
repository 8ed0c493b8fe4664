# expect: 11:11 controllers[1].name: duplicate name 'PID' (also controllers[0])
name: two controllers with one name
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    gains: &gains
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
  - name: PID
    kind: ipid
    gains: *gains
