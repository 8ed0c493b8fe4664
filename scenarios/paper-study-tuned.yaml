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
    samples: 4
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
      bandwidth_rad_s: 4.340539054790782
    attitude:
      bandwidth_rad_s: 6.641179309086122
    yaw:
      bandwidth_rad_s: 15.229742654603792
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
    window: 23
  gains:
    position:
      bandwidth_rad_s: 4.068869638877467
    attitude:
      bandwidth_rad_s: 3.4578808511486083
    yaw:
      bandwidth_rad_s: 4.67570618298853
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
      bandwidth_rad_s: 3.728942554331805
    attitude:
      bandwidth_rad_s: 10.973771194055718
    yaw:
      bandwidth_rad_s: 6.991810537683197
  sliding:
    ks:
      position: 0.7721143709589687
      attitude: 0.2770237565732409
      yaw: 0.2495203046679011
    boundary_layer:
      position: 0.17790847476595908
      attitude: 1.0132172134273674
      yaw: 1.483884347476248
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
      bandwidth_rad_s: 4.879289306955862
    attitude:
      bandwidth_rad_s: 8.093576787114168
    yaw:
      bandwidth_rad_s: 3.603537223721443
  observer:
    bandwidth_rad_s:
      position: 11.657737598218477
      attitude: 36.013826804704095
      yaw: 40.01340767697226
tuning: null
