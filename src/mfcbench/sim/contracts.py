"""Index constants of every array the closed-loop stages exchange (one place).

The closed loop (:mod:`mfcbench.sim.loop`) is a chain of compiled stages that talk only through
these arrays, per run and per simulation step k (t = k dt)::

    plant       x (nx,)                          -> truth (NT,), rotor (nmax,)   every step
    sensors     truth, t                         -> meas (NMEAS,), fresh, stamp  (NSENS,)
    estimator   meas, fresh, stamp               -> xhat (NXH,)                  every step
    controller  xhat, ref row, nominal, u_prev   -> cmd (NCMD,), level, diag     controller rate
                (both read and extend trig_memo (NTM,): the functions of angles already computed)
    allocation  cmd (level)                      -> omega_cmd (nmax,), u_applied (4,)
    actuators   omega_cmd                        -> omega_in (nmax,)  (delay, clip)
    plant RK4   x, omega_in, dist                -> x
    metrics     truth, ref row, diag, xhat       -> metric accumulators (NM,)    every step
    history     truth, ref, diag, u, est error   -> history rows (NH_FIXED + nmax)

Units: SI throughout (m, m/s, rad, rad/s, N, N m, s). R_E is the Earth frame (Z up), R_B the body
frame; Euler angles are eq. (1)'s X-Y-Z Tait-Bryan angles (R = Rz(psi) Ry(theta) Rx(phi)).
Numba treats these module integers as compile-time constants.
"""

from __future__ import annotations

# --- truth (NT,): written by the plant stage only ---------------------------------------------
T_POS = 0  # position in R_E [m]
T_VEL = 3  # velocity in R_E [m/s]
T_EUL = 6  # phi, theta, psi [rad], eq. (1)
T_RATE = 9  # body rates p, q, r [rad/s] (eq. 19 model: the Euler rates, approximation 11)
T_EUL_RATE = 12  # phi', theta', psi' [rad/s], eq. (3); the vectorised loop refreshes them after a
# step only under NEED_EUL_RATE or NEED_ACC (its only reader: the oracle's Euler accelerations)
T_SPF = 15  # specific force in R_B [m/s^2] = R^T (a + g e3); filled on request (NEED_SPF)
T_ACC = 18  # acceleration in R_E [m/s^2]; filled on request (NEED_ACC, oracle only)
T_EUL_ACC = 21  # phi'', theta'', psi'' [rad/s^2]; filled on request (NEED_ACC, oracle only)
T_POWER = 24  # mechanical rotor power sum Q_i Omega_i [W]
NT = 25

# what the plant stage fills beyond position, velocity, attitude, rates and power (bit set)
NEED_EUL_RATE = 1  # a stage reads truth[T_EUL_RATE] after each step
NEED_SPF = 2
NEED_ACC = 4

# --- meas (NMEAS,): written by the sensor stage ----------------------------------------------
M_IDEAL = 0  # 12 values: truth[0:12] + Gaussian noise + bias (disturbances.noise model)
M_GYRO = 12  # body rates [rad/s]
M_ACC = 15  # specific force in R_B [m/s^2]
M_POS = 18  # position in R_E [m] (motion capture or GNSS)
M_GNSS_VEL = 21  # velocity in R_E [m/s] (GNSS only)
M_YAW = 24  # heading [rad] (magnetometer or motion-capture yaw)
M_BARO = 25  # altitude [m]
NMEAS = 26

# --- fresh (NSENS,), stamp (NSENS,): one slot per sensor group --------------------------------
# fresh[s] = 1.0 when a sample of that sensor was delivered at this step; stamp[s] = its time of
# validity [s] (delivery time minus latency). The ideal measurement counts as S_POS.
S_IMU = 0
S_POS = 1
S_HEADING = 2
S_BARO = 3
NSENS = 4

# --- xhat (NXH,): written by the estimator, the only view of the vehicle the controller has ---
XH_POS = 0  # position in R_E [m]
XH_VEL = 3  # velocity in R_E [m/s]
XH_EUL = 6  # phi, theta, psi [rad]
XH_RATE = 9  # body rates [rad/s]
XH_EUL_RATE = 12  # Euler rates [rad/s], eq. (3) at the estimate
XH_ACC = 15  # oracle acceleration in R_E [m/s^2] (the "exact" differentiator only, else 0)
XH_EUL_ACC = 18  # oracle Euler accelerations [rad/s^2] (idem)
NXH = 21

# --- trig_memo (NTM,): sines and cosines computed once, each entry with the angle it is of --------
# Entry (angle, cos angle, sin angle or NaN) [rad, -, -]; an empty entry has a NaN angle. The
# ideal estimate leaves eq. (3)'s functions of its attitude here and the cascade reads them for
# beta_z (eq. 20) and eq. (21), which keeps the reference yaw's. An entry only ever holds a
# value and a function of it, so a reader that finds its angle there gets the very bits it would
# compute (angles.memo_cos, angles.memo_sincos); reset to empty at every run start.
TM_PHI = 0  # phi of the estimate: cos, sin
TM_THETA = 3  # theta of the estimate: cos (sin NaN: eq. 3 needs its tangent)
TM_PSI_R = 6  # the reference yaw psi_r of eq. (21): cos, sin
NTM = 9

# --- estimator kinds --------------------------------------------------------------------------
EST_IDEAL = 0  # meas[M_IDEAL] as the estimate (today's behaviour)
EST_COMPLEMENTARY = 1  # attitude complementary filter + position/velocity Kalman filter
EST_EKF = 2  # extended Kalman filter
EST_NAMES = ("ideal", "complementary", "ekf")

# --- controller stage --------------------------------------------------------------------------
# cmd (NCMD = max(4, nmax)) and the level it is expressed at
LEVEL_ROTOR_SPEEDS = 0  # cmd[0:n] = Omega_i [rad/s]
LEVEL_U = 1  # cmd[0:4] = u_z [N], u_phi, u_theta, u_psi [N m]
LEVEL_THRUST_ATTITUDE = 2  # cmd[0:4] = thrust [N], phi_r, theta_r, psi_r [rad]
LEVEL_NAMES = ("rotor_speeds", "u", "thrust_attitude")

# controller families: the dispatch point of the controller stage
CTRL_CASCADE = 0  # the built-in laws in the Fig. 6 cascade (control/cascade.py)
CTRL_PLUGIN = 1  # a controller plug-in (control/plugin.py): its compiled step fills cmd

# diag (NDIAG,): what a controller reports besides its command (metrics and history read it)
DG_PHI_R = 0  # inner-loop roll reference [rad] (tracking error phi_r - phi)
DG_THETA_R = 1  # inner-loop pitch reference [rad]
DG_THRUST_CLIPPED = 2  # 1.0 when the thrust request was clipped at this sample
DG_FHAT = 3  # 6 channel estimates (F_hat, F_hat_delta or the ESO's z3), x y z phi theta psi
DG_SLIDE = 9  # 6 sliding variables
NDIAG = 15


def ncmd(nmax: int) -> int:
    """Length of the command vector for airframes of up to nmax rotors."""
    return max(4, nmax)


# --- run parameters lim (NL,) ----------------------------------------------------------------
L_DT = 0  # simulation step [s]
L_NSTEPS = 1
L_HIST_STRIDE = 2
L_DIV_ANGLE = 3  # divergence when |phi| or |theta| exceeds this [rad]
L_DIV_POS = 4  # divergence when the 3-D position error exceeds this [m]
L_T_FAULT = 5  # time of the rotor fault [s] (1e300: none)
L_REALLOC = 6  # 1: the allocation switches to the fault mixer at the fault
L_CTRL_STEPS = 7  # simulation steps per controller sample
L_CTRL_FAMILY = 8  # CTRL_*
L_COMPUTE_STEPS = 9  # controller computation delay [steps] (latency.compute_s / dt)
L_ACTUATOR_STEPS = 10  # actuator command delay [steps] (latency.actuator_s / dt)
L_EST_KIND = 11  # EST_*
L_IDEAL_STEPS = 12  # steps between ideal measurements (the controller period, as always)
L_SMALL_ANGLE = 13  # 1: the estimate takes Euler rates = body rates (eq. 19, approximation 11)
L_NEED = 14  # NEED_* bit set for the plant stage
L_SPF_STEPS = 15  # steps between specific-force evaluations for the IMU (0: never)
L_RING_DEPTH = 16  # slots of the sensor delay lines (sensors.config.ring_depth)
L_EB_DEPTH = 17  # slots of the estimator buffers (estimation.config.buffer_depth)
L_PLUG_LEVEL = 18  # CTRL_PLUGIN: the level of the plug-in's cmd (LEVEL_*)
L_PLUG_NCMD = 19  # CTRL_PLUGIN: the entries of cmd it must write (4, or n rotors)
NL = 20

# --- time-history columns (written every history stride) -------------------------------------
H_T = 0
H_POS = 1
H_VEL = 4
H_EUL = 7
H_RATE = 10
H_REF_POS = 13
H_REF_YAW = 16
H_PHI_R = 17
H_THETA_R = 18
H_U = 19  # 4 inputs u_z, u_phi, u_theta, u_psi (as applied)
H_POWER = 23  # sum Q_i Omega_i [W]
H_ENERGY = 24  # running rotor energy [J]
H_FHAT = 25  # 6 channel estimates (F_hat, F_hat_delta or z3)
H_SLIDE = 31  # 6 sliding variables
H_EST = 37  # estimation error xhat - truth: x, y, z [m], vx, vy, vz [m/s], attitude angle [rad]
H_OMEGA = 44  # rotor speeds (n slots)
NH_FIXED = 44

HISTORY_FIXED_COLUMNS = (
    *("t", "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r"),
    *("x_ref", "y_ref", "z_ref", "psi_ref", "phi_ref", "theta_ref"),
    *("u_z", "u_phi", "u_theta", "u_psi", "power_w", "energy_j"),
    *(f"fhat_{c}" for c in ("x", "y", "z", "phi", "theta", "psi")),
    *(f"s_{c}" for c in ("x", "y", "z", "phi", "theta", "psi")),
    *(f"est_err_{c}" for c in ("x", "y", "z", "vx", "vy", "vz", "att")),
)
assert len(HISTORY_FIXED_COLUMNS) == NH_FIXED
