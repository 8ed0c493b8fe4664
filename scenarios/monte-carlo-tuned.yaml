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
      bandwidth_rad_s: 3.577617415716669
    attitude:
      bandwidth_rad_s: 9.684347224924052
    yaw:
      bandwidth_rad_s: 3.0277838901557197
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
    window: 23
  alpha: {}
  gains:
    position:
      bandwidth_rad_s: 2.1297353071123175
    attitude:
      bandwidth_rad_s: 5.8008205474735
    yaw:
      bandwidth_rad_s: 1.4010233365335336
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
    window: 19
  gains:
    position:
      bandwidth_rad_s: 2.2348947341615095
    attitude:
      bandwidth_rad_s: 5.8021064123586905
    yaw:
      bandwidth_rad_s: 4.660986270936782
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
      bandwidth_rad_s: 3.686296969432055
    attitude:
      bandwidth_rad_s: 9.678437468192287
    yaw:
      bandwidth_rad_s: 9.33071302943168
  sliding:
    ks:
      position: 0.07819992747266956
      attitude: 3.0822086795028314
      yaw: 0.8426354850588941
    boundary_layer:
      position: 0.8356429695046231
      attitude: 6.392386732359689
      yaw: 3.2123787514362356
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
    window: 23
  gains:
    position:
      bandwidth_rad_s: 0.712345906701615
    attitude:
      bandwidth_rad_s: 4.938529125645466
    yaw:
      bandwidth_rad_s: 1.1244400616546077
  sliding:
    ks:
      position: 3.1870930808593707
      attitude: 2.26519856114875
      yaw: 0.9468558436883872
    boundary_layer:
      position: 0.5175238937379443
      attitude: 0.8363056845381299
      yaw: 2.297781601884161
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
      bandwidth_rad_s: 2.2970510851378982
    attitude:
      bandwidth_rad_s: 8.65560669417637
    yaw:
      bandwidth_rad_s: 1.9648239039217044
  observer:
    bandwidth_rad_s:
      position: 27.32352650850769
      attitude: 25.372479621746812
      yaw: 195.62105363652427
tuning: null
