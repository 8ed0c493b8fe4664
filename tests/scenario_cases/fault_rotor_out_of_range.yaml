# expect: 13:51 disturbances.fault.rotor: must be <= 4
name: rotor 5 of a quadrotor
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
disturbances:
  # rotors are numbered from 1: an X4 has rotors 1..4
  fault: {time_s: 1.0, effectiveness: 0.5, rotor: 5}
