"""Right-hand sides of the full model, eqs. (1)-(10), and of the simplified model, eq. (19).

Scalar numba kernels over plain arrays (layout in :mod:`mfcbench.dynamics.indices`); no
allocation, so that one RK4 step costs a few hundred nanoseconds.

Conventions (paper, Section III): Z_E up, gravity -m g along Z_E; R = Rz(psi) Ry(theta) Rx(phi),
eq. (1); translation in R_E, rotation in R_B (eq. 4); S_pi = +1 for a clockwise rotor seen from
above, whose reaction torque on the body is +Z_B. The full model's attitude is a unit quaternion
(:mod:`mfcbench.dynamics.attitude`), the simplified model's the Euler angles of eq. (19).

Aerodynamic terms (docs/aerodynamics.md has each one's equation, source and units), per rotor i
at hub r_i = (x_i, y_i, 0) with hub airspeed v_i = R^T (v - wind) + w x r_i [m/s] in R_B:

- hub force (eq. 5)          H_i = -k_d Omega_i (v_ix, v_iy, 0)       [N]
- hub moment (eq. 6)         its moment about Z_B through r_i          [N m]
- axial drag                 A_i = -k_z Omega_i v_iz e3, moment r_i x A_i
- translational lift         L_i = +k_h (v_ix^2 + v_iy^2) e3, moment r_i x L_i
- blade flapping (eqs. 9-10) B_i = k_flap Omega_i (v_i x e3) = k_flap Omega_i (v_iy, -v_ix, 0):
  the disk tilts away from the relative wind (nose up in forward flight), whatever the spin
- advancing-blade rolling moment (BET C_R) S_pi k_r Omega_i (v_ix, v_iy, 0), spin-signed
- gyroscopic moments (eq. 8) and frame drag -1/2 rho C_D A |V| V (Bouabdallah 2007, eq. 3.21)
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import inline_leaf, kernel, leaf_kernel, piece
from .attitude import euler_to_rot, quat_derivative, quat_to_rot
from .indices import (
    D_FORCE,
    D_TORQUE,
    D_WIND,
    EFFECT_AXIAL_DRAG,
    EFFECT_FLAPPING,
    EFFECT_FRAME_DRAG,
    EFFECT_GYRO,
    EFFECT_HUB_FORCE,
    EFFECT_HUB_MOMENT,
    EFFECT_MOTOR,
    EFFECT_ROLLING_MOMENT,
    EFFECT_TRANSLATIONAL_LIFT,
    INPUT_DIRECT_U,
    MODEL_SIMPLIFIED,
    P_CDA_X,
    P_CDA_Y,
    P_CDA_Z,
    P_FLAGS,
    P_G,
    P_INPUT,
    P_IX,
    P_IY,
    P_IZ,
    P_JR,
    P_KFLAP,
    P_KH,
    P_KLIFT,
    P_KR,
    P_KZ,
    P_MASS,
    P_MODEL,
    P_NROT,
    P_OMEGA_MAX,
    P_OMEGA_MIN,
    P_RHO,
    P_TAU,
    R_B,
    R_D,
    R_PINV,
    R_SPIN,
    R_X,
    R_Y,
    X_ATT,
    X_OMEGA,
    X_QUAT,
    X_RATE,
    X_VEL,
)


@piece
def rotor_speed(src, wmin, wmax):
    """Omega_i [rad/s]: the motor state (or the command without motor lag) clipped to
    [Omega_min, Omega_max], as an ESC does (min(max(src, wmin), wmax), written as comparisons
    so that it stays branch-free inside the vectorised batch loop)."""
    lo = src if src >= wmin else wmin
    return lo if lo <= wmax else wmax


@piece
def motor_rate(cmd, w, wmin, wmax, tau):
    """First-order motor: Omega' = (clip(Omega_cmd) - Omega) / tau [rad/s^2]."""
    return (rotor_speed(cmd, wmin, wmax) - w) / tau


@piece
def body_airspeed(r00, r01, r02, r10, r11, r12, r20, r21, r22, vx, vy, vz, wx, wy, wz):
    """V_B = R^T (v - wind) [m/s], eq. (2) with the wind (v, wind in R_E)."""
    ax = vx - wx
    ay = vy - wy
    az = vz - wz
    return (
        r00 * ax + r10 * ay + r20 * az,
        r01 * ax + r11 * ay + r21 * az,
        r02 * ax + r12 * ay + r22 * az,
    )


@piece
def rotor_terms(acc, w, xi, yi, spin, b, d, vb, rates, coeffs, on):
    """Add rotor i's thrust, drag torque and aerodynamic terms to the accumulators.

    acc = (uz, uphi, utheta, upsi, sum S_pi Omega_i, fbx, fby, fbz, mxa, mya, mza): u = Theta
    Omega^2 of eqs. (12), (14)-(15), the body force of the aerodynamic terms [N] and their moment
    [N m] in R_B. w = Omega_i [rad/s]; hub (xi, yi, 0) [m], spin S_pi, b [N s^2], d [N m s^2];
    vb = V_B [m/s], rates = (p, q, r) [rad/s]; coeffs = (k_d, k_z, k_h, k_flap, k_r);
    on = 0/1 multipliers (hub force, hub moment, axial drag, translational lift, flapping,
    rolling moment): a switched-off term adds 0 * term, every other operation is the same."""
    uz, uphi, utheta, upsi, sso, fbx, fby, fbz, mxa, mya, mza = acc
    vbx, vby, vbz = vb
    pr, qr, rr = rates
    kh, kz, klift, kflap, kr = coeffs
    e_hf, e_hm, e_ax, e_lift, e_flap, e_roll = on
    w2 = w * w
    t = b * w2  # T_i = b Omega_i^2
    uz += t
    uphi += yi * t  # M_phi = sum l_i sin(a_i) T_i
    utheta -= xi * t  # M_theta = -sum l_i cos(a_i) T_i
    upsi += spin * d * w2  # Q = sum S_pi d Omega_i^2
    sso += spin * w
    # airspeed at hub i: V_B + w x r_i (r_i = (x_i, y_i, 0)) [m/s]
    vix = vbx - rr * yi
    viy = vby + rr * xi
    viz = vbz + pr * yi - qr * xi
    # H_i = k_d Omega_i v_i along the in-plane airspeed (BET, linear in mu), eq. (5)
    hxi = kh * w * vix
    hyi = kh * w * viy
    fbx -= e_hf * hxi
    fby -= e_hf * hyi
    # H = sum l_i s_ai H_xi - sum l_i c_ai H_yi, eq. (6)
    mza += e_hm * (yi * hxi - xi * hyi)
    # extra force along Z_B at hub i [N]: -k_z Omega_i v_z (RotorPy rotor_drag_matrix[2, 2])
    # and k_h |v_h|^2 (RotorPy k_h)
    fzi = 0.0 - e_ax * (kz * w * viz)
    fzi += e_lift * (klift * (vix * vix + viy * viy))
    fbz += fzi
    mxa += yi * fzi  # r_i x (0, 0, f_zi)
    mya -= xi * fzi
    # B_x = sum S_pi B_xi, B_y = sum S_pi B_yi (eq. 10, typo fixed), B_xi signed in the rotor's
    # own frame, so that S_pi B_i = k_flap Omega_i (v_i x e3) for either spin: the disk tilts
    # away from the relative wind (Mahony, Kumar, Corke 2012)
    mxa += e_flap * (kflap * w * viy)
    mya -= e_flap * (kflap * w * vix)
    # advancing-blade rolling moment S_pi k_r Omega_i v_i (BET C_R, Bouabdallah 2007): about
    # the airspeed, signed by the spin
    mxa += e_roll * (spin * kr * w * vix)
    mya += e_roll * (spin * kr * w * viy)
    return uz, uphi, utheta, upsi, sso, fbx, fby, fbz, mxa, mya, mza


@piece
def rigid_body(acc, rot, vb, rates, quat, fext, mext, inertia, m, g, jr, rho, cda, on):
    """Translational acceleration in R_E [m/s^2], q' and body angular acceleration
    [rad/s^2] of the full model, eqs. (4)-(8) with the attitude kinematics of a unit
    quaternion. acc from :func:`rotor_terms`; rot = R (row major), vb = V_B [m/s], fext [N]
    in R_E, mext [N m] in R_B, inertia (Ix, Iy, Iz) [kg m^2], m [kg], g [m/s^2], J_r
    [kg m^2], rho [kg/m^3], cda = C_D A per body axis [m^2]; on = 0/1 (gyroscopic, frame
    drag)."""
    uz, uphi, utheta, upsi, sso, fbx, fby, fbz, mxa, mya, mza = acc
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    vbx, vby, vbz = vb
    pr, qr, rr = rates
    qw, qx, qy, qz = quat
    ix, iy, iz = inertia
    e_gyro, e_drag = on
    fbz += uz
    mx = uphi + mxa
    my = utheta + mya
    mz = upsi + mza
    # G_x = J_r q sum S_pi Omega_i, G_y = -J_r p sum S_pi Omega_i, eq. (8)
    mx += e_gyro * (jr * qr * sso)
    my -= e_gyro * (jr * pr * sso)
    # fuselage drag -1/2 rho C_D A |V| V per body axis (Bouabdallah 2007, eq. 3.21)
    speed = math.sqrt(vbx * vbx + vby * vby + vbz * vbz)
    half_rho_v = 0.5 * rho * speed
    fbx -= e_drag * (half_rho_v * cda[0] * vbx)
    fby -= e_drag * (half_rho_v * cda[1] * vby)
    fbz -= e_drag * (half_rho_v * cda[2] * vbz)
    # m chi'' = R F_B - m g e3 + F_ext, eqs. (4)-(5)
    ax = (r00 * fbx + r01 * fby + r02 * fbz + fext[0]) / m
    ay = (r10 * fbx + r11 * fby + r12 * fbz + fext[1]) / m
    az = (r20 * fbx + r21 * fby + r22 * fbz + fext[2]) / m - g
    # attitude kinematics: q' = 1/2 q (x) (0, w) (replaces eq. 3, singular at +-pi/2)
    dqw, dqx, dqy, dqz = quat_derivative(qw, qx, qy, qz, pr, qr, rr)
    # I w' + w x I w = M_B, eq. (4)
    dp = ((iy - iz) * qr * rr + mx + mext[0]) / ix
    dq = ((iz - ix) * pr * rr + my + mext[1]) / iy
    dr = ((ix - iy) * pr * qr + mz + mext[2]) / iz
    return ax, ay, az, dqw, dqx, dqy, dqz, dp, dq, dr


@piece
def unit_quaternion(qw, qx, qy, qz):
    """q / |q|: the full model's quaternion after each RK4 step."""
    inv = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    return qw * inv, qx * inv, qy * inv, qz * inv


@piece
def effect_switch(flags, bit):
    """1.0 when effect ``bit`` is in the bit set ``flags``, else 0.0 (a multiplier)."""
    return 1.0 if (flags & bit) != 0 else 0.0


@leaf_kernel
def derivatives(x, p, rot, cmd, dist, omega, dx):
    """dx/dt for state x under held command ``cmd`` and disturbance ``dist``.

    omega (n,) is scratch, left holding the rotor speeds. One pass over the rotors gathers
    the inputs of eqs. (12)-(15) and every aerodynamic term (:func:`rotor_terms`),
    accumulated in scalars (array writes inside the loop defeat LLVM's alias analysis and cost
    a factor of ~2), then :func:`rigid_body`; the vectorised block step
    (:mod:`mfcbench.dynamics.block_rk4`) calls the same pieces. Rotor speed commands and motor
    states are clipped to [Omega_min, Omega_max], as an ESC does."""
    m = p[P_MASS]
    ix = p[P_IX]
    iy = p[P_IY]
    iz = p[P_IZ]
    g = p[P_G]
    n = int(p[P_NROT])
    flags = int(p[P_FLAGS])
    direct = int(p[P_INPUT]) == INPUT_DIRECT_U
    motor = (flags & EFFECT_MOTOR) != 0 and not direct
    full = int(p[P_MODEL]) != MODEL_SIMPLIFIED
    on = (
        effect_switch(flags, EFFECT_HUB_FORCE),
        effect_switch(flags, EFFECT_HUB_MOMENT),
        effect_switch(flags, EFFECT_AXIAL_DRAG),
        effect_switch(flags, EFFECT_TRANSLATIONAL_LIFT),
        effect_switch(flags, EFFECT_FLAPPING),
        effect_switch(flags, EFFECT_ROLLING_MOMENT),
    )
    coeffs = (p[P_KH], p[P_KZ], p[P_KLIFT], p[P_KFLAP], p[P_KR])
    wmin = p[P_OMEGA_MIN]
    wmax = p[P_OMEGA_MAX]

    pr = x[X_RATE]
    qr = x[X_RATE + 1]
    rr = x[X_RATE + 2]
    qw = x[X_QUAT]
    qx = x[X_QUAT + 1]
    qy = x[X_QUAT + 2]
    qz = x[X_QUAT + 3]
    if full:
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = quat_to_rot(qw, qx, qy, qz)
    else:
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = euler_to_rot(
            x[X_ATT], x[X_ATT + 1], x[X_ATT + 2]
        )
    vb = body_airspeed(
        r00,
        r01,
        r02,
        r10,
        r11,
        r12,
        r20,
        r21,
        r22,
        x[X_VEL],
        x[X_VEL + 1],
        x[X_VEL + 2],
        dist[D_WIND],
        dist[D_WIND + 1],
        dist[D_WIND + 2],
    )
    rates = (pr, qr, rr)
    acc = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for i in range(n):
        if direct:
            s = 0.0
            for k in range(4):
                s += rot[i, R_PINV + k] * cmd[k]
            w = math.sqrt(max(s, 0.0))
        elif motor:
            w = rotor_speed(x[X_OMEGA + i], wmin, wmax)
        else:
            w = rotor_speed(cmd[i], wmin, wmax)
        omega[i] = w
        acc = rotor_terms(
            acc,
            w,
            rot[i, R_X],
            rot[i, R_Y],
            rot[i, R_SPIN],
            rot[i, R_B],
            rot[i, R_D],
            vb,
            rates,
            coeffs,
            on,
        )
    uz, uphi, utheta, upsi, sso, fbx, fby, fbz, mxa, mya, mza = acc
    if direct:
        uz = cmd[0]
        uphi = cmd[1]
        utheta = cmd[2]
        upsi = cmd[3]

    for k in range(3):
        dx[k] = x[X_VEL + k]
    fext = (dist[D_FORCE], dist[D_FORCE + 1], dist[D_FORCE + 2])
    mext = (dist[D_TORQUE], dist[D_TORQUE + 1], dist[D_TORQUE + 2])

    if not full:
        # eq. (19): X_EUL holds the Euler angles, X_RATE the Euler rates (approximation 11)
        dx[3] = (uz * r02 + fext[0]) / m
        dx[4] = (uz * r12 + fext[1]) / m
        dx[5] = -g + (uz * r22 + fext[2]) / m
        dx[X_ATT] = pr
        dx[X_ATT + 1] = qr
        dx[X_ATT + 2] = rr
        dx[X_ATT + 3] = 0.0
        dx[X_RATE] = (iy - iz) / ix * qr * rr + (uphi + mext[0]) / ix
        dx[X_RATE + 1] = (iz - ix) / iy * pr * rr + (utheta + mext[1]) / iy
        dx[X_RATE + 2] = (ix - iy) / iz * pr * qr + (upsi + mext[2]) / iz
    else:
        d = rigid_body(
            (uz, uphi, utheta, upsi, sso, fbx, fby, fbz, mxa, mya, mza),
            (r00, r01, r02, r10, r11, r12, r20, r21, r22),
            vb,
            rates,
            (qw, qx, qy, qz),
            fext,
            mext,
            (ix, iy, iz),
            m,
            g,
            p[P_JR],
            p[P_RHO],
            (p[P_CDA_X], p[P_CDA_Y], p[P_CDA_Z]),
            (effect_switch(flags, EFFECT_GYRO), effect_switch(flags, EFFECT_FRAME_DRAG)),
        )
        for k in range(3):
            dx[X_VEL + k] = d[k]
        for k in range(4):
            dx[X_QUAT + k] = d[3 + k]
        for k in range(3):
            dx[X_RATE + k] = d[7 + k]

    # first-order motors: tau Omega' = Omega_cmd - Omega, Omega_cmd clipped as an ESC does
    nx = x.shape[0]
    for k in range(X_OMEGA, nx):
        dx[k] = 0.0
    if motor:
        tau = p[P_TAU]
        for i in range(n):
            dx[X_OMEGA + i] = motor_rate(cmd[i], x[X_OMEGA + i], wmin, wmax, tau)


@leaf_kernel
def project_state(x, p):
    """After an integration step: renormalise the full model's quaternion and keep the motor
    states within [Omega_min, Omega_max] (as RotorPy's Multirotor.step does)."""
    if int(p[P_MODEL]) != MODEL_SIMPLIFIED:
        qw = x[X_QUAT]
        qx = x[X_QUAT + 1]
        qy = x[X_QUAT + 2]
        qz = x[X_QUAT + 3]
        qw, qx, qy, qz = unit_quaternion(qw, qx, qy, qz)
        x[X_QUAT] = qw
        x[X_QUAT + 1] = qx
        x[X_QUAT + 2] = qy
        x[X_QUAT + 3] = qz
    flags = int(p[P_FLAGS])
    if (flags & EFFECT_MOTOR) != 0 and int(p[P_INPUT]) != INPUT_DIRECT_U:
        wmin = p[P_OMEGA_MIN]
        wmax = p[P_OMEGA_MAX]
        for i in range(int(p[P_NROT])):
            x[X_OMEGA + i] = rotor_speed(x[X_OMEGA + i], wmin, wmax)


@inline_leaf
def rk4_step(x, dt, p, rot, cmd, dist, k1, k2, k3, k4, xs, omega):
    """One classical RK4 step of length dt [s] with cmd and dist held (zero-order hold), in place,
    then :func:`project_state` (unit quaternion, motor speeds within their limits).

    k1..k4, xs: scratch (nx,); omega (n,): scratch left holding the last stage's rotor speeds.
    Separate 1-D arrays, no views: slicing inside the step loop costs
    reference-count traffic that halves the speed."""
    derivatives(x, p, rot, cmd, dist, omega, k1)
    rk4_from_k1(x, dt, p, rot, cmd, dist, k1, k2, k3, k4, xs, omega)


@leaf_kernel
def rk4_from_k1(x, dt, p, rot, cmd, dist, k1, k2, k3, k4, xs, omega):
    """:func:`rk4_step` after its first stage: k1 (nx,) already holds dx/dt at x under cmd and
    dist (e.g. computed for the accelerometer at this step), read only. Same arithmetic, so the
    step equals rk4_step bit for bit."""
    nx = x.shape[0]
    for k in range(nx):
        xs[k] = x[k] + 0.5 * dt * k1[k]
    derivatives(xs, p, rot, cmd, dist, omega, k2)
    for k in range(nx):
        xs[k] = x[k] + 0.5 * dt * k2[k]
    derivatives(xs, p, rot, cmd, dist, omega, k3)
    for k in range(nx):
        xs[k] = x[k] + dt * k3[k]
    derivatives(xs, p, rot, cmd, dist, omega, k4)
    for k in range(nx):
        x[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k])
    project_state(x, p)


@kernel
def simulate_open_loop(p, rot, x0, cmd, dist, dt, substeps, stride, out):
    """Integrate a batch of vehicles open loop.

    p (B, NP), rot (B, nmax, NRC), x0 (B, nx); cmd (B, K, nc) and dist (B, K, ND) are held for
    ``substeps`` RK4 steps of dt each (zero-order hold at the control period substeps * dt);
    every ``stride`` steps the state is written to out (B, K*substeps//stride + 1, nx)."""
    nb = x0.shape[0]
    nx = x0.shape[1]
    nk = cmd.shape[1]
    nc = cmd.shape[2]
    k1 = np.empty(nx)
    k2 = np.empty(nx)
    k3 = np.empty(nx)
    k4 = np.empty(nx)
    xs = np.empty(nx)
    x = np.empty(nx)
    pb = np.empty(p.shape[1])
    rb = np.empty((rot.shape[1], rot.shape[2]))
    cb = np.empty(nc)
    db = np.empty(dist.shape[2])
    for b in range(nb):
        pb[:] = p[b]
        rb[:, :] = rot[b]
        omega = np.empty(int(pb[P_NROT]))
        for k in range(nx):
            x[k] = x0[b, k]
            out[b, 0, k] = x[k]
        step = 0
        row = 1
        for j in range(nk):
            cb[:] = cmd[b, j]
            db[:] = dist[b, j]
            for _ in range(substeps):
                rk4_step(x, dt, pb, rb, cb, db, k1, k2, k3, k4, xs, omega)
                step += 1
                if step % stride == 0:
                    for k in range(nx):
                        out[b, row, k] = x[k]
                    row += 1
