"""Open-loop runs of many vehicles at once: packing into the vectorised kernel's layout.

:func:`simulate_batch` is :func:`mfcbench.dynamics.plant.simulate` for a batch (different
airframes, rotor counts, parameters, effects, initial states, commands and wind), computed by
:mod:`mfcbench.dynamics.batch` with 8 vehicles per AVX-512 instruction and numba's threads;
:func:`pack_batch` fills the rows of :mod:`mfcbench.dynamics.block_layout`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import block_layout as bl
from . import indices as ix
from .batch import batch_kernel
from .plant import Plant, Trajectory, initial_state, pack_plant
from .truth import truth_rows

__all__ = ["BatchTrajectory", "pack_batch", "simulate_batch"]


@dataclass(frozen=True)
class BatchTrajectory:
    """Open-loop result of B vehicles over N samples: t (N,) [s]; position, velocity (B, N, 3)
    in R_E [m, m/s]; euler (B, N, 3) (phi, theta, psi) [rad] of eq. (1); rates (B, N, 3) body
    rates [rad/s]; rotor_speed (B, N, nmax) [rad/s] (0 in the slots past a vehicle's
    n_rotors); state (B, N, 13 + nmax) (layout of :mod:`mfcbench.dynamics.indices`, unit
    quaternion attitude); n_rotors (B,)."""

    t: NDArray[np.float64]
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    euler: NDArray[np.float64]
    rates: NDArray[np.float64]
    rotor_speed: NDArray[np.float64]
    state: NDArray[np.float64]
    n_rotors: NDArray[np.int64]

    def vehicle(self, b: int) -> Trajectory:
        """Vehicle b's trajectory, as :func:`mfcbench.simulate` returns it."""
        n = int(self.n_rotors[b])
        s = self.state[b, :, : ix.NX_BODY + n]
        return Trajectory(
            t=self.t,
            position=self.position[b],
            velocity=self.velocity[b],
            euler=self.euler[b],
            rates=self.rates[b],
            rotor_speed=s[:, ix.X_OMEGA :],
            state=s,
        )


def _check(plant: Plant, b: int) -> None:
    if plant.model != "full" or plant.inputs != "rotor_speeds":
        raise ValueError(
            f"plants[{b}]: simulate_batch runs the full model with rotor-speed inputs "
            f"(got model={plant.model!r}, inputs={plant.inputs!r}); use simulate"
        )


def pack_batch(
    plants: Sequence[Plant], n_rotor_slots: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Parameters pb (NBP, B) and rotor table rb (n_rotor_slots, NBR, B) of the batch kernel,
    from each plant's :func:`mfcbench.dynamics.plant.pack_plant` (same values, effect bits as
    0/1 rows, padded rotor slots inactive)."""
    nb = len(plants)
    pb = np.zeros((bl.NBP, nb))
    rb = np.zeros((n_rotor_slots, bl.NBR, nb))
    for b, plant in enumerate(plants):
        _check(plant, b)
        p, rot = pack_plant(plant)
        flags = int(p[ix.P_FLAGS])

        def on(bit: int, flags: int = flags) -> float:
            return 1.0 if flags & bit else 0.0

        motor = on(ix.EFFECT_MOTOR)
        pb[bl.BP_MASS, b] = p[ix.P_MASS]
        pb[bl.BP_IX : bl.BP_IX + 3, b] = p[ix.P_IX], p[ix.P_IY], p[ix.P_IZ]
        pb[bl.BP_JR, b] = p[ix.P_JR]
        pb[bl.BP_G, b] = p[ix.P_G]
        pb[bl.BP_TAU, b] = p[ix.P_TAU] if motor else 1.0
        pb[bl.BP_KH : bl.BP_KH + 5, b] = (
            p[ix.P_KH],
            p[ix.P_KZ],
            p[ix.P_KLIFT],
            p[ix.P_KFLAP],
            p[ix.P_KR],
        )
        pb[bl.BP_CDA : bl.BP_CDA + 3, b] = p[ix.P_CDA_X], p[ix.P_CDA_Y], p[ix.P_CDA_Z]
        pb[bl.BP_RHO, b] = p[ix.P_RHO]
        pb[bl.BP_WMIN, b] = p[ix.P_OMEGA_MIN]
        pb[bl.BP_WMAX, b] = p[ix.P_OMEGA_MAX]
        pb[bl.BP_ON : bl.BP_ON + 6, b] = (
            on(ix.EFFECT_HUB_FORCE),
            on(ix.EFFECT_HUB_MOMENT),
            on(ix.EFFECT_AXIAL_DRAG),
            on(ix.EFFECT_TRANSLATIONAL_LIFT),
            on(ix.EFFECT_FLAPPING),
            on(ix.EFFECT_ROLLING_MOMENT),
        )
        pb[bl.BP_GYRO, b] = on(ix.EFFECT_GYRO)
        pb[bl.BP_DRAG, b] = on(ix.EFFECT_FRAME_DRAG)
        pb[bl.BP_MOTOR, b] = motor
        n = rot.shape[0]
        if n > n_rotor_slots:
            raise ValueError(f"plants[{b}] has {n} rotors, more than {n_rotor_slots} slots")
        rb[:n, bl.BR_X, b] = rot[:, ix.R_X]
        rb[:n, bl.BR_Y, b] = rot[:, ix.R_Y]
        rb[:n, bl.BR_SPIN, b] = rot[:, ix.R_SPIN]
        rb[:n, bl.BR_B, b] = rot[:, ix.R_B]
        rb[:n, bl.BR_D, b] = rot[:, ix.R_D]
        rb[:n, bl.BR_ACTIVE, b] = 1.0
    return pb, rb


def _per_vehicle(value: ArrayLike, nb: int, k: int, name: str) -> NDArray[np.float64]:
    """(3,), (B, 3) or (B, K, 3) -> (B, K, 3)."""
    a = np.asarray(value, dtype=float)
    if a.shape == (3,):
        return np.broadcast_to(a, (nb, k, 3))
    if a.shape == (nb, 3):
        return np.broadcast_to(a[:, None, :], (nb, k, 3))
    if a.shape == (nb, k, 3):
        return a
    raise ValueError(f"{name} must have shape (3,), ({nb}, 3) or ({nb}, {k}, 3) (got {a.shape})")


def simulate_batch(
    plants: Plant | Sequence[Plant],
    commands: ArrayLike | Sequence[ArrayLike],
    dt: float,
    *,
    substeps: int = 1,
    x0: Sequence[ArrayLike] | None = None,
    wind: ArrayLike = (0.0, 0.0, 0.0),
    force: ArrayLike = (0.0, 0.0, 0.0),
    torque: ArrayLike = (0.0, 0.0, 0.0),
    stride: int = 1,
    threads: int | None = None,
) -> BatchTrajectory:
    """Integrate B vehicles open loop (full model, RK4, zero-order-hold rotor speed commands),
    vectorised across vehicles and threaded; each vehicle's numbers equal :func:`simulate`'s.

    ``plants``: one Plant per vehicle (or one Plant for all); ``commands``: (B, K, n) rotor
    speeds [rad/s] or a sequence of B arrays (K, n_b), each row held for ``substeps`` steps of
    ``dt`` [s]; ``x0``: B state vectors (default: hover, :func:`initial_state`); ``wind`` [m/s,
    R_E], ``force`` [N, R_E], ``torque`` [N m, R_B]: (3,), (B, 3) or (B, K, 3); ``threads``:
    numba threads (default: numba's current setting)."""
    if isinstance(commands, np.ndarray) and commands.ndim == 3:
        cmds = list(commands)
    else:
        cmds = [np.atleast_2d(np.asarray(c, dtype=float)) for c in commands]  # type: ignore[union-attr]
    nb = len(cmds)
    plist = [plants] * nb if isinstance(plants, Plant) else list(plants)
    if len(plist) != nb:
        raise ValueError(f"{len(plist)} plants for {nb} command arrays")
    k = cmds[0].shape[0] if nb else 0
    for b, (plant, c) in enumerate(zip(plist, cmds, strict=True)):
        if c.shape != (k, plant.n_command):
            raise ValueError(f"commands[{b}] must have shape ({k}, {plant.n_command}) "
                             f"(got {c.shape})")  # fmt: skip
    if (k * substeps) % stride:
        raise ValueError("stride must divide the number of steps")
    nr = max(p.airframe.n_rotors for p in plist)
    nx = ix.NX_BODY + nr
    pb, rb = pack_batch(plist, nr)
    x = np.zeros((nx, nb))
    cmd = np.zeros((k, nr, nb))
    for b, (plant, c) in enumerate(zip(plist, cmds, strict=True)):
        xb = initial_state(plant) if x0 is None else np.asarray(x0[b], dtype=float)
        if xb.shape != (plant.n_state,):
            raise ValueError(f"x0[{b}] must have shape ({plant.n_state},) (got {xb.shape})")
        x[: plant.n_state, b] = xb
        cmd[:, : c.shape[1], b] = c
    dist = np.zeros((k, ix.ND, nb))
    for off, val, name in ((ix.D_WIND, wind, "wind"), (ix.D_FORCE, force, "force"),
                           (ix.D_TORQUE, torque, "torque")):  # fmt: skip
        dist[:, off : off + 3, :] = _per_vehicle(val, nb, k, name).transpose(1, 2, 0)
    nrec = k * substeps // stride + 1
    out = np.empty((nrec, nx, nb))
    batch_kernel(nr)(pb, rb, x, cmd, dist, dt, substeps, stride, out, threads)
    state = np.ascontiguousarray(out.transpose(2, 0, 1))
    truth = np.empty((nb, nrec, ix.NT))
    for b, plant in enumerate(plist):
        p, rot = pack_plant(plant)
        truth_rows(np.ascontiguousarray(state[b, :, : plant.n_state]), p, rot, truth[b])
    return BatchTrajectory(
        t=np.arange(nrec) * dt * stride,
        position=truth[:, :, ix.T_POS : ix.T_POS + 3],
        velocity=truth[:, :, ix.T_VEL : ix.T_VEL + 3],
        euler=truth[:, :, ix.T_EUL : ix.T_EUL + 3],
        rates=truth[:, :, ix.T_RATE : ix.T_RATE + 3],
        rotor_speed=state[:, :, ix.X_OMEGA :],
        state=state,
        n_rotors=np.array([p.airframe.n_rotors for p in plist]),
    )
