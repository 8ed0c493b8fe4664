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
  samples: 4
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
      position: 2.486551112720951
      attitude: 0.9247994571537063
      yaw: 0.9133265480403798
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
    window: 11
  alpha: {}
  rule_scale:
    bandwidth:
      position: 3.699465754505862
      attitude: 1.2544078500999474
      yaw: 0.4382275150641164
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
    window: 11
  rule_scale:
    bandwidth:
      position: 3.699465754505862
      attitude: 1.2544078500999474
      yaw: 0.4382275150641164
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
      position: 3.2793443887422478
      attitude: 0.6417174436733252
      yaw: 1.6825788069903127
    ks:
      position: 0.10288282226651586
      attitude: 0.59206197096161
      yaw: 0.24833149708726848
    boundary_layer:
      position: 0.7698163126017382
      attitude: 0.0551092574631624
      yaw: 1.4605839273704821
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
      position: 3.899349725917845
      attitude: 1.1879763379143733
      yaw: 2.7145828952201585
    observer:
      position: 1.7101316048194914
      attitude: 0.3289997947818713
      yaw: 0.9797821798359632
tuning: null
