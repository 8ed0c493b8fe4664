# yaml-language-server: $schema=../schema/scenario.schema.json
# Tuned by `mfcbench tune paper-study.yaml` (mfcbench 0.1.0): differential evolution, seed 0,
# 96 evaluations per controller on the training set; record: paper-study-tuning.json.
# Run it for the verdict on the held-out samples (seed 2018).
extends: paper-study.yaml
x-tuning:
  record: paper-study-tuning.json
  optimizer: scipy.optimize.differential_evolution
  seed: 0
  budget: 96
  train:
    cases:
    - mocap EKF uncertain
    - GNSS outdoor uncertain
    samples: 2
    seed: 11
name: 'F450 quadrotor: helix with yaw, simplified then complete model (tuned by mfcbench
  tune, held-out samples)'
seed: 2018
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
      bandwidth_rad_s: 5.5239367470541705
    attitude:
      bandwidth_rad_s: 9.739619592455632
    yaw:
      bandwidth_rad_s: 6.161135084802568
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
      bandwidth_rad_s: 4.23836526086429
    attitude:
      bandwidth_rad_s: 3.936360090903623
    yaw:
      bandwidth_rad_s: 3.2323657935935035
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
    window: 13
  gains:
    position:
      bandwidth_rad_s: 4.947425651224067
    attitude:
      bandwidth_rad_s: 7.138854545035883
    yaw:
      bandwidth_rad_s: 1.9811694362069283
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
      bandwidth_rad_s: 3.8649908391773007
    attitude:
      bandwidth_rad_s: 11.07874268547083
    yaw:
      bandwidth_rad_s: 5.535067746141402
  sliding:
    ks:
      position: 1.959176711016371
      attitude: 0.1887806759001519
      yaw: 7.136636205617713
    boundary_layer:
      position: 0.48190740541812455
      attitude: 2.319143421161887
      yaw: 0.21773022720031363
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
    window: 33
  gains:
    position:
      bandwidth_rad_s: 3.8347964176845166
    attitude:
      bandwidth_rad_s: 3.1082098659141755
    yaw:
      bandwidth_rad_s: 3.3524612493400694
  sliding:
    ks:
      position: 0.4524263042831206
      attitude: 22.857552614297543
      yaw: 0.20427972610717351
    boundary_layer:
      position: 0.9311826672890233
      attitude: 6.700373539329891
      yaw: 6.792164983186075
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
      bandwidth_rad_s: 4.391548477422667
    attitude:
      bandwidth_rad_s: 3.692774257793484
    yaw:
      bandwidth_rad_s: 4.693967786309399
  observer:
    bandwidth_rad_s:
      position: 6.953248536874486
      attitude: 36.343900061194766
      yaw: 9.026155924394008
tuning: null
