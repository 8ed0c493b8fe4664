# expect: 4:3 airframe: airframe 'X4' cannot produce the four inputs independently
name: every rotor spins the same way (no yaw authority)
airframe:
  preset: X4
  rotors:
    - {arm_m: 0.23, angle_deg: 45, spin: 1}
    - {arm_m: 0.23, angle_deg: 135, spin: 1}
    - {arm_m: 0.23, angle_deg: 225, spin: 1}
    - {arm_m: 0.23, angle_deg: 315, spin: 1}
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
