"""The "exact" differentiator's oracle (verification only): the true accelerations into xhat.

Reads truth[T_ACC] [m/s^2] and truth[T_EUL_ACC] [rad/s^2] (filled by the plant stage at the
controller samples of a run that asks for them); writes xhat[XH_ACC], xhat[XH_EUL_ACC]. No
estimator produces accelerations: a controller configured with the exact differentiator sees
the truth there, which is what makes it an oracle (tests against closed-form responses).
"""

from __future__ import annotations

from .._jit import inline_leaf
from ..sim.contracts import T_ACC, T_EUL_ACC, XH_ACC, XH_EUL_ACC

__all__ = ["oracle_accelerations"]


@inline_leaf
def oracle_accelerations(truth, xhat):
    for k in range(3):
        xhat[XH_ACC + k] = truth[T_ACC + k]
        xhat[XH_EUL_ACC + k] = truth[T_EUL_ACC + k]
