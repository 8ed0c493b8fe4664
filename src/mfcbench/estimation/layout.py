"""Positions of each quantity in the arrays of the estimation stage (filters). XH_* and EST_* are
the staged loop's contract (the same values as mfcbench.sim.contracts; the filters write only
xhat[0:NXH] of the slots named here).

Per run the stage reads ``meas``, ``fresh``, ``stamp`` (:mod:`mfcbench.sensors.layout`) and writes
``xhat`` (NXH,), the only thing the controller sees of the vehicle. It keeps its parameters in
``ep`` (NEP,) (:func:`mfcbench.estimation.config.pack_estimator`), its state in ``es`` (NES,)
and its buffers in ``eb`` (NSENS, depth, EB_W) (depth from
:func:`mfcbench.estimation.config.buffer_depth`).
"""

# --- xhat (NXH,) ---------------------------------------------------------------------------------
XH_POS = 0  # position in R_E [m]
XH_VEL = 3  # velocity in R_E [m/s]
XH_EUL = 6  # phi, theta, psi [rad] (eq. 1)
XH_RATE = 9  # body rates p, q, r [rad/s]
XH_EUL_RATE = 12  # phi', theta', psi' [rad/s], eq. (3) at the estimate
NXH = 15

# --- estimator kinds -----------------------------------------------------------------------------
EST_IDEAL = 0  # the loop's ideal estimator (mfcbench.estimation.ideal); this stage does nothing
EST_COMPLEMENTARY = 1  # explicit complementary attitude filter + position/velocity Kalman filter
EST_EKF = 2  # 15-state error-state extended Kalman filter
EST_NAMES = ("ideal", "complementary", "ekf")

# --- parameters ep (NEP,) ------------------------------------------------------------------------
E_KIND = 0
E_DT = 1  # simulation step [s] (stamps [s] -> steps)
E_G = 2  # gravity [m/s^2]
E_LAG = 3  # fusion horizon lag [steps] = largest latency of the fused sensors
E_IMU_PERIOD = 4  # [steps]
E_USE_POS = 5  # 1.0: fuse the position sensor
E_USE_VEL = 6  # 1.0: fuse its velocity (GNSS)
E_USE_HDG = 7
E_USE_BARO = 8
E_R_POS = 9  # 3 measurement variances [m^2]
E_R_VEL = 12  # 3 [m^2/s^2]
E_R_HDG = 15  # [rad^2]
E_R_BARO = 16  # [m^2]
E_Q_GYRO = 17  # gyro white-noise density squared [rad^2/s]
E_Q_ACC = 18  # accelerometer white-noise density squared [m^2/s^3]
E_Q_BG = 19  # gyro bias random-walk density squared [rad^2/s^3]
E_Q_BA = 20  # accelerometer bias random-walk density squared [m^2/s^5]
E_P0 = 21  # 5 initial variances: position [m^2], velocity, attitude [rad^2], bg, ba
E_COV_EPOCHS = 26  # IMU samples per covariance propagation (EKF)
E_KP_ATT = 27  # complementary: accelerometer tilt gain k_P [1/s]
E_KI_ATT = 28  # complementary: gyro bias gain k_I [1/s^2]
E_K_HDG = 29  # complementary: heading gain [1/s]
E_KI_HDG = 30  # complementary: yaw-rate bias gain [1/s^2]
E_ACC_GATE = 31  # complementary: tilt correction only while | |f| - g | < gate * g
E_HDG_PERIOD = 32  # heading sample period [s] (complementary: discrete heading gain)
E_ACC_TAU = 33  # complementary: low-pass time constant of the acceleration compensation [s]
#   (0: none, the classical gravity-only reference)
NEP = 34

# --- state es (NES,) -----------------------------------------------------------------------------
ES_H_STEP = 0  # step of the fusion horizon
ES_OUT_STEP = 1  # step of the last IMU sample in the output (current-time) state
ES_LAST_IMU = 2  # step of the last delivered IMU sample
ES_NCOV = 3  # IMU samples accumulated since the last covariance propagation
ES_TCOV = 4  # their total time [s]
ES_GYRO = 5  # 3 last delivered gyro sample [rad/s]
# nominal state at the horizon: position, velocity (R_E), quaternion body->R_E (w, x, y, z),
# gyro bias, accelerometer bias (R_B)
ES_P = 8
ES_V = 11
ES_Q = 14
ES_BG = 18
ES_BA = 21
# output state (current time): position, velocity, quaternion
ES_OP = 24
ES_OV = 27
ES_OQ = 30
# EKF covariance of the error state [dp dv dtheta dbg dba] (15 x 15, row major), global
# attitude error (R_true = exp([dtheta]x) R_hat)
ES_COV = 34
NX_ERR = 15
# accumulated Jacobian blocks since the last covariance propagation
ES_ACC_A = 259  # 9: sum of -[R f]x T
ES_ACC_B = 268  # 9: sum of -R T
# complementary: per-axis position/velocity covariance (P_pp, P_pv, P_vv) x 3 axes
ES_KF = 277
ES_SCRATCH = 286  # 225 scratch for the covariance product
ES_ACOMP = 511  # complementary: 3 low-passed acceleration estimate in R_E [m/s^2]
ES_VPREV = 514  # complementary: 3 output velocity at the previous IMU sample [m/s]
ES_OUT_RESET = 517  # EKF: 1.0 when a fusion since the last output requires the output state to
#   restart from the horizon state
NES = 518

# --- buffers eb (NSENS, depth, EB_W): slot step % depth ----------------------------------------
# eb[S_IMU]: IMU samples (gyro 3, acc 3) keyed by their step; complementary: also the world
# acceleration a_w (3) used by its output state, in slots EB_VAL + 6.. (width permitting, see
# EB_W) and the yaw estimate; eb[S_POS], eb[S_HEADING], eb[S_BARO]: delivered samples waiting for
# the horizon, keyed by their stamp step.
EB_VALID = 0
EB_STEP = 1
EB_VAL = 2
EB_AW = 8  # complementary: 3 world acceleration [m/s^2] at the IMU sample
EB_YAW = 11  # complementary: yaw estimate at the IMU sample [rad]
EB_W = 12
