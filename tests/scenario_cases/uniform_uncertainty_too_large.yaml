# expect: 17:9 cases[1].disturbances.uncertainty: uniform relative uncertainty of mass must be < 1
name: a uniform draw that can make the mass negative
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
  - name: heavy
    disturbances:
      uncertainty:
        # uniform factors 1 + r z, z in [-1, 1]: r must be < 1
        mode: sampled
        mass_rel: 1.2
        inertia_rel: 0.1
