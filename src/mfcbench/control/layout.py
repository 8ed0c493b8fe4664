"""Positions of each quantity in the controller arrays that the closed-loop kernel takes.

Six SISO channels (eq. 22), in this order: x, y, z, phi, theta, psi. Each run has one gain
matrix ``gains`` (6, NG) and one option vector ``opts`` (NO,).
"""

CH_X, CH_Y, CH_Z, CH_PHI, CH_THETA, CH_PSI = 0, 1, 2, 3, 4, 5
N_CHANNELS = 6
CHANNEL_NAMES = ("x", "y", "z", "phi", "theta", "psi")

# controller kinds (one kind for every channel of a vehicle)
KIND_PID = 0  # PID with gravity and reference-acceleration feed-forward (baseline)
KIND_IPID = 1  # classical MFC, eqs. (23)-(27)
KIND_RMFC = 2  # revisited MFC, eqs. (29)-(33)
KIND_SMC = 3  # sliding mode on the nominal model, boundary layer
KIND_SMC_MFC = 4  # R-MFC + sliding-mode auxiliary term (docs/theory.md)
KIND_ADRC = 5  # linear ESO-based ADRC (Gao 2003)
KIND_NAMES = ("pid", "ipid", "rmfc", "smc", "smc_mfc", "adrc")

# estimators of y'' for the MFC family
DIFF_FINITE = 0  # first difference of the measured rate, first-order low-pass filtered
DIFF_ALGEBRAIC = 1  # Fliess-Join windowed algebraic estimator, Simpson quadrature
DIFF_EXACT = 2  # oracle: true acceleration at the sample instant (verification only)
DIFF_NAMES = ("finite_difference", "algebraic", "exact")

# --- gains (6, NG) ----------------------------------------------------------------------------
G_KP = 0  # K_P [1/s^2]
G_KI = 1  # K_I [1/s^3]
G_KD = 2  # K_D [1/s]
G_KS = 3  # sliding gain K_s [channel acceleration units]
G_PHI = 4  # boundary layer Phi [units of s]
G_ILIM = 5  # |integral of e| limit (anti-windup) [units of y s]
G_DIFF = 6  # estimator code DIFF_*
G_FILTER_TAU = 7  # finite-difference low-pass time constant [s]
G_ESO = 8  # 8 values: ADRC reduced-order observer Ad (2x2, row major), Bv (2), By (2)
G_ALPHA = 16  # iPID's constant input gain alpha of eq. (23) [channel acceleration per input]
NG = 17

# --- options (NO,) -------------------------------------------------------------------------------
O_KIND = 0
O_CTRL_STEPS = 1  # simulation steps per controller sample (dt_c = steps * dt)
O_TILT_MAX = 2  # outer-loop limit on |phi_r|, |theta_r| [rad]
O_THRUST_MIN = 3  # u_z limits [N]
O_THRUST_MAX = 4
O_WINDOW = 5  # algebraic estimator window in samples (odd, >= 3)
O_REF_FILTER_TAU = 6  # low-pass time constant for the derivatives of phi_r, theta_r [s]
O_MASS = 7  # nominal model the controller believes (eq. 19)
O_IX = 8
O_IY = 9
O_IZ = 10
O_G = 11
O_LEVEL_OUT = 12  # level of the cascade's output: LEVEL_U, or LEVEL_THRUST_ATTITUDE (outer loop
# only; the loop then runs the shipped inner loop, control.cascade.attitude_stage)
O_LAG_P = 13  # input the MFC estimators believe acted: nominal motor over one controller period,
O_LAG_C = 14  # p = exp(-T / tau_m), c = (tau_m / T)(1 - p); both 0: the commanded input
NO = 15

# --- per-channel controller state (6, NCS) -------------------------------------------------------
S_INT = 0  # integral of e
S_INT2 = 1  # double integral of e (sliding variable of SMC / SMC-MFC)
S_U_PREV = 2  # previous channel input u_q
S_BETA_PREV = 3  # previous beta_q
S_FBAR_PREV = 4  # previous Fbar_q
S_F_FILT = 5  # low-pass filtered F_hat (finite-difference estimator)
S_YD_PREV = 6  # previous measured y'
S_FHAT = 7  # last estimate F_hat (iPID) or F_hat_delta (R-MFC, SMC-MFC), or z3 (ADRC)
S_SLIDE = 8  # last sliding variable s
S_Z1 = 9  # ESO: copy of the measured output (the reduced-order ESO estimates y' and F)
S_Z2 = 10
S_Z3 = 11
S_REF_PREV = 12  # previous reference (phi_r, theta_r numerical derivatives)
S_REF_D = 13  # filtered reference rate
S_REF_DD = 14  # filtered reference acceleration
S_FD_FILT = 15  # low-pass filtered F_hat_delta
S_STARTED = 16  # 0 before the first sample
S_U_MEAS = 17  # x, y: virtual input of the measured attitude at the last sample
S_U_LAG = 18  # z, phi, theta, psi: nominal motor's delivered input at the last sample
NCS = 19
