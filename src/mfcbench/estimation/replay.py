"""Sensors and estimator over a given truth trajectory, outside the closed loop (tests,
notebooks): the same stage kernels the closed loop calls, one step at a time.

Truth rows follow :mod:`mfcbench.sensors.layout` (T_POS .. T_SPF, NT columns); build them from
any motion with :func:`truth_from_motion` (analytic, or a :func:`mfcbench.simulate` result).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._jit import kernel
from ..airframe.geometry import GRAVITY
from ..sensors import layout as SL
from ..sensors.config import SensorSuite, pack_sensors, ring_depth
from ..sensors.rng import RNG_W, rng_seed
from ..sensors.stage import sensors_init, sensors_step
from . import layout as EL
from .config import EstimatorConfig, buffer_depth, pack_estimator
from .stage import estimator_init, estimator_step

__all__ = ["Replay", "replay", "truth_from_motion"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Replay:
    """Per step k (t = k dt): meas (T, NMEAS), fresh (T, NSENS), stamp (T, NSENS),
    xhat (T, NXH); state: the estimator's es (NES,) after the last step."""

    t: FloatArray
    meas: FloatArray
    fresh: FloatArray
    stamp: FloatArray
    xhat: FloatArray
    state: FloatArray


@kernel
def replay_kernel(
    truth, dt, seed, sp, ep, depth_s, depth_e, xinit, o_meas, o_fresh, o_stamp, o_xhat, o_es
):
    rng = np.zeros(RNG_W, dtype=np.uint32)
    rng_seed(rng, seed)  # the run's own MT19937, seeded as the closed loop seeds it
    ss = np.zeros(SL.NSS)
    ring = np.zeros((SL.NSENS, depth_s, SL.RING_W))
    es = np.zeros(EL.NES)
    eb = np.zeros((SL.NSENS, depth_e, EL.EB_W))
    meas = np.zeros(SL.NMEAS)
    fresh = np.zeros(SL.NSENS)
    stamp = np.zeros(SL.NSENS)
    xhat = np.zeros(EL.NXH)
    sensors_init(sp, ss, ring, meas, fresh, stamp, rng)
    estimator_init(ep, es, eb, xinit, xhat)
    for k in range(truth.shape[0]):
        sensors_step(k, k * dt, truth[k], sp, ss, ring, meas, fresh, stamp, rng)
        estimator_step(k, meas, fresh, stamp, ep, es, eb, xhat, True)
        o_meas[k] = meas
        o_fresh[k] = fresh
        o_stamp[k] = stamp
        o_xhat[k] = xhat
    o_es[:] = es


def replay(
    truth: ArrayLike,
    dt_s: float,
    sensors: SensorSuite | None,
    estimator: EstimatorConfig,
    *,
    seed: int = 0,
    gravity_m_s2: float = GRAVITY,
    xinit: ArrayLike | None = None,
) -> Replay:
    """Run the sensor and estimation stages over ``truth`` (T, NT). ``xinit`` (NXH,): the
    estimator's initial state (default: truth at t = 0). With ``estimator.kind == "ideal"`` only
    the sensors run (xhat stays xinit: the ideal estimate is the closed loop's ideal stage)."""
    tr = np.ascontiguousarray(truth, dtype=np.float64)
    if tr.ndim != 2 or tr.shape[1] != SL.NT:
        raise ValueError(f"truth must be (T, {SL.NT}) (got {tr.shape})")
    sp = pack_sensors(sensors, dt_s)
    ep = pack_estimator(estimator, sensors, dt_s, gravity_m_s2)
    x0 = tr[0, : EL.NXH].copy() if xinit is None else np.asarray(xinit, dtype=np.float64)
    n = tr.shape[0]
    out = (
        np.zeros((n, SL.NMEAS)),
        np.zeros((n, SL.NSENS)),
        np.zeros((n, SL.NSENS)),
        np.zeros((n, EL.NXH)),
        np.zeros(EL.NES),
    )
    replay_kernel(
        tr,
        float(dt_s),
        int(seed) % 2**32,
        sp,
        ep,
        ring_depth(sensors, dt_s),
        buffer_depth(estimator, sensors, dt_s),
        x0,
        *out,
    )
    return Replay(np.arange(n, dtype=np.float64) * dt_s, *out)


def truth_from_motion(
    t: ArrayLike,
    position: ArrayLike,
    euler: ArrayLike,
    *,
    velocity: ArrayLike | None = None,
    acceleration: ArrayLike | None = None,
    rates: ArrayLike | None = None,
    euler_rates: ArrayLike | None = None,
    gravity_m_s2: float = GRAVITY,
) -> FloatArray:
    """Truth rows (T, NT) from a motion: position (T, 3) [m], euler (T, 3) [rad] and, where
    known exactly, velocity, acceleration (R_E), body rates or Euler rates; what is missing comes
    from second-order finite differences (np.gradient). Specific force T_SPF = R^T (a + g e3)."""
    tt = np.asarray(t, dtype=float)
    pos = np.asarray(position, dtype=float)
    eul = np.asarray(euler, dtype=float)
    vel = np.gradient(pos, tt, axis=0) if velocity is None else np.asarray(velocity, float)
    acc = np.gradient(vel, tt, axis=0) if acceleration is None else np.asarray(acceleration, float)
    phi, th, psi = eul[:, 0], eul[:, 1], eul[:, 2]
    if rates is None:
        de = (
            np.gradient(np.unwrap(eul, axis=0), tt, axis=0)
            if euler_rates is None
            else (np.asarray(euler_rates, float))
        )
        p = de[:, 0] - np.sin(th) * de[:, 2]
        q = np.cos(phi) * de[:, 1] + np.sin(phi) * np.cos(th) * de[:, 2]
        r = -np.sin(phi) * de[:, 1] + np.cos(phi) * np.cos(th) * de[:, 2]
        w = np.stack([p, q, r], axis=1)
    else:
        w = np.asarray(rates, float)
    p, q, r = w[:, 0], w[:, 1], w[:, 2]
    sph, cph, tth, cth = np.sin(phi), np.cos(phi), np.tan(th), np.cos(th)
    de3 = np.stack(
        [p + sph * tth * q + cph * tth * r, cph * q - sph * r, (sph * q + cph * r) / cth], axis=1
    )
    cps, sps, sth = np.cos(psi), np.sin(psi), np.sin(th)
    # R = Rz Ry Rx (eq. 1), columns: R^T v = (R[:,0].v, R[:,1].v, R[:,2].v)
    rmat = np.empty((tt.shape[0], 3, 3))
    rmat[:, 0, 0] = cps * cth
    rmat[:, 0, 1] = cps * sth * sph - sps * cph
    rmat[:, 0, 2] = cps * sth * cph + sps * sph
    rmat[:, 1, 0] = sps * cth
    rmat[:, 1, 1] = sps * sth * sph + cps * cph
    rmat[:, 1, 2] = sps * sth * cph - cps * sph
    rmat[:, 2, 0] = -sth
    rmat[:, 2, 1] = cth * sph
    rmat[:, 2, 2] = cth * cph
    spf = np.einsum("kji,kj->ki", rmat, acc + np.array([0.0, 0.0, gravity_m_s2]))
    out = np.zeros((tt.shape[0], SL.NT))
    out[:, SL.T_POS : SL.T_POS + 3] = pos
    out[:, SL.T_VEL : SL.T_VEL + 3] = vel
    out[:, SL.T_EUL : SL.T_EUL + 3] = eul
    out[:, SL.T_RATE : SL.T_RATE + 3] = w
    out[:, SL.T_EUL_RATE : SL.T_EUL_RATE + 3] = de3
    out[:, SL.T_SPF : SL.T_SPF + 3] = spf
    return out
