"""The mixer Theta of eq. (18) and the allocation u -> rotor speeds with saturation.

Eqs. (14)-(15): u = Theta Sigma with Sigma_i = Omega_i^2 and, for rotor i with effectiveness e_i
(1 healthy, 0 failed), the columns

    Theta[:, i] = e_i * (b_i, b_i l_i sin a_i, -b_i l_i cos a_i, d_i S_pi)

(u_z [N], u_phi [N m], u_theta [N m], u_psi [N m]). Allocation uses the minimum-norm
pseudo-inverse Theta^+; the null space of Theta (redundant layouts: hexa, octo, or after a
rotor failure) first moves every Omega_i^2 within its limits without changing u (one pass along
each null direction, exact for a one-dimensional null space). When u itself is not reachable,
yaw is given up first (documented in README):

0. u_psi scaled towards zero by the largest factor in [0, 1] that is reachable;
   redundant layouts then accept any yaw torque that keeps thrust, roll and pitch exact
   (moving along Theta^+ e_psi: e.g. the alternating hexa after a rotor loss);
1. otherwise thrust u_z, clipped to what the rotors can give with the thrust-only pattern;
2. roll and pitch (u_phi, u_theta), scaled together by the largest factor in [0, 1] that keeps
   every Omega_i^2 within [Omega_min^2, Omega_max^2] (direction of the moment kept; bisection,
   each trial moved along the null space);
3. yaw with what is left.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._jit import inline_leaf, leaf_kernel
from ..sim.contracts import LEVEL_U
from .geometry import Airframe

__all__ = ["AllocationError", "Mixer", "allocate_into", "allocation_stage", "mixer_matrix"]

#: Largest condition number of the row-normalised mixer accepted (PX4's near-singular pitfall).
MAX_CONDITION = 1.0e4


class AllocationError(ValueError):
    """The layout cannot produce the four independent inputs (u_z, u_phi, u_theta, u_psi)."""


def mixer_matrix(
    airframe: Airframe, effectiveness: NDArray[np.float64] | None = None
) -> NDArray[np.float64]:
    """Theta of eq. (18), 4 x n, with the third row's minus sign of eq. (15)."""
    n = airframe.n_rotors
    eff = np.ones(n) if effectiveness is None else np.asarray(effectiveness, dtype=float)
    theta = np.empty((4, n))
    for i, r in enumerate(airframe.rotors):
        b, d = airframe.rotor_b(i), airframe.rotor_d(i)
        theta[0, i] = b
        theta[1, i] = b * r.arm_m * np.sin(r.angle_rad)
        theta[2, i] = -b * r.arm_m * np.cos(r.angle_rad)
        theta[3, i] = d * r.spin
    return theta * eff[None, :]


def check_mixer(theta: NDArray[np.float64], what: str = "layout") -> float:
    """Rank and conditioning of Theta with its rows normalised (units removed).

    Returns the condition number; raises AllocationError with the lost input(s) named."""
    norms = np.linalg.norm(theta, axis=1)
    names = ("thrust u_z", "roll u_phi", "pitch u_theta", "yaw u_psi")
    if np.any(norms == 0):
        lost = ", ".join(n for n, x in zip(names, norms, strict=True) if x == 0)
        raise AllocationError(f"{what} cannot produce {lost}: its mixer row is zero")
    scaled = theta / norms[:, None]
    sv = np.linalg.svd(scaled, compute_uv=False)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    if np.linalg.matrix_rank(scaled, tol=1e-9) < 4 or cond > MAX_CONDITION:
        # the direction of the smallest singular value says which inputs are coupled
        _, _, vt = np.linalg.svd(scaled.T)
        weak = np.abs(vt[-1])
        coupled = ", ".join(n for n, w in zip(names, weak, strict=True) if w > 0.2)
        raise AllocationError(
            f"{what} cannot produce the four inputs independently: the mixer has rank "
            f"{np.linalg.matrix_rank(scaled, tol=1e-9)} (condition {cond:.3g}); "
            f"dependent inputs: {coupled}"
        )
    return cond


@inline_leaf
def _max_step(base, direction, lo, hi):
    """Largest k in [0, 1] with lo <= base + k direction <= hi (0 if base is infeasible)."""
    k = 1.0
    for i in range(base.shape[0]):
        v = base[i] + direction[i]
        if v > hi[i] and direction[i] > 0.0:
            k = min(k, max(0.0, (hi[i] - base[i]) / direction[i]))
        elif v < lo[i] and direction[i] < 0.0:
            k = min(k, max(0.0, (lo[i] - base[i]) / direction[i]))
    return k


@leaf_kernel
def _repair(base, null, lo, hi):
    """Move ``base`` along each null direction (one pass) towards the box [lo, hi]: the closest
    point to the current one on that line (exact for a one-dimensional null space). Returns
    True when the result is within the limits."""
    n = base.shape[0]
    for j in range(null.shape[1]):
        zlo = -1e300
        zhi = 1e300
        for i in range(n):
            c = null[i, j]
            if c > 1e-12:
                zlo = max(zlo, (lo[i] - base[i]) / c)
                zhi = min(zhi, (hi[i] - base[i]) / c)
            elif c < -1e-12:
                zlo = max(zlo, (hi[i] - base[i]) / c)
                zhi = min(zhi, (lo[i] - base[i]) / c)
        if zlo <= zhi:
            z = min(max(0.0, zlo), zhi)
            for i in range(n):
                base[i] += z * null[i, j]
    for i in range(n):
        if base[i] < lo[i] - 1e-9 * hi[i] or base[i] > hi[i] * (1 + 1e-12):
            return False
    return True


@leaf_kernel
def allocate_into(u, pinv, null, null3, lo, hi, work, omega):
    """Rotor speeds omega [rad/s] for the inputs u (4,) as described in the module docstring.

    pinv: Theta^+ (n, 4); null: basis of the null space of Theta (n, k); null3: directions
    that change u_psi alone (null space, Theta^+ e_psi, null space again); lo, hi: bounds on Omega^2
    (n,); work: scratch (4, n)."""
    n = pinv.shape[0]
    base = work[0]
    dirn = work[1]
    trial = work[2]
    best = work[3]
    # 0. exact solution, repaired along the null space (u unchanged)
    for i in range(n):
        base[i] = pinv[i, 0] * u[0] + pinv[i, 1] * u[1] + pinv[i, 2] * u[2] + pinv[i, 3] * u[3]
    ok = _repair(base, null, lo, hi)
    if not ok:
        # 0b. yaw scaled towards zero: the largest k in [0, 1] (bisection)
        for i in range(n):
            dirn[i] = pinv[i, 3] * u[3]
            trial[i] = base[i] - dirn[i]
        found = False
        if _repair(trial, null, lo, hi):
            found = True
            for i in range(n):
                best[i] = trial[i]
            k_lo = 0.0
            k_hi = 1.0
            for _ in range(30):
                k = 0.5 * (k_lo + k_hi)
                for i in range(n):
                    trial[i] = pinv[i, 0] * u[0] + pinv[i, 1] * u[1] + pinv[i, 2] * u[2]
                    trial[i] += k * dirn[i]
                if _repair(trial, null, lo, hi):
                    k_lo = k
                    for i in range(n):
                        best[i] = trial[i]
                else:
                    k_hi = k
        if found:
            ok = True
            for i in range(n):
                base[i] = best[i]
    redundant = False  # a non-zero null direction (the kernel pads with zero columns)
    for j in range(null.shape[1]):
        for i in range(n):
            if null[i, j] != 0.0:
                redundant = True
    if not ok and redundant:
        # 0c. redundant layouts (hexa, octo, after a failure): accept whatever yaw torque keeps
        # thrust, roll and pitch exact (e.g. the PNPNPN hexa after a rotor loss)
        for i in range(n):
            base[i] = pinv[i, 0] * u[0] + pinv[i, 1] * u[1] + pinv[i, 2] * u[2]
        ok = _repair(base, null3, lo, hi)
    if ok:
        for i in range(n):
            omega[i] = np.sqrt(min(max(base[i], lo[i]), hi[i]))
        return
    # 1. thrust: clip u_z into the range the thrust-only pattern allows
    uz_lo = 0.0
    uz_hi = 1e300
    for i in range(n):
        c = pinv[i, 0]
        if c > 0.0:
            uz_lo = max(uz_lo, lo[i] / c)
            uz_hi = min(uz_hi, hi[i] / c)
    uz = min(max(u[0], uz_lo), uz_hi)
    for i in range(n):
        base[i] = pinv[i, 0] * uz
    # 2. roll and pitch together: the largest k in [0, 1] for which base + k dirn can be brought
    # within the limits along the null space (bisection, 30 halvings), yaw left at zero
    for i in range(n):
        dirn[i] = pinv[i, 1] * u[1] + pinv[i, 2] * u[2]
    for i in range(n):
        best[i] = base[i]
    _repair(best, null, lo, hi)
    k_lo = 0.0
    k_hi = 1.0
    k = 1.0
    for _ in range(30):
        for i in range(n):
            trial[i] = base[i] + k * dirn[i]
        if _repair(trial, null, lo, hi):
            k_lo = k
            for i in range(n):
                best[i] = trial[i]
            if k == 1.0:
                break
        else:
            k_hi = k
        k = 0.5 * (k_lo + k_hi)
    for i in range(n):
        base[i] = best[i]
    # 3. yaw last
    for i in range(n):
        dirn[i] = pinv[i, 3] * u[3]
    k = _max_step(base, dirn, lo, hi)
    for i in range(n):
        s = base[i] + k * dirn[i]
        s = min(max(s, lo[i]), hi[i])
        omega[i] = np.sqrt(s)


class Mixer:
    """Theta, its pseudo-inverse and the saturating allocation for one airframe.

    ``sigma_lo``, ``sigma_hi`` (n,) bound Omega_i^2 by the airframe's [Omega_min, Omega_max]
    (the ESC's range: Omega_min > 0 is an idle speed, e.g. 75 rad/s on the F450).

    ``effectiveness`` (n,) in [0, 1] models a weakened (0 < e < 1) or failed (e = 0) rotor;
    the allocation is then recomputed on the remaining rotors (re-allocation), and refused
    with :class:`AllocationError` when they cannot produce the four inputs.
    """

    def __init__(self, airframe: Airframe, effectiveness: NDArray[np.float64] | None = None):
        n = airframe.n_rotors
        self.airframe = airframe
        self.effectiveness = (
            np.ones(n) if effectiveness is None else np.asarray(effectiveness, dtype=float)
        )
        if (
            self.effectiveness.shape != (n,)
            or np.any(self.effectiveness < 0)
            or np.any(self.effectiveness > 1)
        ):
            raise ValueError(f"effectiveness must be {n} values in [0, 1]")
        self.theta = mixer_matrix(airframe, self.effectiveness)
        what = f"airframe {airframe.name!r}"
        if np.any(self.effectiveness < 1):
            what += " with rotor effectiveness " + ", ".join(f"{e:g}" for e in self.effectiveness)
        self.condition = check_mixer(self.theta, what)
        self.pinv = np.linalg.pinv(self.theta)
        active = np.flatnonzero(self.effectiveness > 0)
        _, sv, vt = np.linalg.svd(self.theta[:, active])
        basis = vt[int(np.sum(sv > 1e-12 * sv[0])) :].T
        self.null = np.zeros((n, basis.shape[1]))
        self.null[active] = basis
        # giving up yaw = moving along Theta^+ e_psi (changes u_psi only), after the null space
        yaw = self.pinv[:, 3] / np.linalg.norm(self.pinv[:, 3])
        self.null3 = np.column_stack([self.null, yaw, self.null])
        # bounds on Sigma_i = Omega_i^2: the ESC keeps a running rotor within
        # [Omega_min, Omega_max]; a failed rotor (e_i = 0) produces nothing whatever its
        # speed, so its lower bound is 0 (Theta^+ gives it 0, which must count as feasible)
        self.sigma_lo = np.where(self.effectiveness > 0, airframe.omega_min_rad_s**2, 0.0)
        self.sigma_hi = np.full(n, airframe.omega_max_rad_s**2)
        self._work = np.empty((4, n))

    def inputs(self, omega_rad_s: NDArray[np.float64]) -> NDArray[np.float64]:
        """u = Theta Omega^2, eqs. (14)-(15)."""
        return self.theta @ (np.asarray(omega_rad_s, dtype=float) ** 2)

    def allocate(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """Rotor speeds [rad/s] for u = (u_z, u_phi, u_theta, u_psi), saturated by priority."""
        out = np.empty(self.airframe.n_rotors)
        allocate_into(
            np.asarray(u, dtype=float),
            self.pinv,
            self.null,
            self.null3,
            self.sigma_lo,
            self.sigma_hi,
            self._work,
            out,
        )
        return out


@inline_leaf
def allocation_stage(level, cmd, pinv, null, null3, theta, lo, hi, work, omega_cmd, u_applied):
    """The allocation stage of the closed loop: a command at ``level`` -> omega_cmd (nmax,)
    [rad/s] and the inputs it delivers on the nominal mixer, u_applied = Theta omega_cmd^2
    (eqs. 14-15). Returns True when u_applied differs from the requested u (saturation).

    LEVEL_U (1): cmd[0:4] = u through :func:`allocate_into`. LEVEL_ROTOR_SPEEDS (0): cmd[0:n]
    = Omega_i passed through, clipped to sqrt([lo, hi]). (LEVEL_THRUST_ATTITUDE is turned into
    LEVEL_U by the shipped inner loop before this stage.) Rotors beyond n get 0."""
    n = pinv.shape[0]
    nmax = omega_cmd.shape[0]
    if level == LEVEL_U:
        allocate_into(cmd, pinv, null, null3, lo, hi, work, omega_cmd)
    else:
        for i in range(nmax):
            w = cmd[i] if i < n else 0.0
            omega_cmd[i] = min(max(w, np.sqrt(lo[i])), np.sqrt(hi[i]))
    saturated = False
    for k in range(4):
        ua = 0.0
        for i in range(nmax):
            ua += theta[k, i] * omega_cmd[i] * omega_cmd[i]
        if level == LEVEL_U and abs(ua - cmd[k]) > 1e-6 * (abs(cmd[k]) + 1e-3 * (k == 0) + 1e-6):
            saturated = True
        u_applied[k] = ua
    if level != LEVEL_U:
        for i in range(n):
            if cmd[i] != omega_cmd[i]:
                saturated = True
    return saturated
