# yaml-language-server: $schema=../schema/scenario.schema.json
# The paper study with a controller from outside mfcbench: the geometric tracking controller on
# SE(3) (Lee, Leok, McClamroch, CDC 2010), the package examples/mfcbench-se3, installed with
#   pip install -e examples/mfcbench-se3
# and found through its entry point `se3` (mfcbench controllers). Everything else is
# paper-study.yaml: the same vehicle, reference, cases, and the built-in laws on the gains the
# tuning rule derives from the airframe (docs/tuning.md). The SE(3) law is a PD on position and
# attitude, so it is stated in the built-in laws' terms: a double pole at -w per axis (k = w^2,
# k_d = 2 w per unit mass or inertia), starting at the bandwidths the rule derives for PID on
# this F450 (position 1.8, attitude 9, yaw 4.5 rad/s); the same controller period of 5 ms.
#
# Every controller, SE3 included, is tuned by the one procedure of paper-study.yaml (the same
# tuning block: objective, budget, population, training cases, samples and seeds; SE3's three
# bandwidths searched within the built-in laws' bandwidth bounds): `make tune
# STUDY=plugin-se3` writes plugin-se3-tuned.yaml, which `make study STUDY=plugin-se3` flies:
# the verdict on 100 held-out samples (seed 12, the tuning trained on seed 11) of the two
# realistic-sensing training cases, as scenarios/fair-verdict.yaml judges the paper study.
extends: paper-study.yaml
name: "F450 quadrotor: the paper's controllers and SE(3) geometric control (plug-in)"

x-estimator: &estimator {kind: algebraic, window: 21}

controllers:
  - {name: PID, kind: pid, dt_s: 0.005}
  - {name: iPID, kind: ipid, dt_s: 0.005, estimator: *estimator}
  - {name: R-MFC, kind: rmfc, dt_s: 0.005, estimator: *estimator}
  - {name: SMC, kind: smc, dt_s: 0.005}
  - {name: SMC-MFC, kind: smc_mfc, dt_s: 0.005, estimator: *estimator}
  - {name: ADRC, kind: adrc, dt_s: 0.005}
  - name: SE3
    kind: plugin
    entry: se3
    dt_s: 0.005
    params:  # k = w^2, k_d = 2 w: position 3.24 1/s^2, 3.6 1/s; roll, pitch 81, 18; yaw 20.25, 9
      bandwidth_rad_s: {position: 1.8, attitude: 9.0, yaw: 4.5}

# paper-study.yaml's tuning block (a top-level key replaces the base's: repeated here), the
# held-out set of scenarios/fair-verdict.yaml: its two cases, 100 samples, seed 12
tuning:
  objective:
    metric: pos3d.rmse_ss
    penalties: [{metric: run.saturation_fraction, weight: 0.01}]
    aggregate: geomean
  budget: 96
  population: 12
  train: {cases: [mocap EKF uncertain, GNSS outdoor uncertain], samples: 4, seed: 11}
  holdout: {cases: [mocap EKF uncertain, GNSS outdoor uncertain], samples: 100, seed: 12}
  seed: 0
