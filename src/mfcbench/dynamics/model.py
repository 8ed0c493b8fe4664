"""Right-hand sides of the full model, eqs. (1)-(10), and of the simplified model, eq. (19).

Scalar numba kernels over plain arrays (layout in :mod:`mfcbench.dynamics.indices`); no
allocation, so that one RK4 step costs a few hundred nanoseconds.

Conventions (paper, Section III): Z_E up, gravity -m g along Z_E; R = Rz(psi) Ry(theta) Rx(phi),
eq. (1); translation in R_E, rotation in R_B (eq. 4); S_pi = +1 for a clockwise rotor seen from
above, whose reaction torque on the body is +Z_B.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from .indices import (
    D_FORCE,
    D_TORQUE,
    D_WIND,
    EFFECT_FLAPPING,
    EFFECT_FRAME_DRAG,
    EFFECT_GYRO,
    EFFECT_HUB_FORCE,
    EFFECT_HUB_MOMENT,
    EFFECT_MOTOR,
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
    P_KH,
    P_KR,
    P_MASS,
    P_MODEL,
    P_NROT,
    P_OMEGA_MAX,
    P_RHO,
    P_TAU,
    R_B,
    R_D,
    R_PINV,
    R_SPIN,
    R_X,
    R_Y,
    X_OMEGA,
)


@kernel
def derivatives(x, p, rot, cmd, dist, omega, dx):
    """dx/dt for state x under held command ``cmd`` and disturbance ``dist``.

    omega (n,) is scratch, left holding the rotor speeds. One pass over the rotors gathers
    the inputs of eqs. (12)-(15) and every aerodynamic term, accumulated in scalars (array
    writes inside the loop defeat LLVM's alias analysis and cost a factor of ~2)."""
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
    hub_force = (flags & EFFECT_HUB_FORCE) != 0
    hub_moment = (flags & EFFECT_HUB_MOMENT) != 0
    flapping = (flags & EFFECT_FLAPPING) != 0
    wmax = p[P_OMEGA_MAX]

    phi = x[6]
    theta = x[7]
    psi = x[8]
    pr = x[9]
    qr = x[10]
    rr = x[11]
    sph = math.sin(phi)
    cph = math.cos(phi)
    sth = math.sin(theta)
    cth = math.cos(theta)
    sps = math.sin(psi)
    cps = math.cos(psi)
    # R = Rz(psi) Ry(theta) Rx(phi), eq. (1)
    r00 = cps * cth
    r01 = cps * sth * sph - sps * cph
    r02 = cps * sth * cph + sps * sph
    r10 = sps * cth
    r11 = sps * sth * sph + cps * cph
    r12 = sps * sth * cph - cps * sph
    r20 = -sth
    r21 = cth * sph
    r22 = cth * cph

    # airspeed in R_B: V_B = R^T (v - wind), eq. (2) with the wind
    ax = x[3] - dist[D_WIND]
    ay = x[4] - dist[D_WIND + 1]
    az = x[5] - dist[D_WIND + 2]
    vbx = r00 * ax + r10 * ay + r20 * az
    vby = r01 * ax + r11 * ay + r21 * az
    vbz = r02 * ax + r12 * ay + r22 * az

    kh = p[P_KH]
    kr = p[P_KR]
    uz = 0.0  # u = Theta Omega^2, eqs. (12), (14)-(15)
    uphi = 0.0
    utheta = 0.0
    upsi = 0.0
    fbx = 0.0  # hub forces, eq. (5)
    fby = 0.0
    mxa = 0.0  # flapping, eqs. (9)-(10)
    mya = 0.0
    mza = 0.0  # hub moment, eq. (6)
    sum_spin_omega = 0.0
    for i in range(n):
        if direct:
            s = 0.0
            for k in range(4):
                s += rot[i, R_PINV + k] * cmd[k]
            w = math.sqrt(max(s, 0.0))
        elif motor:
            w = max(x[X_OMEGA + i], 0.0)
        else:
            w = min(max(cmd[i], 0.0), wmax)
        omega[i] = w
        spin = rot[i, R_SPIN]
        xi = rot[i, R_X]
        yi = rot[i, R_Y]
        w2 = w * w
        t = rot[i, R_B] * w2  # T_i = b Omega_i^2
        uz += t
        uphi += yi * t  # M_phi = sum l_i sin(a_i) T_i
        utheta -= xi * t  # M_theta = -sum l_i cos(a_i) T_i
        upsi += spin * rot[i, R_D] * w2  # Q = sum S_pi d Omega_i^2
        sum_spin_omega += spin * w
        if full:
            # in-plane airspeed at hub i: V_B + w x r_i (r_i = (x_i, y_i, 0))
            vix = vbx - rr * yi
            viy = vby + rr * xi
            # H_i = k_h Omega_i v_i along the airspeed (BET, linear in mu), eq. (5)
            hxi = kh * w * vix
            hyi = kh * w * viy
            if hub_force:
                fbx -= hxi
                fby -= hyi
            if hub_moment:
                # H = sum l_i s_ai H_xi - sum l_i c_ai H_yi, eq. (6)
                mza += yi * hxi - xi * hyi
            if flapping:
                # B_x = sum S_pi B_xi, B_y = sum S_pi B_yi (eq. 10, typo fixed): advancing-blade
                # rolling moment k_r Omega_i v_i, its sign set by the spin
                mxa += spin * kr * w * vix
                mya += spin * kr * w * viy
    if direct:
        uz = cmd[0]
        uphi = cmd[1]
        utheta = cmd[2]
        upsi = cmd[3]

    for k in range(3):
        dx[k] = x[3 + k]
    fx_e = dist[D_FORCE]
    fy_e = dist[D_FORCE + 1]
    fz_e = dist[D_FORCE + 2]

    if not full:
        # eq. (19): state 9..11 holds the Euler rates (approximation 11)
        dx[3] = (uz * r02 + fx_e) / m
        dx[4] = (uz * r12 + fy_e) / m
        dx[5] = -g + (uz * r22 + fz_e) / m
        dx[6] = pr
        dx[7] = qr
        dx[8] = rr
        dx[9] = (iy - iz) / ix * qr * rr + (uphi + dist[D_TORQUE]) / ix
        dx[10] = (iz - ix) / iy * pr * rr + (utheta + dist[D_TORQUE + 1]) / iy
        dx[11] = (ix - iy) / iz * pr * qr + (upsi + dist[D_TORQUE + 2]) / iz
    else:
        fbz = uz
        mx = uphi + mxa
        my = utheta + mya
        mz = upsi + mza
        if flags & EFFECT_GYRO:
            # G_x = J_r q sum S_pi Omega_i, G_y = -J_r p sum S_pi Omega_i, eq. (8)
            mx += p[P_JR] * qr * sum_spin_omega
            my -= p[P_JR] * pr * sum_spin_omega
        if flags & EFFECT_FRAME_DRAG:
            # fuselage drag -1/2 rho C_D A |V| V per body axis (Bouabdallah 2007, eq. 3.21)
            speed = math.sqrt(vbx * vbx + vby * vby + vbz * vbz)
            half_rho_v = 0.5 * p[P_RHO] * speed
            fbx -= half_rho_v * p[P_CDA_X] * vbx
            fby -= half_rho_v * p[P_CDA_Y] * vby
            fbz -= half_rho_v * p[P_CDA_Z] * vbz
        # m chi'' = R F_B - m g e3 + F_ext, eqs. (4)-(5)
        dx[3] = (r00 * fbx + r01 * fby + r02 * fbz + fx_e) / m
        dx[4] = (r10 * fbx + r11 * fby + r12 * fbz + fy_e) / m
        dx[5] = (r20 * fbx + r21 * fby + r22 * fbz + fz_e) / m - g
        # Euler-rate kinematics, eq. (3)
        tth = sth / cth
        dx[6] = pr + sph * tth * qr + cph * tth * rr
        dx[7] = cph * qr - sph * rr
        dx[8] = (sph * qr + cph * rr) / cth
        # I w' + w x I w = M_B, eq. (4)
        dx[9] = ((iy - iz) * qr * rr + mx + dist[D_TORQUE]) / ix
        dx[10] = ((iz - ix) * pr * rr + my + dist[D_TORQUE + 1]) / iy
        dx[11] = ((ix - iy) * pr * qr + mz + dist[D_TORQUE + 2]) / iz

    # first-order motors: tau Omega' = Omega_cmd - Omega
    nx = x.shape[0]
    for k in range(X_OMEGA, nx):
        dx[k] = 0.0
    if motor:
        tau = p[P_TAU]
        for i in range(n):
            target = min(max(cmd[i], 0.0), wmax)
            dx[X_OMEGA + i] = (target - x[X_OMEGA + i]) / tau


@kernel
def rk4_step(x, dt, p, rot, cmd, dist, k1, k2, k3, k4, xs, omega):
    """One classical RK4 step of length dt [s] with cmd and dist held (zero-order hold), in place.

    k1..k4, xs: scratch (nx,); omega (n,): scratch left holding the last stage's rotor speeds.
    Separate 1-D arrays, no views: slicing inside the step loop costs
    reference-count traffic that halves the speed."""
    nx = x.shape[0]
    derivatives(x, p, rot, cmd, dist, omega, k1)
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
