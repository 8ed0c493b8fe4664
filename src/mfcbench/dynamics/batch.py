"""Vectorised open-loop integration of a batch of vehicles: the full model (eqs. 1-10) with RK4.

The same physics as :func:`mfcbench.dynamics.model.derivatives` (the scalar pieces
``rotor_terms``, ``rigid_body``, ``body_airspeed``, ``motor_rate``, ``unit_quaternion``, which
LLVM inlines into both), arranged so that the CPU computes 8 vehicles per instruction (AVX-512):

- structure of arrays, vehicles innermost: parameters ``pb`` (NBP, B), rotor table ``rb``
  (nmax, NBR, B), state ``x`` (NX, B) with NX = 13 + nmax, commands ``cmd`` (K, nmax, B),
  disturbances ``dist`` (K, ND, B), recorded states ``out`` (rows, NX, B);
- the batch is cut into blocks of :data:`BLOCK` vehicles; each block is copied into one
  scratch array of fixed shape (rows, BLOCK) that stays in the L1/L2 cache for every step,
  and its inner loops run over the block's vehicles with no branch (effect switches are 0/1
  multipliers, padded rotor slots and lanes are masked with selects), so LLVM vectorises them;
- the rotor count is a compile-time constant (one compiled kernel per nmax, a closure over
  plain ints, cached on disk), so that the rotor loops unroll, every row offset is a constant
  and LLVM can prove that the rows do not overlap; the kernel runs without numba's reference
  counting (its scratch comes from the caller), so no call is left inside the vector loop.
- runs of blocks go to threads of this process (the kernel releases the GIL); a vehicle's
  numbers do not depend on its block, its lane, the batch size or the thread count (no
  reduction across vehicles).

Every operation is the scalar kernel's, in the same order, without fast-math: the results
equal :func:`mfcbench.dynamics.model.rk4_step` bit for bit (up to the sign of zeros).
Only the full model with rotor-speed inputs runs here (eq. 19 and the direct-u shortcut stay
in the scalar kernel).
"""

from __future__ import annotations

import functools
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from .._jit import cache_closure, nested_leaf
from .attitude import quat_to_rot
from .indices import (
    D_FORCE,
    D_TORQUE,
    D_WIND,
    ND,
    NX_BODY,
    X_OMEGA,
    X_QUAT,
    X_RATE,
    X_VEL,
)
from .model import body_airspeed, motor_rate, rigid_body, rotor_speed, rotor_terms, unit_quaternion

__all__ = [
    "BLOCK",
    "NBP",
    "NBR",
    "batch_kernel",
    "make_rk4_block",
    "make_rk4_parts",
    "scratch_layout",
]

# --- parameter rows pb[k, b] ------------------------------------------------------------------
BP_MASS = 0  # m [kg]
BP_IX = 1  # Ix, Iy, Iz [kg m^2] in rows 1-3
BP_JR = 4  # rotor inertia J_r [kg m^2]
BP_G = 5  # gravity [m/s^2]
BP_TAU = 6  # motor time constant [s] (any value > 0 when the motor model is off)
BP_KH = 7  # k_d, k_z, k_h, k_flap, k_r in rows 7-11 (units in indices.py)
BP_CDA = 12  # C_D A along X_B, Y_B, Z_B [m^2] in rows 12-14
BP_RHO = 15  # air density [kg/m^3]
BP_WMIN = 16  # Omega_min [rad/s]
BP_WMAX = 17  # Omega_max [rad/s]
BP_ON = 18  # 0/1: hub force, hub moment, axial drag, translational lift, flapping, rolling
BP_GYRO = 24  # 0/1 gyroscopic moment (eq. 8)
BP_DRAG = 25  # 0/1 frame drag
BP_MOTOR = 26  # 0/1 first-order motor
NBP = 27

# --- rotor table rb[i, k, b] -------------------------------------------------------------------
BR_X = 0  # hub x_i, y_i [m]
BR_Y = 1
BR_SPIN = 2  # S_pi
BR_B = 3  # e_i b_i [N s^2]
BR_D = 4  # e_i d_i [N m s^2]
BR_ACTIVE = 5  # 1 for a rotor, 0 for a padded slot (rotor i >= n of this vehicle)
NBR = 6

BLOCK = 16  # vehicles per block: 16 x 115-170 rows x 8 B = 15-22 kB of scratch, in L1
# (measured on the 2-core Xeon: 16 beats 8, 32 and 64)
MAX_ROTORS = 12

# no reference counting (numba's NRT): nothing here allocates, and NRT's calls inside the vehicle
# loop would stop LLVM from vectorising it (as in mfcbench._jit.leaf_kernel)
_LEAF: dict[str, Any] = {"cache": True, "error_model": "numpy", "nogil": True, "_nrt": False}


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


def _scratch_rows(nr: int) -> int:
    """Rows of a block's scratch: x, xs, ks (13 + nr each), parameters, rotor table, commands,
    disturbances."""
    return 3 * (NX_BODY + nr) + NBP + nr * NBR + nr + ND


def scratch_layout(nr: int) -> tuple[int, int, int, int, int, int, int]:
    """First rows (s_x, s_xs, s_ks, s_p, s_r, s_c, s_d) of a block's scratch for ``nr`` rotor
    slots: state x, RK4 stage state xs, k1 + 2 k2 + 2 k3 + k4, parameters (BP_* rows), rotor
    table (rotor i column c at s_r + i NBR + c), commands Omega_cmd,i [rad/s], disturbances
    (indices.D_* rows). Row r of lane j is s[r vb + j] (vb lanes)."""
    nx = NX_BODY + nr
    s_p = 3 * nx
    s_r = s_p + NBP
    s_c = s_r + nr * NBR
    s_d = s_c + nr
    assert s_d + ND == _scratch_rows(nr)
    return 0, nx, 2 * nx, s_p, s_r, s_c, s_d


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


def _make(nr: int) -> Any:
    """The batch kernel for vehicles with at most ``nr`` rotors (nr a compile-time constant)."""
    vb = BLOCK
    nx = NX_BODY + nr
    s_x, s_xs, _, s_p, s_r, s_c, s_d = scratch_layout(nr)
    rk4_block = make_rk4_block(nr, vb)

    @numba.njit(**_LEAF)
    def blocks(pb, rb, x, cmd, dist, dt, substeps, stride, out, first, last, s):
        """Integrate the vehicles of blocks first .. last - 1 (block c: vehicles c BLOCK ..
        c BLOCK + BLOCK - 1; lanes past the batch repeat its last vehicle, not written back)."""
        nb = x.shape[1]
        # s (ns vb,): the block's scratch, row r of vehicle j at r vb + j
        for blk in range(first, last):
            j0 = blk * vb
            nj = min(vb, nb - j0)
            for j in range(vb):
                b = min(j0 + j, nb - 1)
                for k in range(nx):
                    s[(s_x + k) * vb + j] = x[k, b]
                    s[(s_xs + k) * vb + j] = x[k, b]
                for k in range(NBP):
                    s[(s_p + k) * vb + j] = pb[k, b]
                for i in range(nr):
                    for k in range(NBR):
                        s[(s_r + i * NBR + k) * vb + j] = rb[i, k, b]
            for j in range(nj):
                for k in range(nx):
                    out[0, k, j0 + j] = s[(s_x + k) * vb + j]
            n = 0
            row = 1
            for kk in range(cmd.shape[0]):
                for j in range(vb):
                    b = min(j0 + j, nb - 1)
                    for i in range(nr):
                        s[(s_c + i) * vb + j] = cmd[kk, i, b]
                    for k in range(ND):
                        s[(s_d + k) * vb + j] = dist[kk, k, b]
                for _ in range(substeps):
                    rk4_block(s, dt)
                    n += 1
                    if n % stride == 0:
                        for j in range(nj):
                            for k in range(nx):
                                out[row, k, j0 + j] = s[(s_x + k) * vb + j]
                        row += 1
            for j in range(nj):
                for k in range(nx):
                    x[k, j0 + j] = s[(s_x + k) * vb + j]

    return blocks


class BatchKernel:
    """The compiled batch integrator for rotor tables of ``nr`` slots (see :func:`batch_kernel`)."""

    def __init__(self, nr: int) -> None:
        self.nr = nr
        # keyed on the closure's code, not on numba's per-process pickle of it
        self.blocks = cache_closure(_make(nr))
        self.scratch_rows = _scratch_rows(nr)

    def __call__(
        self,
        pb: NDArray[np.float64],
        rb: NDArray[np.float64],
        x: NDArray[np.float64],
        cmd: NDArray[np.float64],
        dist: NDArray[np.float64],
        dt: float,
        substeps: int,
        stride: int,
        out: NDArray[np.float64],
        threads: int | None = None,
    ) -> None:
        """Integrate x (13 + nr, B) in place over K = cmd.shape[0] command rows, each held
        ``substeps`` RK4 steps of dt [s]; x0 and every ``stride``-th state go to out
        (1 + K substeps / stride, 13 + nr, B). The blocks are shared out in contiguous runs
        among ``threads`` threads (default: numba.get_num_threads()); the kernel releases the
        GIL, so they run in parallel in this process."""
        nblocks = (x.shape[1] + BLOCK - 1) // BLOCK
        nt = max(1, min(threads or numba.get_num_threads(), nblocks))
        args = (pb, rb, x, cmd, dist, float(dt), int(substeps), int(stride), out)
        cuts = [nblocks * t // nt for t in range(nt + 1)]

        def work(t: int) -> None:
            scratch = np.empty(self.scratch_rows * BLOCK)
            self.blocks(*args, cuts[t], cuts[t + 1], scratch)

        if nt == 1:
            work(0)
            return
        with ThreadPoolExecutor(nt) as pool:
            list(pool.map(work, range(nt)))


_CACHE: dict[int, BatchKernel] = {}


def batch_kernel(nr: int) -> BatchKernel:
    """The batch integrator for rotor tables of ``nr`` slots (compiled once per nr and cached
    on disk): ``kernel(pb, rb, x, cmd, dist, dt, substeps, stride, out, threads=None)``."""
    if not 1 <= nr <= MAX_ROTORS:
        raise ValueError(f"the batch kernel takes 1 to {MAX_ROTORS} rotors (got {nr})")
    if nr not in _CACHE:
        _CACHE[nr] = BatchKernel(nr)
    return _CACHE[nr]
