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
  samples: 1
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
      bandwidth_rad_s: 11.798410150201795
    yaw:
      bandwidth_rad_s: 7.688227009965078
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
    window: 5
  alpha: {}
  gains:
    position:
      bandwidth_rad_s: 3.9612479143977337
    attitude:
      bandwidth_rad_s: 4.815582794124896
    yaw:
      bandwidth_rad_s: 1.4248249508574482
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
    window: 5
  gains:
    position:
      bandwidth_rad_s: 3.9612479143977337
    attitude:
      bandwidth_rad_s: 4.815582794124896
    yaw:
      bandwidth_rad_s: 1.4248249508574482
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
    window: 9
  gains:
    position:
      bandwidth_rad_s: 3.9244250940491368
    attitude:
      bandwidth_rad_s: 6.223481127806749
    yaw:
      bandwidth_rad_s: 5.3425755503910075
  sliding:
    ks:
      position: 2.861508830437741
      attitude: 0.06620136106245139
      yaw: 0.014796683182127492
    boundary_layer:
      position: 5.690434967390454
      attitude: 0.03906695000659942
      yaw: 2.2393186135039156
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
      bandwidth_rad_s: 4.398132439471191
    attitude:
      bandwidth_rad_s: 8.090603315001434
    yaw:
      bandwidth_rad_s: 1.4087728273868723
  observer:
    bandwidth_rad_s:
      position: 79.32571642467425
      attitude: 55.37879523886288
      yaw: 3.5108199626482373
tuning: null
