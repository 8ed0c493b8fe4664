"""The actuator stage of the closed loop: command delay and the speed limits of the ESCs.

Reads omega_cmd (nmax,) [rad/s] from the allocation at every simulation step and writes
omega_in (nmax,) [rad/s], what the plant's motors receive: omega_cmd delayed by ``delay`` steps
(``latency.actuator_s`` / dt; a ring buffer of delay + 1 rows) and clipped to
[omega_min, omega_max] of the plant (p[P_OMEGA_MIN], p[P_OMEGA_MAX]) as an ESC does. Before the
first delayed command arrives the motors keep the speeds the vehicle was held at. Motor lag is
not here: it is the first-order motor state of the plant (RK4-integrated).
"""

from __future__ import annotations

from .._jit import inline_leaf
from .indices import P_NROT, P_OMEGA_MAX, P_OMEGA_MIN

__all__ = ["actuators_init", "actuators_stage"]


@inline_leaf
def actuators_init(omega_hold, ring):
    """Fill the delay line with the held rotor speeds (nmax,)."""
    for r in range(ring.shape[0]):
        for i in range(ring.shape[1]):
            ring[r, i] = omega_hold[i]


@inline_leaf
def actuators_stage(step, delay, omega_cmd, p, ring, omega_in):
    """omega_in = clip(omega_cmd of step - delay). ring: (>= delay + 1, nmax) delay line.
    Inlined into the loops (called every step for every run: the call cost more than it)."""
    n = int(p[P_NROT])
    lo = p[P_OMEGA_MIN]
    hi = p[P_OMEGA_MAX]
    nmax = omega_in.shape[0]
    if delay == 0:
        for i in range(nmax):
            omega_in[i] = min(max(omega_cmd[i], lo), hi) if i < n else 0.0
        return
    slot = step % (delay + 1)
    for i in range(nmax):
        ring[slot, i] = omega_cmd[i]
    # the entry written delay steps ago sits in the next slot of the circle
    old = (step + 1) % (delay + 1)
    if step < delay:
        return  # omega_in still holds the speeds the vehicle was held at
    for i in range(nmax):
        omega_in[i] = min(max(ring[old, i], lo), hi) if i < n else 0.0
