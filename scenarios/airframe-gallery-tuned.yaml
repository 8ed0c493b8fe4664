# yaml-language-server: $schema=../schema/scenario.schema.json
# Tuned by `mfcbench tune airframe-gallery.yaml` (mfcbench 0.1.0): differential evolution, seed 0,
# 96 evaluations per controller on the training set; record: airframe-gallery-tuning.json.
# Run it for the verdict on the held-out samples (seed 2).
extends: airframe-gallery.yaml
x-tuning:
  record: airframe-gallery-tuning.json
  optimizer: scipy.optimize.differential_evolution
  seed: 0
  budget: 96
  train:
    cases:
    - X4
    - H4
    - X6
    - V8
    samples: 2
    seed: 11
name: 'Airframe gallery: every Fig. 2 configuration with SMC-MFC (tuned by mfcbench
  tune, held-out samples)'
seed: 2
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
  rule_scale:
    bandwidth:
      position: 2.577432465963878
      attitude: 1.2889745293541603
      yaw: 0.7103595644641587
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
    window: 9
  alpha: {}
  rule_scale:
    bandwidth:
      position: 3.3230481524430697
      attitude: 1.0948619865176676
      yaw: 1.1853872619491144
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
    window: 9
  rule_scale:
    bandwidth:
      position: 3.3230481524430697
      attitude: 1.0948619865176676
      yaw: 1.1853872619491144
- kind: smc
  name: SMC
  dt_s: 0.005
  limits:
    tilt_max_deg: 35.0
    thrust_min_ratio: 0.1
    thrust_max_ratio: 2.5
  ref_filter_tau_s: 0.02
  rule_scale:
    bandwidth:
      position: 2.6437511899019484
      attitude: 0.3870177976141065
      yaw: 0.3752074826026424
    ks:
      position: 1.1205814411980817
      attitude: 4.853173349922668
      yaw: 0.08801846197694853
    boundary_layer:
      position: 0.7885653169926861
      attitude: 0.11986041476827188
      yaw: 1.0040570775174107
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
  rule_scale:
    bandwidth:
      position: 3.1122664283711092
      attitude: 0.8786703624008025
      yaw: 2.6834078879407675
    ks:
      position: 0.07684044451458606
      attitude: 2.9928996915649897
      yaw: 0.08068538237811596
    boundary_layer:
      position: 0.13378082128460556
      attitude: 4.822841135545213
      yaw: 5.210879779289749
- kind: adrc
  name: ADRC
  dt_s: 0.005
  limits:
    tilt_max_deg: 35.0
    thrust_min_ratio: 0.1
    thrust_max_ratio: 2.5
  ref_filter_tau_s: 0.02
  rule_scale:
    bandwidth:
      position: 3.853313251106483
      attitude: 1.2748054154439392
      yaw: 2.3524233060800817
    observer:
      position: 1.8017950988738398
      attitude: 0.2728917473831089
      yaw: 0.5399029723052136
tuning: null
