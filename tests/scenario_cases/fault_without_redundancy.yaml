# expect: 15:14 cases[1].disturbances.fault: case 'rotor out': airframe 'X4' with rotor effectiveness 1, 0, 1, 1 cannot
name: a quadrotor cannot re-allocate around a dead rotor
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
cases:
  - name: nominal
  - name: rotor out
    disturbances:
      fault: {time_s: 1.0, rotor: 2, effectiveness: 0.0, reallocate: true}
