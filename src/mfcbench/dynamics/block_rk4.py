"""The RK4 step of a block of vehicles: the full model (eqs. 1-10), vehicles innermost.

The same physics as :func:`mfcbench.dynamics.model.derivatives` (the scalar pieces
``rotor_terms``, ``rigid_body``, ``body_airspeed``, ``motor_rate``, ``unit_quaternion``, which
LLVM inlines into both) and the same step as :func:`mfcbench.dynamics.model.rk4_step`, over the
block scratch of :mod:`mfcbench.dynamics.block_layout`, arranged so that the CPU computes 8
vehicles per instruction (AVX-512):

- the inner loops run over the block's lanes with no branch (effect switches are 0/1
  multipliers, padded rotor slots are masked with selects), so LLVM vectorises them;
- the rotor count and the block size are compile-time constants (one compiled step per
  (nr, vb), a closure over plain ints), so that the rotor loop unrolls (up to
  :data:`MAX_ROTORS` slots) and every row offset is a constant; the step runs without numba's
  reference counting (its scratch comes from the caller), so no call is left inside the vector
  loop;
- a vehicle's numbers do not depend on its lane (no reduction across lanes).

Every operation is the scalar kernel's, in the same order, without fast-math: the results
equal :func:`mfcbench.dynamics.model.rk4_step` bit for bit (up to the sign of zeros). Only the
full model with rotor-speed inputs runs here (eq. 19 and the direct-u shortcut stay in the
scalar kernel). Shared by the open-loop kernel (:mod:`mfcbench.dynamics.batch`) and the
vectorised closed loop (:mod:`mfcbench.sim.vector_loop`).
"""

from __future__ import annotations

import functools
from typing import Any

from .._jit import nested_leaf
from .attitude import quat_to_rot
from .block_layout import (
    BP_CDA,
    BP_DRAG,
    BP_G,
    BP_GYRO,
    BP_IX,
    BP_JR,
    BP_KH,
    BP_MASS,
    BP_MOTOR,
    BP_ON,
    BP_RHO,
    BP_TAU,
    BP_WMAX,
    BP_WMIN,
    BR_ACTIVE,
    BR_B,
    BR_D,
    BR_SPIN,
    BR_X,
    BR_Y,
    NBR,
    scratch_layout,
)
from .indices import D_FORCE, D_TORQUE, D_WIND, NX_BODY, X_OMEGA, X_QUAT, X_RATE, X_VEL
from .model import body_airspeed, motor_rate, rigid_body, rotor_speed, rotor_terms, unit_quaternion

__all__ = ["MAX_ROTORS", "make_rk4_block", "make_rk4_parts"]

MAX_ROTORS = 12  # rotor slots of the unrolled rotor loop of rk4_stage


@nested_leaf
def _rotor(s, vb, j, i, s_r, s_xs, s_c, acc, vbv, rates, coeffs, on, wmin, wmax, emot):
    """Rotor i of vehicle j added to the accumulators (:func:`rotor_terms`)."""
    r0 = (s_r + i * NBR) * vb + j
    state = s[(s_xs + X_OMEGA + i) * vb + j]
    command = s[(s_c + i) * vb + j]
    src = state if emot > 0.5 else command
    # a padded slot (active 0) turns at 0 rad/s, has b = d = x = y = spin = 0 and no
    # translational lift (the one term that does not scale with Omega): every term it adds is 0
    # (no branch); for a rotor, the multiplications by 1.0 change no bit
    active = s[r0 + BR_ACTIVE * vb]
    w = rotor_speed(src, wmin, wmax) * active
    kh, kz, klift, kflap, kr = coeffs
    return rotor_terms(
        acc,
        w,
        s[r0 + BR_X * vb],
        s[r0 + BR_Y * vb],
        s[r0 + BR_SPIN * vb],
        s[r0 + BR_B * vb],
        s[r0 + BR_D * vb],
        vbv,
        rates,
        (kh, kz, klift * active, kflap, kr),
        on,
    )


@nested_leaf
def _rk(s, vb, j, k, s_x, s_xs, s_ks, dxk, first, ck, cin):
    """RK4 bookkeeping of state row k of vehicle j: ks = k1 + 2 k2 + 2 k3 + k4 accumulated in
    rk4_step's order (ks = dx at the first stage), xs = x + cin dx."""
    ks = s[(s_ks + k) * vb + j]
    s[(s_ks + k) * vb + j] = dxk if first else ks + ck * dxk
    s[(s_xs + k) * vb + j] = s[(s_x + k) * vb + j] + cin * dxk


@functools.cache
def make_rk4_block(nr: int, vb: int) -> Any:
    """The RK4 step of a block of ``vb`` lanes with ``nr`` rotor slots (both compile-time
    constants), an ordinary call of its caller: ``rk4_block(s, dt)`` over the scratch of
    :func:`scratch_layout`. Shared by the open-loop kernel and the vectorised closed loop."""
    rk4_stage, rk4_finish = make_rk4_parts(nr, vb)

    @nested_leaf
    def rk4_block(s, dt):
        """One RK4 step of dt [s] for every lane of the block scratch ``s`` (rows of
        :func:`scratch_layout`), commands and disturbances held: rk4_step's arithmetic lane by
        lane, then the state projection; on return xs = x."""
        for st in range(4):
            rk4_stage(s, dt, st)
        rk4_finish(s, dt)

    return rk4_block


@functools.cache
def make_rk4_parts(nr: int, vb: int) -> tuple[Any, Any]:
    """The pieces of :func:`make_rk4_block`'s step (ordinary calls of their caller):
    ``rk4_stage(s, dt, st)``, stage st (0-3) of every lane (the right-hand side at xs: after
    stage 0, the ks rows hold k1 = dx/dt at x, as :func:`mfcbench.dynamics.model.derivatives`
    gives it, and xs = x + dt/2 k1), and ``rk4_finish(s, dt)``, the update of x, its projection
    and xs = x. The vectorised closed loop evaluates stage 0 first when it needs the
    accelerations (specific force, oracle) and goes on with stages 1-3 afterwards. One pair per
    (nr, vb) in a process (memoised): each compiled function is compiled once, whoever calls it."""
    nx = NX_BODY + nr
    s_x, s_xs, s_ks, s_p, s_r, s_c, s_d = scratch_layout(nr)

    @nested_leaf
    def rk4_stage(s, dt, st):
        """Stage st of rk4_step's arithmetic, lane by lane."""
        ck = 1.0 if st == 0 or st == 3 else 2.0
        cin = 0.5 * dt if st < 2 else dt
        for j in range(vb):
            # the right-hand side at xs for vehicle j, as in derivatives()
            qw = s[(s_xs + X_QUAT) * vb + j]
            qx = s[(s_xs + X_QUAT + 1) * vb + j]
            qy = s[(s_xs + X_QUAT + 2) * vb + j]
            qz = s[(s_xs + X_QUAT + 3) * vb + j]
            rot = quat_to_rot(qw, qx, qy, qz)
            vx = s[(s_xs + X_VEL) * vb + j]
            vy = s[(s_xs + X_VEL + 1) * vb + j]
            vz = s[(s_xs + X_VEL + 2) * vb + j]
            vbv = body_airspeed(
                rot[0],
                rot[1],
                rot[2],
                rot[3],
                rot[4],
                rot[5],
                rot[6],
                rot[7],
                rot[8],
                vx,
                vy,
                vz,
                s[(s_d + D_WIND) * vb + j],
                s[(s_d + D_WIND + 1) * vb + j],
                s[(s_d + D_WIND + 2) * vb + j],
            )
            rates = (
                s[(s_xs + X_RATE) * vb + j],
                s[(s_xs + X_RATE + 1) * vb + j],
                s[(s_xs + X_RATE + 2) * vb + j],
            )
            p0 = s_p * vb + j
            coeffs = (
                s[p0 + BP_KH * vb],
                s[p0 + (BP_KH + 1) * vb],
                s[p0 + (BP_KH + 2) * vb],
                s[p0 + (BP_KH + 3) * vb],
                s[p0 + (BP_KH + 4) * vb],
            )
            on = (
                s[p0 + BP_ON * vb],
                s[p0 + (BP_ON + 1) * vb],
                s[p0 + (BP_ON + 2) * vb],
                s[p0 + (BP_ON + 3) * vb],
                s[p0 + (BP_ON + 4) * vb],
                s[p0 + (BP_ON + 5) * vb],
            )
            wmin = s[p0 + BP_WMIN * vb]
            wmax = s[p0 + BP_WMAX * vb]
            emot = s[p0 + BP_MOTOR * vb]
            acc = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            # the rotor loop, unrolled for nr rotors (a constant)
            acc = _rotor(
                s,
                vb,
                j,
                0,
                s_r,
                s_xs,
                s_c,
                acc,
                vbv,
                rates,
                coeffs,
                on,
                wmin,
                wmax,
                emot,
            )
            if nr > 1:
                acc = _rotor(
                    s,
                    vb,
                    j,
                    1,
                    s_r,
                    s_xs,
                    s_c,
                    acc,
                    vbv,
                    rates,
                    coeffs,
                    on,
                    wmin,
                    wmax,
                    emot,
                )
            if nr > 2:
                acc = _rotor(
                    s,
                    vb,
                    j,
                    2,
                    s_r,
                    s_xs,
                    s_c,
                    acc,
                    vbv,
                    rates,
                    coeffs,
                    on,
                    wmin,
                    wmax,
                    emot,
                )
            if nr > 3:
                acc = _rotor(
                    s,
                    vb,
                    j,
                    3,
                    s_r,
                    s_xs,
                    s_c,
                    acc,
                    vbv,
                    rates,
                    coeffs,
                    on,
                    wmin,
                    wmax,
                    emot,
                )
            if nr > 4:
                acc = _rotor(
                    s,
                    vb,
                    j,
                    4,
                    s_r,
                    s_xs,
                    s_c,
                    acc,
                    vbv,
                    rates,
                    coeffs,
                    on,
                    wmin,
                    wmax,
                    emot,
                )
            if nr > 5:
                acc = _rotor(
                    s,
                    vb,
                    j,
                    5,
                    s_r,
                    s_xs,
                    s_c,
                    acc,
                    vbv,
                    rates,
                    coeffs,
                    on,
                    wmin,
                    wmax,
                    emot,
                )
            if nr > 6:
                acc = _rotor(
                    s,
                    vb,
                    j,
                    6,
                    s_r,
                    s_xs,
                    s_c,
                    acc,
                    vbv,
                    rates,
                    coeffs,
                    on,
                    wmin,
                    wmax,
                    emot,
                )
            if nr > 7:
                acc = _rotor(
                    s,
                    vb,
                    j,
                    7,
                    s_r,
                    s_xs,
                    s_c,
                    acc,
                    vbv,
                    rates,
                    coeffs,
                    on,
                    wmin,
                    wmax,
                    emot,
                )
            if nr > 8:
                acc = _rotor(
                    s,
                    vb,
                    j,
                    8,
                    s_r,
                    s_xs,
                    s_c,
                    acc,
                    vbv,
                    rates,
                    coeffs,
                    on,
                    wmin,
                    wmax,
                    emot,
                )
            if nr > 9:
                acc = _rotor(
                    s,
                    vb,
                    j,
                    9,
                    s_r,
                    s_xs,
                    s_c,
                    acc,
                    vbv,
                    rates,
                    coeffs,
                    on,
                    wmin,
                    wmax,
                    emot,
                )
            if nr > 10:
                acc = _rotor(
                    s,
                    vb,
                    j,
                    10,
                    s_r,
                    s_xs,
                    s_c,
                    acc,
                    vbv,
                    rates,
                    coeffs,
                    on,
                    wmin,
                    wmax,
                    emot,
                )
            if nr > 11:
                acc = _rotor(
                    s,
                    vb,
                    j,
                    11,
                    s_r,
                    s_xs,
                    s_c,
                    acc,
                    vbv,
                    rates,
                    coeffs,
                    on,
                    wmin,
                    wmax,
                    emot,
                )
            d = rigid_body(
                acc,
                rot,
                vbv,
                rates,
                (qw, qx, qy, qz),
                (
                    s[(s_d + D_FORCE) * vb + j],
                    s[(s_d + D_FORCE + 1) * vb + j],
                    s[(s_d + D_FORCE + 2) * vb + j],
                ),
                (
                    s[(s_d + D_TORQUE) * vb + j],
                    s[(s_d + D_TORQUE + 1) * vb + j],
                    s[(s_d + D_TORQUE + 2) * vb + j],
                ),
                (
                    s[p0 + BP_IX * vb],
                    s[p0 + (BP_IX + 1) * vb],
                    s[p0 + (BP_IX + 2) * vb],
                ),
                s[p0 + BP_MASS * vb],
                s[p0 + BP_G * vb],
                s[p0 + BP_JR * vb],
                s[p0 + BP_RHO * vb],
                (
                    s[p0 + BP_CDA * vb],
                    s[p0 + (BP_CDA + 1) * vb],
                    s[p0 + (BP_CDA + 2) * vb],
                ),
                (s[p0 + BP_GYRO * vb], s[p0 + BP_DRAG * vb]),
            )
            first = st == 0
            _rk(s, vb, j, 0, s_x, s_xs, s_ks, vx, first, ck, cin)
            _rk(s, vb, j, 1, s_x, s_xs, s_ks, vy, first, ck, cin)
            _rk(s, vb, j, 2, s_x, s_xs, s_ks, vz, first, ck, cin)
            _rk(s, vb, j, 3, s_x, s_xs, s_ks, d[0], first, ck, cin)
            _rk(s, vb, j, 4, s_x, s_xs, s_ks, d[1], first, ck, cin)
            _rk(s, vb, j, 5, s_x, s_xs, s_ks, d[2], first, ck, cin)
            _rk(s, vb, j, 6, s_x, s_xs, s_ks, d[3], first, ck, cin)
            _rk(s, vb, j, 7, s_x, s_xs, s_ks, d[4], first, ck, cin)
            _rk(s, vb, j, 8, s_x, s_xs, s_ks, d[5], first, ck, cin)
            _rk(s, vb, j, 9, s_x, s_xs, s_ks, d[6], first, ck, cin)
            _rk(s, vb, j, 10, s_x, s_xs, s_ks, d[7], first, ck, cin)
            _rk(s, vb, j, 11, s_x, s_xs, s_ks, d[8], first, ck, cin)
            _rk(s, vb, j, 12, s_x, s_xs, s_ks, d[9], first, ck, cin)
            tau = s[p0 + BP_TAU * vb]
            for i in range(nr):
                k = X_OMEGA + i
                xo = s[(s_xs + k) * vb + j]
                dw = motor_rate(s[(s_c + i) * vb + j], xo, wmin, wmax, tau)
                # 0/1: the motor model is on and slot i holds a rotor
                dw = dw * (emot * s[(s_r + i * NBR + BR_ACTIVE) * vb + j])
                _rk(s, vb, j, k, s_x, s_xs, s_ks, dw, first, ck, cin)

    @nested_leaf
    def rk4_finish(s, dt):
        """x + dt/6 (k1 + 2 k2 + 2 k3 + k4), the projection, xs = x."""
        # x + dt/6 (k1 + 2 k2 + 2 k3 + k4), then project_state: unit quaternion,
        # motor states within [Omega_min, Omega_max]; xs = x for the next step
        c6 = dt / 6.0
        for j in range(vb):
            for k in range(nx):
                s[(s_x + k) * vb + j] = s[(s_x + k) * vb + j] + c6 * s[(s_ks + k) * vb + j]
            q = unit_quaternion(
                s[(s_x + X_QUAT) * vb + j],
                s[(s_x + X_QUAT + 1) * vb + j],
                s[(s_x + X_QUAT + 2) * vb + j],
                s[(s_x + X_QUAT + 3) * vb + j],
            )
            s[(s_x + X_QUAT) * vb + j] = q[0]
            s[(s_x + X_QUAT + 1) * vb + j] = q[1]
            s[(s_x + X_QUAT + 2) * vb + j] = q[2]
            s[(s_x + X_QUAT + 3) * vb + j] = q[3]
            motor = s[(s_p + BP_MOTOR) * vb + j]
            wmin = s[(s_p + BP_WMIN) * vb + j]
            wmax = s[(s_p + BP_WMAX) * vb + j]
            for i in range(nr):
                w = s[(s_x + X_OMEGA + i) * vb + j]
                live = motor * s[(s_r + i * NBR + BR_ACTIVE) * vb + j]
                lim = rotor_speed(w, wmin, wmax)
                s[(s_x + X_OMEGA + i) * vb + j] = lim if live > 0.5 else w
            for k in range(nx):
                s[(s_xs + k) * vb + j] = s[(s_x + k) * vb + j]

    return rk4_stage, rk4_finish
