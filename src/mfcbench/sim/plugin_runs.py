"""The runs flown by a controller plug-in: the plug-in packed for a run (its parameters,
state and nominal model), the result of a run that could not start, and the one-line reason
of each run the plug-in stopped (a status, an exception inside its compiled step, NaN
commands)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..airframe.allocation import Mixer
from ..control.plugin_config import PackedPlugin, PluginControllerConfig
from ..control.plugin_stage import STATUS_BAD_CMD
from ..metrics import M_DIVERGED, M_DIVERGED_AT, NM
from . import contracts as C
from .run_spec import RunResult, RunSpec


def plugin_entry(spec: RunSpec) -> str:
    """The plug-in entry of the run's controller, "" for a built-in one."""
    c = spec.controller
    return c.entry if isinstance(c, PluginControllerConfig) else ""


def pack_plugin(spec: RunSpec) -> PackedPlugin:
    """The run's plug-in controller packed on its nominal airframe (PluginError if it cannot)."""
    cfg = spec.controller
    assert isinstance(cfg, PluginControllerConfig)
    nominal = spec.nominal or spec.plant.airframe
    mixer = Mixer(nominal)
    max_thrust = float(np.sum(mixer.theta[0]) * nominal.omega_max_rad_s**2)
    return cfg.pack(spec.dt_s, nominal, mixer, spec.plant.gravity, max_thrust)


def failed_run(spec: RunSpec, why: str) -> RunResult:
    """A run that could not start: diverged at t = 0, NaN history, with the reason."""
    m = np.zeros(NM)
    m[M_DIVERGED] = 1.0
    m[M_DIVERGED_AT] = 0.0
    rows = spec.n_steps // spec.history_stride + 1
    h = np.full((rows, C.NH_FIXED + spec.plant.airframe.n_rotors), np.nan)
    h[:, C.H_T] = np.arange(rows) * spec.history_stride * spec.dt_s
    return RunResult(spec=spec, metrics=m, history=h, failure=why)


def failure_reasons(
    specs: Sequence[RunSpec],
    plugs: Sequence[PackedPlugin | None],
    status: NDArray[np.int64],
    metrics: NDArray[np.float64],
    caught: list[str],
) -> list[str | None]:
    """One line per run stopped by its plug-in. Exceptions raised inside a compiled step come
    back as messages in run order (numba reports them as unraisable; the step then left cmd
    NaN, STATUS_BAD_CMD), so the k-th message belongs to the k-th such run when the counts
    agree."""
    bad = [b for b in range(len(specs)) if status[b] == STATUS_BAD_CMD]
    out: list[str | None] = [None] * len(specs)
    for b, s in enumerate(specs):
        plug = plugs[b]
        if status[b] == 0 or plug is None:
            continue
        who = f"plug-in {plug.compiled.name!r} (controller {s.controller.name!r})"
        at = f"at t = {metrics[b, M_DIVERGED_AT]:g} s"
        if status[b] != STATUS_BAD_CMD:
            out[b] = f"{who} {at}: step returned status {int(status[b])}"
        elif len(caught) == len(bad):
            out[b] = f"{who} {at}: step raised {caught[bad.index(b)]}"
        elif caught:
            out[b] = (
                f"{who} {at}: step left NaN or an unwritten entry in cmd, or raised "
                f"({'; '.join(dict.fromkeys(caught))})"
            )
        else:
            out[b] = f"{who} {at}: step left NaN, infinity or an unwritten entry in cmd"
    return out
