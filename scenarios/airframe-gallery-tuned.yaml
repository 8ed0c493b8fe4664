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
      position: 1.9981363092753035
      attitude: 0.7420767120379748
      yaw: 1.8374458771979745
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
  rule_scale:
    bandwidth:
      position: 1.7677131408133597
      attitude: 0.35773593739763704
      yaw: 0.36596087197122623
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
  rule_scale:
    bandwidth:
      position: 1.4839550278714673
      attitude: 0.4480604676805338
      yaw: 0.9249999188711586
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
      position: 1.9961479892572405
      attitude: 0.6085832596758375
      yaw: 1.3052394189476397
    ks:
      position: 4.154485814110868
      attitude: 0.025078321238800685
      yaw: 16.823785678604914
    boundary_layer:
      position: 3.728708172252246
      attitude: 0.04679394691905328
      yaw: 1.7728043997127005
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
  rule_scale:
    bandwidth:
      position: 1.58133669832343
      attitude: 0.4676823195808687
      yaw: 0.7539010039550289
    ks:
      position: 9.884080279426362
      attitude: 0.08444148672991586
      yaw: 0.02029360683272833
    boundary_layer:
      position: 0.8386878125529302
      attitude: 0.041596091948173854
      yaw: 0.5307848521321913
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
      position: 1.771812882639728
      attitude: 0.4709882359530511
      yaw: 0.49314433197399354
    observer:
      position: 4.9262020837381755
      attitude: 4.674222899544817
      yaw: 1.539073229511463
tuning: null
