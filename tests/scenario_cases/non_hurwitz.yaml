# expect: 12:12 controllers[0].gains.phi: channel phi: s^3 + K_D s^2 + K_P s + K_I is not Hurwitz
name: K_D K_P <= K_I
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: iPID
    kind: ipid
    gains:
      position: {bandwidth_rad_s: 2.0}
      attitude: {bandwidth_rad_s: 12.0}
      yaw: {bandwidth_rad_s: 6.0}
      # 3 * 2 = 6 <= 10: s^3 + 3 s^2 + 2 s + 10 has roots in the right half plane
      phi: {kp: 2, ki: 10, kd: 3}
