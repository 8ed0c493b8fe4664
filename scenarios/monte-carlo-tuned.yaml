# yaml-language-server: $schema=../schema/scenario.schema.json
# Tuned by `mfcbench tune monte-carlo.yaml` (mfcbench 0.1.0): differential evolution, seed 0,
# 96 evaluations per controller on the training set; record: monte-carlo-tuning.json.
# Run it for the verdict on the held-out samples (seed 100).
extends: monte-carlo.yaml
x-tuning:
  record: monte-carlo-tuning.json
  optimizer: scipy.optimize.differential_evolution
  seed: 0
  budget: 96
  train:
    cases: null
    samples: 4
    seed: 7
name: 'Monte Carlo robustness: F450, 100 samples of uncertainty and wind (tuned by
  mfcbench tune, held-out samples)'
seed: 100
monte_carlo:
  samples: 100
controllers:
- kind: pid
  name: PID
  dt_s: 0.005
  limits:
    tilt_max_deg: 35.0
    thrust_min_ratio: 0.1
    thrust_max_ratio: 2.5
  ref_filter_tau_s: 0.02
  gains:
    position:
      bandwidth_rad_s: 4.938511147802103
    attitude:
      bandwidth_rad_s: 15.359506653724324
    yaw:
      bandwidth_rad_s: 2.2879839080839153
- kind: ipid
  name: iPID
  dt_s: 0.005
  limits:
    tilt_max_deg: 35.0
    thrust_min_ratio: 0.1
    thrust_max_ratio: 2.5
  ref_filter_tau_s: 0.02
  estimator:
    input: delivered
    kind: algebraic
    window: 19
  alpha: {}
  gains:
    position:
      bandwidth_rad_s: 2.6676110862767026
    attitude:
      bandwidth_rad_s: 6.698246913101839
    yaw:
      bandwidth_rad_s: 1.07843204449471
- kind: rmfc
  name: R-MFC
  dt_s: 0.005
  limits:
    tilt_max_deg: 35.0
    thrust_min_ratio: 0.1
    thrust_max_ratio: 2.5
  ref_filter_tau_s: 0.02
  estimator:
    input: delivered
    kind: algebraic
    window: 21
  gains:
    position:
      bandwidth_rad_s: 2.596993410699369
    attitude:
      bandwidth_rad_s: 6.904992875519518
    yaw:
      bandwidth_rad_s: 3.460637877541094
- kind: smc
  name: SMC
  dt_s: 0.005
  limits:
    tilt_max_deg: 35.0
    thrust_min_ratio: 0.1
    thrust_max_ratio: 2.5
  ref_filter_tau_s: 0.02
  gains:
    position:
      bandwidth_rad_s: 5.2454627567873295
    attitude:
      bandwidth_rad_s: 10.77332182517968
    yaw:
      bandwidth_rad_s: 1.8232880882113758
  sliding:
    ks:
      position: 0.2561828973449386
      attitude: 0.1848109574074613
      yaw: 0.022987002136915197
    boundary_layer:
      position: 1.4152033428807673
      attitude: 0.1357856459077638
      yaw: 0.7478987436743728
- kind: smc_mfc
  name: SMC-MFC
  dt_s: 0.005
  limits:
    tilt_max_deg: 35.0
    thrust_min_ratio: 0.1
    thrust_max_ratio: 2.5
  ref_filter_tau_s: 0.02
  estimator:
    input: delivered
    kind: algebraic
    window: 13
  gains:
    position:
      bandwidth_rad_s: 1.9762516191918271
    attitude:
      bandwidth_rad_s: 4.301621822660333
    yaw:
      bandwidth_rad_s: 4.140785268975114
  sliding:
    ks:
      position: 0.18195403659957124
      attitude: 0.3440617724448945
      yaw: 0.46752478782375734
    boundary_layer:
      position: 2.0060034646201537
      attitude: 0.679900753736471
      yaw: 2.362666023677389
- kind: adrc
  name: ADRC
  dt_s: 0.005
  limits:
    tilt_max_deg: 35.0
    thrust_min_ratio: 0.1
    thrust_max_ratio: 2.5
  ref_filter_tau_s: 0.02
  gains:
    position:
      bandwidth_rad_s: 2.779409304745111
    attitude:
      bandwidth_rad_s: 10.714673946469638
    yaw:
      bandwidth_rad_s: 2.403919083361817
  observer:
    bandwidth_rad_s:
      position: 50.963448718210905
      attitude: 112.19430739674847
      yaw: 13.021085820360387
tuning: null
