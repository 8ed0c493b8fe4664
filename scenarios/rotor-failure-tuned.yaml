# yaml-language-server: $schema=../schema/scenario.schema.json
# Tuned by `mfcbench tune rotor-failure.yaml` (mfcbench 0.1.0): differential evolution, seed 0,
# 96 evaluations per controller on the training set; record: rotor-failure-tuning.json.
# Run it for the verdict on the held-out samples (seed 3).
extends: rotor-failure.yaml
x-tuning:
  record: rotor-failure-tuning.json
  optimizer: scipy.optimize.differential_evolution
  seed: 0
  budget: 96
  train:
    cases: null
    samples: 2
    seed: 30
name: 'Rotor failure: hexa and octo with re-allocation (tuned by mfcbench tune, held-out
  samples)'
seed: 3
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
      bandwidth_rad_s: 4.421903359456938
    attitude:
      bandwidth_rad_s: 9.87240456914472
    yaw:
      bandwidth_rad_s: 5.497967900487845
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
    window: 7
  alpha: {}
  gains:
    position:
      bandwidth_rad_s: 4.071825507348376
    attitude:
      bandwidth_rad_s: 8.653706101428414
    yaw:
      bandwidth_rad_s: 4.721291895049887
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
    window: 7
  gains:
    position:
      bandwidth_rad_s: 4.071825507348376
    attitude:
      bandwidth_rad_s: 8.653706101428414
    yaw:
      bandwidth_rad_s: 4.721291895049887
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
      bandwidth_rad_s: 3.734019910000646
    attitude:
      bandwidth_rad_s: 4.134819507031706
    yaw:
      bandwidth_rad_s: 1.04258086139712
  sliding:
    ks:
      position: 0.16516251497831433
      attitude: 8.524154931247342
      yaw: 0.05781337470321747
    boundary_layer:
      position: 0.40604461241645556
      attitude: 0.7096854970797577
      yaw: 2.055390249989299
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
    window: 7
  gains:
    position:
      bandwidth_rad_s: 4.0247105159170955
    attitude:
      bandwidth_rad_s: 5.91890316768191
    yaw:
      bandwidth_rad_s: 1.6141224318459293
  sliding:
    ks:
      position: 0.1503341657457595
      attitude: 0.10060242370426478
      yaw: 0.05868575470844799
    boundary_layer:
      position: 0.7864923249750838
      attitude: 8.569444492560462
      yaw: 0.9519371836880183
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
      bandwidth_rad_s: 4.142771038010823
    attitude:
      bandwidth_rad_s: 11.622655489485993
    yaw:
      bandwidth_rad_s: 1.4807509436763386
  observer:
    bandwidth_rad_s:
      position: 79.32571642467425
      attitude: 256.15584009632244
      yaw: 182.3251319580942
tuning: null
