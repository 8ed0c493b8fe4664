# A variation of mc.yaml: the same vehicle, reference and controllers, other cases.
extends: mc.yaml
name: runner test, calm and gusty variation
cases:
  - name: calm
    disturbances: {wind: [], noise: null, uncertainty: null}
  - name: gust
    disturbances:
      wind: [{kind: gust, start_s: 1.0, length_s: 1.0, amplitude_m_s: [2.0, 0.0, 0.0]}]
monte_carlo: {samples: 2}
