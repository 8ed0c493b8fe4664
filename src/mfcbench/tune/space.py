"""The search space of a controller: every tunable parameter of its law, with bounds.

A controller entry (the dict of one item of ``controllers:``, every field filled in) has these
tunable parameters, each named by its path in the entry:

- ``gains.<key>.bandwidth_rad_s`` for every gain entry given by a bandwidth (``<key>`` a group:
  position, attitude, yaw, or a channel x ... psi), or ``gains.<key>.kp``, ``.ki`` (when > 0),
  ``.kd`` for explicit gains;
- ``sliding.ks.<key>`` and ``sliding.boundary_layer.<key>`` (SMC, SMC-MFC);
- ``observer.bandwidth_rad_s.<key>`` (ADRC), capped below the Nyquist rate pi / dt_s;
- ``rule_scale.<bandwidth, observer, ks, boundary_layer>.<group>``: multipliers of the
  derived-gains rule (``tuning.space: rule``, :func:`with_rule_scale`);
- ``estimator.window`` (algebraic estimator, odd) or ``estimator.filter_tau_s`` (first
  difference) for the model-free kinds; ``alpha.<channel>`` (iPID's constant alpha of
  eq. (23)) for each channel the entry gives, within a factor RELATIVE_SPAN of its value.

An entry that leaves its gains, sliding term, observer or finite-difference filter out (the
derived-gains rule, control.tuning) is first completed by :func:`with_derived` with the values
the rule gives on the nominal airframe (what ``ControllerSpec.config(nominal)`` flies), so
that the derived values are the search's start and are tuned like given ones.

A plug-in controller (``kind: plugin``) has the search space its plug-in declares
(``ControllerPlugin.tunable``, :func:`plugin_space`): ``params.<path>`` for each declared
parameter, ``params.<path>.<i>`` for each element of a list-valued one, within the declared
bounds on the declared axis (log or linear), started from the value the scenario flies. A
plug-in that declares none is left as the scenario gives it.

Bounds come from :data:`mfcbench.scenario.models.tuning.DEFAULT_BOUNDS` (the same for every
controller), replaced by the scenario's ``tuning.bounds``, then by its
``tuning.controller_bounds`` of that controller; explicit gains span a factor
RELATIVE_SPAN around their value. Every parameter is a positive scale and is searched on
log10 of its value (a bandwidth of 1 and 2 rad/s are as far apart as 10 and 20); the window
is searched on a linear axis and rounded to the nearest odd integer. Controller sample time,
limits and the reference filter belong to the benchmark, not to a law: they are not tuned.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..scenario.models.tuning import DEFAULT_BOUNDS, RELATIVE_SPAN

__all__ = [
    "Parameter",
    "SpaceError",
    "apply",
    "plugin_space",
    "search_space",
    "with_derived",
    "with_rule_scale",
]

#: the gain groups of a controller entry and the channel whose derived value each one takes
#: (the rule gives one value per group: control.tuning.fill_rules)
_GROUP_CHANNEL = {"position": "x", "attitude": "phi", "yaw": "psi"}

_NYQUIST_MARGIN = 0.9  # observer bandwidths stay below 0.9 pi / dt_s


class SpaceError(ValueError):
    """A declared search space the controller entry cannot be searched on."""


@dataclass(frozen=True)
class Parameter:
    """One tunable parameter: its path in the controller entry, bounds, start value, axis
    (log10 of the value by default; linear; odd integers for the estimator window)."""

    path: str
    lo: float
    hi: float
    start: float
    odd_integer: bool = False
    linear: bool = False

    @property
    def scale(self) -> str:
        return "odd integer" if self.odd_integer else "linear" if self.linear else "log10"

    @property
    def bounds(self) -> tuple[float, float]:
        """Bounds of the search variable (log10 of the value; the value for the window and
        a linear axis)."""
        if self.odd_integer or self.linear:
            return (self.lo, self.hi)
        return (math.log10(self.lo), math.log10(self.hi))

    def encode(self, value: float) -> float:
        v = min(max(value, self.lo), self.hi)
        return v if self.odd_integer or self.linear else math.log10(v)

    def decode(self, u: float) -> float:
        """The parameter value of search variable ``u`` (clipped to the bounds)."""
        a, b = self.bounds
        u = min(max(float(u), a), b)
        if self.odd_integer:  # nearest odd integer, within the odd integers of [lo, hi]
            k = 2 * math.floor((u - 1.0) / 2.0 + 0.5) + 1
            k_lo = 2 * math.ceil((self.lo - 1.0) / 2.0) + 1
            k_hi = 2 * math.floor((self.hi - 1.0) / 2.0) + 1
            return float(min(max(k, k_lo), k_hi))
        if u in (a, b):  # exactly the bound (10 ** log10(hi) may differ from hi)
            return self.lo if u == a else self.hi
        if self.linear:
            return u
        return float(min(max(10.0**u, self.lo), self.hi))


def _get(entry: Mapping[str, Any], path: str) -> Any:
    node: Any = entry
    for part in path.split("."):
        node = node[int(part)] if isinstance(node, list) else node[part]
    return node


def _bounds(
    path: str, start: float, overrides: Mapping[str, Sequence[float]]
) -> tuple[float, float]:
    if path in overrides:
        lo, hi = overrides[path]
        return float(lo), float(hi)
    if path in DEFAULT_BOUNDS:
        return DEFAULT_BOUNDS[path]
    return start / RELATIVE_SPAN, start * RELATIVE_SPAN  # explicit gains


def _fill_filter(out: dict[str, Any], config: Any, filled: list[str]) -> None:
    """Write the finite-difference filter the rule derives (config.filter_tau_s) into ``out``
    when the entry leaves it out."""
    est = out.get("estimator")
    if isinstance(est, dict) and est.get("kind") == "finite_difference":
        if est.get("filter_tau_s") is None:
            est["filter_tau_s"] = float(config.filter_tau_s)
            filled.append("estimator.filter_tau_s")


def with_derived(entry: Mapping[str, Any], config: Any) -> tuple[dict[str, Any], list[str]]:
    """A copy of ``entry`` (a built-in controller's entry) with what it leaves out written in
    from ``config``, the controller's ControllerConfig with the derived values
    (``ControllerSpec.config(nominal)``): ``gains`` as one bandwidth w = K_D / 3 per group (the
    rule's triple pole, eq. 28), ``sliding`` K_s and Phi per group (SMC kinds), ``observer``
    bandwidths per group (ADRC), ``estimator.filter_tau_s`` (finite difference). Returns the
    entry and the names of the parts filled in."""
    out = copy.deepcopy(dict(entry))
    kind = out.get("kind")
    filled: list[str] = []
    gains = config.gains

    def per_group(field: str) -> dict[str, float]:
        return {grp: float(getattr(gains[ch], field)) for grp, ch in _GROUP_CHANNEL.items()}

    if out.get("gains") is None:
        out["gains"] = {
            grp: {"bandwidth_rad_s": float(gains[ch].kd) / 3.0}
            for grp, ch in _GROUP_CHANNEL.items()
        }
        filled.append("gains")
    if kind in ("smc", "smc_mfc") and out.get("sliding") is None:
        out["sliding"] = {"ks": per_group("ks"), "boundary_layer": per_group("phi")}
        filled.append("sliding")
    if kind == "adrc" and (out.get("observer") or {}).get("bandwidth_rad_s") is None:
        out["observer"] = {
            **(out.get("observer") or {}),
            "bandwidth_rad_s": per_group("observer_bandwidth"),
        }
        filled.append("observer")
    _fill_filter(out, config, filled)
    return out, filled


def with_rule_scale(entry: Mapping[str, Any], config: Any) -> tuple[dict[str, Any], list[str]]:
    """A copy of ``entry`` whose parts left to the derived-gains rule are searched as
    multipliers of the rule (``tuning.space: rule``, control.tuning.scale_rule): ``rule_scale``
    gets a factor per group (1 unless the file gives one) for the derived bandwidths (gains left
    out), the observer (ADRC) and K_s, Phi (SMC kinds); every airframe of the study then keeps
    its own derived values, scaled alike. The finite-difference filter, when left out, is
    written in from ``config`` as :func:`with_derived` does. Returns the entry and the names of
    the parts turned into multipliers."""
    out = copy.deepcopy(dict(entry))
    kind = out.get("kind")
    scale = dict(out.get("rule_scale") or {})
    parts: list[str] = []
    if out.get("gains") is None:
        parts.append("bandwidth")
    if kind in ("smc", "smc_mfc") and out.get("sliding") is None:
        parts += ["ks", "boundary_layer"]
    if kind == "adrc" and (out.get("observer") or {}).get("bandwidth_rad_s") is None:
        parts.append("observer")
    for part in parts:
        scale[part] = {grp: float((scale.get(part) or {}).get(grp, 1.0)) for grp in _GROUP_CHANNEL}
    if scale:
        out["rule_scale"] = scale
    filled = [f"rule_scale.{p}" for p in parts]
    _fill_filter(out, config, filled)
    return out, filled


def search_space(
    entry: Mapping[str, Any], overrides: Mapping[str, Sequence[float]] | None = None
) -> list[Parameter]:
    """Every tunable parameter of one controller entry (see the module docstring), in a fixed
    order: gains, sliding, observer, rule multipliers, estimator, alpha."""
    overrides = overrides or {}
    paths: list[str] = []
    for key, g in entry.get("gains", {}).items():
        if "bandwidth_rad_s" in g:
            paths.append(f"gains.{key}.bandwidth_rad_s")
        else:
            paths += [f"gains.{key}.{k}" for k in ("kp", "ki", "kd") if g.get(k, 0) > 0]
    for part in ("ks", "boundary_layer"):
        for key in entry.get("sliding", {}).get(part, {}):
            paths.append(f"sliding.{part}.{key}")
    for key in entry.get("observer", {}).get("bandwidth_rad_s", {}):
        paths.append(f"observer.bandwidth_rad_s.{key}")
    for part in ("bandwidth", "observer", "ks", "boundary_layer"):
        for key in (entry.get("rule_scale") or {}).get(part) or {}:
            paths.append(f"rule_scale.{part}.{key}")
    est = entry.get("estimator", {})
    if est.get("kind") == "algebraic":
        paths.append("estimator.window")
    elif est.get("kind") == "finite_difference" and est.get("filter_tau_s", 0) > 0:
        paths.append("estimator.filter_tau_s")
    alpha = entry.get("alpha")
    if isinstance(alpha, dict):  # iPID's constant alpha of eq. (23), the channels given
        paths += [f"alpha.{ch}" for ch, v in alpha.items() if isinstance(v, int | float)]
    out = []
    for path in paths:
        start = float(_get(entry, path))
        lo, hi = _bounds(path, start, overrides)
        if path.startswith("observer."):
            hi = min(hi, _NYQUIST_MARGIN * math.pi / float(entry["dt_s"]))
        if path.startswith("alpha.") and path not in overrides:
            lo, hi = start / RELATIVE_SPAN, start * RELATIVE_SPAN
        out.append(Parameter(path, lo, hi, start, odd_integer=path == "estimator.window"))
    return out


def plugin_space(
    entry: Mapping[str, Any],
    tunable: Sequence[Any],
    overrides: Mapping[str, Sequence[float]] | None = None,
) -> list[Parameter]:
    """The search space a plug-in declares (``ControllerPlugin.tunable``, a sequence of
    :class:`mfcbench.control.plugin.Tunable`) on a plug-in controller entry whose ``params``
    hold every declared parameter's value (the start; a list: one parameter per element),
    in the declared order. ``overrides``: bounds by path (``params.<path>`` for every element
    of a list, ``params.<path>.<i>`` for one). SpaceError when a value is missing or is not
    a number or a list of numbers."""
    overrides = overrides or {}
    out: list[Parameter] = []
    for t in tunable:
        path = f"params.{t.path}"
        try:
            value = _get(entry, path)
        except (KeyError, IndexError, TypeError, ValueError):
            value = None
        if value is None:
            raise SpaceError(
                f"{path}: the plug-in declares it tunable but the controller has no value of it "
                "(give it under params: the search starts from it)"
            )
        items = (
            [(path, value)]
            if not isinstance(value, list)
            else [(f"{path}.{i}", v) for i, v in enumerate(value)]
        )
        for p, v in items:
            if not isinstance(v, int | float) or isinstance(v, bool):
                raise SpaceError(f"{p}: a tunable parameter must be a number (got {v!r})")
            lo, hi = overrides.get(p, overrides.get(path, (t.lo, t.hi)))
            out.append(Parameter(p, float(lo), float(hi), float(v), linear=t.scale == "linear"))
    return out


def apply(entry: Mapping[str, Any], space: Sequence[Parameter], u: np.ndarray) -> dict[str, Any]:
    """A copy of ``entry`` with the values of search vector ``u`` (one per parameter)."""
    out = copy.deepcopy(dict(entry))
    for p, ui in zip(space, np.asarray(u, dtype=float), strict=True):
        parts = p.path.split(".")
        node: Any = out
        for part in parts[:-1]:
            node = node[int(part)] if isinstance(node, list) else node[part]
        value = p.decode(ui)
        last: Any = int(parts[-1]) if isinstance(node, list) else parts[-1]
        node[last] = int(value) if p.odd_integer else value
    return out
