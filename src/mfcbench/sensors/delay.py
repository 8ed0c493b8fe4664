"""Measurement delay lines: a ring buffer per sensor, indexed by simulation step.

Reads/writes ``ring`` (NSENS, depth, RING_W) of :mod:`mfcbench.sensors.layout`. Slot
``step % depth`` of sensor s holds the sample taken at that step (RG_VALID = 1, RG_STAMP its
time of validity [s], RG_VAL.. its values) or nothing (RG_VALID = 0). A sample taken at step k
is delivered at step k + latency, exactly: the delivering step reads slot (k - latency) % depth,
which depth > latency keeps intact. Called every simulation step for every enabled sensor.
"""

from __future__ import annotations

from .._jit import inline_leaf, leaf_kernel
from .layout import RG_STAMP, RG_VAL, RG_VALID


@inline_leaf
def ring_slot(ring, s, slot, taken, t):
    """Open this step's slot (``step % depth``, computed once per step by the caller) of sensor
    s: mark it taken (stamp t [s]) or empty; the sampling kernel then fills ring[s, slot,
    RG_VAL:]."""
    ring[s, slot, RG_VALID] = 1.0 if taken else 0.0
    ring[s, slot, RG_STAMP] = t


@leaf_kernel
def ring_read(ring, s, step, slot, latency, meas, m0, nv, fresh, stamp):
    """Deliver the sample taken latency steps ago, if there is one: meas[m0:m0+nv], fresh[s]=1,
    stamp[s] = its time of validity; else fresh[s] = 0 and meas keeps the last delivery. slot:
    this step's slot; the sample's is (step - latency) % depth, i.e. slot - latency wrapped
    once (latency < depth), without a division."""
    if step < latency:
        fresh[s] = 0.0
        return
    sl = slot - latency
    if sl < 0:
        sl += ring.shape[1]
    if ring[s, sl, RG_VALID] > 0.5:
        fresh[s] = 1.0
        stamp[s] = ring[s, sl, RG_STAMP]
        for i in range(nv):
            meas[m0 + i] = ring[s, sl, RG_VAL + i]
    else:
        fresh[s] = 0.0
