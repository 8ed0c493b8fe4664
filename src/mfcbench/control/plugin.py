"""The public interface of a controller plug-in: what a user writes to fly their own law.

A plug-in is a :class:`ControllerPlugin` object exported by the user's package (found through
the ``mfcbench.controllers`` entry-point group, or named in a scenario as
``kind: plugin, entry: "package.module:NAME"``). It gives

- ``params``: a pydantic model of its parameters (validated like every scenario field, with
  file:line errors, and merged into ``mfcbench schema``);
- ``pack(params, context) -> (param_array, state_size)``: plain Python, once per run, turns the
  validated parameters and the :class:`PluginContext` (controller period, nominal airframe and
  its mixer, limits) into a float64 parameter vector and the length of the controller state;
- ``init(params, state, nominal)``: numba-compilable, fills the state vector at the run start;
- ``step(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd) -> int``:
  numba-compilable, called every controller period; writes ``cmd`` at the plug-in's ``level``
  and returns 0 (any other value stops the run, marked as a controller failure).

Array arguments of ``step`` (all float64, C-contiguous, 1-D):

========== ================ ============================================================
argument   shape            content
========== ================ ============================================================
t          scalar           time of the sample [s]
xhat       (NXH,) = (21,)   the estimate, the only thing known of the vehicle: position
                            [m] 0:3 and velocity [m/s] 3:6 in R_E (Z up), Euler angles
                            phi, theta, psi [rad] 6:9 (eq. 1, X-Y-Z Tait-Bryan), body rates
                            p, q, r [rad/s] 9:12, Euler rates [rad/s] 12:15 (eq. 3); 15:21
                            oracle accelerations, zero (only the built-in laws' "exact"
                            differentiator fills them)
ref_row    (NREF,) = (18,)  reference at t: position 0:3 [m], velocity 3:6, acceleration
                            6:9, jerk 9:12, snap 12:15 (R_E), yaw 15 [rad], yaw rate 16,
                            yaw acceleration 17 (mfcbench.references.base REF_*)
nominal    (NNOM,)          the model the controller believes: see the NOM_* indices
params     (>= P,)          the vector ``pack`` returned (padded with zeros)
state      (>= S,)          the plug-in's own state (padded), kept between calls
u_applied  (4,)             (u_z [N], u_phi, u_theta, u_psi [N m]) the rotors delivered
_prev                       over the last interval (after allocation and speed limits)
cmd        (NCMD,) >= (4,)  output, by level: LEVEL_ROTOR_SPEEDS: Omega_i [rad/s] in the
                            airframe's rotor order (entries 0:n_rotors);
                            LEVEL_U: u_z [N], u_phi, u_theta, u_psi [N m] (eq. 18 input);
                            LEVEL_THRUST_ATTITUDE: thrust [N], phi_r, theta_r, psi_r [rad]
========== ================ ============================================================

``cmd`` is filled with NaN before each call: an entry the step leaves unwritten, a NaN it
computes or an exception it raises marks the run as failed (the rest of the study goes on).

Optionally ``tunable``: the plug-in's search space for ``mfcbench tune`` (docs/tuning.md), a
tuple of :class:`Tunable` (a parameter named by its path in ``params``, its bounds and axis;
a list-valued parameter is searched element-wise within the same bounds). A plug-in without
it is left as the scenario gives it by the tuner. :data:`BANDWIDTH_BOUNDS_RAD_S` are the
bounds the built-in laws' bandwidths are searched within, for a plug-in that states its gains
as bandwidths (the fair choice: the same terms and bounds as the built-in laws).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel

from ..airframe.allocation import Mixer
from ..airframe.geometry import Airframe
from ..sim.contracts import (
    LEVEL_ROTOR_SPEEDS,
    LEVEL_THRUST_ATTITUDE,
    LEVEL_U,
    NXH,
    XH_ACC,
    XH_EUL,
    XH_EUL_ACC,
    XH_EUL_RATE,
    XH_POS,
    XH_RATE,
    XH_VEL,
)
from .tuning import BANDWIDTH_BOUNDS_RAD_S

__all__ = [
    "BANDWIDTH_BOUNDS_RAD_S",
    "LEVELS",
    "LEVEL_ROTOR_SPEEDS",
    "LEVEL_THRUST_ATTITUDE",
    "LEVEL_U",
    "NNOM",
    "NXH",
    "XH_ACC",
    "XH_EUL",
    "XH_EUL_ACC",
    "XH_EUL_RATE",
    "XH_POS",
    "XH_RATE",
    "XH_VEL",
    "ControllerPlugin",
    "Level",
    "PluginContext",
    "Tunable",
    "nominal_vector",
]

# --- command levels and the estimate: the contract of the controller stage ------------------
# (sim/contracts.py holds them; re-exported here for plug-in authors)
Level = Literal["rotor_speeds", "u", "thrust_attitude"]
LEVELS: dict[str, int] = {
    "rotor_speeds": LEVEL_ROTOR_SPEEDS,
    "u": LEVEL_U,
    "thrust_attitude": LEVEL_THRUST_ATTITUDE,
}

# --- the nominal vector (NNOM,) ----------------------------------------------------------------
NOM_MASS = 0  # [kg]
NOM_IX = 1  # [kg m^2]
NOM_IY = 2
NOM_IZ = 3
NOM_G = 4  # [m/s^2]
NOM_DT = 5  # controller period [s]
NOM_THRUST_MIN = 6  # u_z limits [N]
NOM_THRUST_MAX = 7
NOM_TILT_MAX = 8  # [rad]
NOM_N_ROTORS = 9
NOM_OMEGA_MIN = 10  # rotor speed limits [rad/s]
NOM_OMEGA_MAX = 11
NOM_THRUST_COEFF = 12  # b [N s^2]
NOM_DRAG_COEFF = 13  # d [N m s^2]
NNOM = 14


def nominal_vector(
    airframe: Airframe,
    *,
    gravity: float,
    dt_s: float,
    thrust_min_n: float,
    thrust_max_n: float,
    tilt_max_rad: float,
) -> NDArray[np.float64]:
    """The (NNOM,) nominal vector a plug-in's init and step receive."""
    v = np.zeros(NNOM)
    v[NOM_MASS] = airframe.mass_kg
    v[NOM_IX], v[NOM_IY], v[NOM_IZ] = airframe.inertia_kgm2
    v[NOM_G] = gravity
    v[NOM_DT] = dt_s
    v[NOM_THRUST_MIN] = thrust_min_n
    v[NOM_THRUST_MAX] = thrust_max_n
    v[NOM_TILT_MAX] = tilt_max_rad
    v[NOM_N_ROTORS] = airframe.n_rotors
    v[NOM_OMEGA_MIN] = airframe.omega_min_rad_s
    v[NOM_OMEGA_MAX] = airframe.omega_max_rad_s
    v[NOM_THRUST_COEFF] = airframe.thrust_coeff
    v[NOM_DRAG_COEFF] = airframe.drag_coeff
    return v


@dataclass(frozen=True)
class PluginContext:
    """What ``pack`` may use besides the parameters: the controller period ``dt_s`` [s], the
    simulation step ``sim_dt_s`` [s], the nominal airframe the controller believes and its
    mixer (eq. 18: ``mixer.theta`` (4, n) maps Omega^2 to u, ``mixer.pinv`` (n, 4) back),
    gravity [m/s^2], the thrust limits [N] and tilt limit [rad] of the scenario, and the
    nominal vector itself."""

    controller: str
    dt_s: float
    sim_dt_s: float
    airframe: Airframe
    mixer: Mixer
    gravity: float
    thrust_min_n: float
    thrust_max_n: float
    tilt_max_rad: float
    nominal: NDArray[np.float64] = field(repr=False)


@dataclass(frozen=True)
class Tunable:
    """One tunable parameter of a plug-in: ``path`` in its ``params`` (dots into nested
    models, e.g. ``"bandwidth_rad_s.position"``), bounds ``lo`` < ``hi`` (> 0 on a log axis),
    ``scale`` ``"log"`` (searched on log10 of the value: for positive scales such as gains and
    bandwidths, as every built-in parameter) or ``"linear"``. A list-valued parameter is
    searched element by element, each within [lo, hi]. The search starts from the value the
    scenario flies (the parameter must have one: given or a default)."""

    path: str
    lo: float
    hi: float
    scale: Literal["log", "linear"] = "log"
    description: str = ""


PackFn = Callable[[Any, PluginContext], tuple[NDArray[np.float64], int]]


@dataclass(frozen=True)
class ControllerPlugin:
    """A controller plug-in (see the module docstring for the contract).

    ``name``: short identifier (``mfcbench controllers``); ``level``: ``"rotor_speeds"``,
    ``"u"`` or ``"thrust_attitude"``; ``params``: pydantic model class of the parameters;
    ``pack``, ``init``, ``step``: the three functions (``init`` and ``step`` plain Python
    functions or numba ``njit`` dispatchers, compiled by mfcbench for the fixed signatures);
    ``description``: one line; ``source``: citation of the law; ``tunable``: the search
    space of ``mfcbench tune`` (:class:`Tunable`, optional: without it the tuner skips the
    plug-in).
    """

    name: str
    level: Level
    params: type[BaseModel]
    pack: PackFn
    init: Callable[..., Any]
    step: Callable[..., Any]
    description: str = ""
    source: str = ""
    tunable: tuple[Tunable, ...] = ()

    @property
    def level_code(self) -> int:
        return LEVELS[self.level]
