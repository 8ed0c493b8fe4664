"""Gains derived from the airframe (control.tuning, docs/tuning.md): every Fig. 2 preset with
every parameter set and every controller kind flies hover, a step and a circle, in calm air
and in wind on the full model, with no gains given."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mfcbench import Effects, Plant, make_airframe
from mfcbench.airframe.parameters import PARAMETER_SETS
from mfcbench.airframe.presets import PRESETS
from mfcbench.control.config import ControllerConfig
from mfcbench.control.loop_checks import check_loops
from mfcbench.control.tuning import derive, derived_filter_tau
from mfcbench.metrics import E_POS, M_DIVERGED, M_MAXABS, N_TRACK
from mfcbench.references import Circle, ConstantYaw, Hover, SmoothStep, Trajectory3D
from mfcbench.sim.batch import RunSpec, simulate_runs

from .control_helpers import KINDS

DURATION_S = 6.0
DT_C = 0.005
# RK4 at 2.5 ms (two steps per controller sample) keeps 2,592 runs affordable; the fastest
# dynamics here, the 12.5 ms motors, stay well inside RK4's stability and accuracy range
DT_SIM = 0.0025
REFS = {
    "hover": Trajectory3D(Hover((0.0, 0.0, 1.0)), ConstantYaw(0.0)),
    "step": Trajectory3D(SmoothStep((0, 0, 1), (1, -1, 1.5), 0.5, 2.0), ConstantYaw(0.0)),
    "circle": Trajectory3D(Circle((0, 0, 1), 1.0, 8.0, ramp_time=3.0), ConstantYaw(0.0)),
}


def _template(kind: str, airframe) -> ControllerConfig:
    return ControllerConfig(kind, kind, {}, dt_s=DT_C, filter_tau_s=derived_filter_tau(airframe))


def _wind(n: int) -> np.ndarray:
    """3 m/s along X_E plus a 1 m/s swing along Y_E at 0.5 Hz [m/s], per controller sample."""
    t = np.arange(n) * DT_C
    dist = np.zeros((n, 9))
    dist[:, 0] = 3.0
    dist[:, 1] = np.sin(math.pi * t)
    return dist


def test_every_preset_parameter_set_and_kind_flies_with_derived_gains() -> None:
    plant_specs = []
    for preset in PRESETS:
        for params in PARAMETER_SETS:
            af = make_airframe(preset, params)
            plant_specs.append((preset, params, af))
    wind = _wind(round(DURATION_S / DT_C) + 1)
    specs = []
    checked: set[str] = set()
    for preset, params, af in plant_specs:
        plant = Plant(af, effects=Effects())
        for kind in KINDS:
            cfg = derive(_template(kind, af), af)
            if params not in checked:  # derived gains pass the margin check, every loop
                bad = [c for c in check_loops(cfg, af.motor_time_constant_s) if not c.ok]
                assert not bad, (preset, params, kind, bad)
        checked.add(params)
        for kind in KINDS:
            cfg = derive(_template(kind, af), af)
            for ref_name, ref in REFS.items():
                for dist in (None, wind):
                    specs.append(
                        RunSpec(
                            plant,
                            cfg,
                            ref,
                            duration_s=DURATION_S,
                            dt_s=DT_SIM,
                            nominal=af,
                            dist=dist,
                            history_stride=round(DURATION_S / DT_SIM),
                            label={
                                "what": f"{preset}/{params}/{kind}/{ref_name}/"
                                f"{'wind' if dist is not None else 'calm'}"
                            },
                        )
                    )
    # the staged loop: one kernel for every rotor count (the vectorised loop would compile one
    # per rotor count; its numbers are the same bit for bit, tests/test_vector_loop.py)
    results = simulate_runs(specs, layout="staged")
    diverged = [r.spec.label["what"] for r in results if r.metrics[M_DIVERGED] > 0]
    assert not diverged, diverged
    # and they track: the 3-D error stays bounded (a 1 m circle flown by a slow outer loop lags,
    # it does not leave the neighbourhood)
    worst = max(r.metrics[E_POS * N_TRACK + M_MAXABS] for r in results)
    assert worst < 3.0


@pytest.mark.parametrize("kind", KINDS)
def test_crazyflie_derived_bandwidths_respect_the_motor(kind: str) -> None:
    """The 72 ms motor: the derived attitude bandwidth stays below 1 / tau (about 14 rad/s),
    and the shipped 12 rad/s would be refused for every law."""
    from dataclasses import replace

    from mfcbench.control.loop_checks import _with_bandwidth

    af = make_airframe("X4", "crazyflie")
    cfg = derive(_template(kind, af), af)
    w_att = cfg.gains["phi"].kd / 3
    assert w_att < 0.5 / af.motor_time_constant_s
    fast = _with_bandwidth(cfg, "attitude", 12.0)
    fast = replace(fast, gains={**fast.gains})
    checks = {c.channel: c for c in check_loops(fast, af.motor_time_constant_s)}
    assert not checks["phi"].ok


def test_a_law_derived_before_does_not_change_the_next_ones_bandwidths(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The margin-limited bandwidths are cached per law: ADRC with its observer given (the rule
    derives only the bandwidths) and ADRC with the rule's observer, on the same airframe, differ
    in their loops and must not share a bound; derived after the other, each is what it is
    derived alone (from empty caches)."""
    from mfcbench.control import tuning
    from mfcbench.control.config import ChannelGains

    af = make_airframe("X4", "os4")
    w_o = {"x": 4.0, "y": 4.0, "z": 4.0, "phi": 20.0, "theta": 20.0, "psi": 10.0}
    given = {ch: ChannelGains(0.0, 0.0, 0.0, observer_bandwidth=w) for ch, w in w_o.items()}
    laws = {  # (template, observer from the rule)
        "given": (ControllerConfig("ADRC", "adrc", given, dt_s=DT_C), False),
        "rule": (ControllerConfig("ADRC", "adrc", {}, dt_s=DT_C), True),
    }

    def fresh_caches() -> None:
        monkeypatch.setattr(tuning, "_CACHE", {})
        monkeypatch.setattr(tuning, "_LIMITED", {})

    alone = {}
    for name, (cfg, observer) in laws.items():
        fresh_caches()
        alone[name] = derive(cfg, af, observer=observer)
    assert alone["given"].gains["x"].kd != alone["rule"].gains["x"].kd  # the loops differ
    for first, then in (("given", "rule"), ("rule", "given")):
        fresh_caches()
        derive(laws[first][0], af, observer=laws[first][1])
        assert derive(laws[then][0], af, observer=laws[then][1]) == alone[then], (first, then)
