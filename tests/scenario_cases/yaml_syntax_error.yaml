# expect: 7:20 yaml: mapping values are not allowed here
name: a YAML syntax error
simulation: {dt_s: 0.001, duration_s: 2.0}
controllers:
  - name: PID
    kind: pid
    gains: position: {bandwidth_rad_s: 2.0}
