"""Controller plug-ins: discovery, checks with one-line errors, parameters in scenario files
(file:line), the JSON Schema, and the compiled stage through a stepper."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mfcbench as mb
from mfcbench.control.plugin import NXH
from mfcbench.control.plugin_config import PluginControllerConfig, PluginParamsError
from mfcbench.control.registry import PluginError, compile_plugin, installed_plugins, load_plugin
from mfcbench.control.stepper import ControllerStepper, reference_row, xhat_from_state
from mfcbench.scenario import ScenarioError, loads_scenario, scenario_json_schema

FIX = "tests.plugin_fixtures"
HAVE_SE3 = "se3" in installed_plugins()


def _stepper(name: str, **params: float) -> ControllerStepper:
    cfg = PluginControllerConfig(name="C", entry=f"{FIX}:{name}", params=params, dt_s=0.01)
    return ControllerStepper(cfg, mb.make_airframe("X4", "f450"))


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("no_such_name", r"no controller plug-in named 'no_such_name' .*installed: "),
        ("no_such_pkg.mod:X", r"cannot import module 'no_such_pkg.mod'"),
        (f"{FIX}:MISSING", r"module 'tests.plugin_fixtures' has no 'MISSING'"),
        (f"{FIX}:NOT_A_PLUGIN", r"is a int, not a mfcbench.control.plugin.ControllerPlugin"),
        (f"{FIX}:THREE_ARGS", r"'three_args'.*step must take 8 arguments \(t, xhat, ref_row, "),
        ("bad entry:", r"expected 'package.module:NAME'"),
    ],
)
def test_a_bad_plugin_is_named_in_one_line(entry: str, message: str) -> None:
    with pytest.raises(PluginError, match=message) as info:
        load_plugin(entry)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("BAD_TYPES", r"'bad_types'.*step does not compile .*no_such_attribute"),
        ("NO_STATUS", r"'no_status'.*it must return an int status"),
    ],
)
def test_a_step_that_does_not_compile_is_named_without_numba_traceback(
    name: str, message: str
) -> None:
    with pytest.raises(PluginError, match=message) as info:
        compile_plugin(f"{FIX}:{name}")
    text = str(info.value)
    assert "\n" not in text and "numba/" not in text and "During:" not in text


def test_the_stepper_calls_the_compiled_step_and_allocates() -> None:
    """At the reference and level: u = (m g, 0, 0, 0) exactly, delivered by the eq. (18)
    allocation as four equal hover speeds sqrt(m g / (4 b))."""
    st = _stepper("PD")
    af = st.airframe
    omega = st.update(0.0, np.zeros(NXH), reference_row([0, 0, 0]))
    w_hover = af.hover_speed_rad_s()
    assert np.allclose(omega, w_hover, rtol=1e-12)
    assert st.u[0] == pytest.approx(af.mass_kg * 9.81, rel=1e-12)
    # 0.1 m low: u_z = m (g + kp 0.1)
    st.update(
        0.01,
        xhat_from_state([0, 0, -0.1], [0, 0, 0], [0, 0, 0], euler=[0, 0, 0]),
        reference_row([0, 0, 0]),
    )
    assert st.u[0] == pytest.approx(af.mass_kg * (9.81 + 0.4), rel=1e-12)


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("RAISES", r"'raises' at t = 0.02 s: step raised ValueError: gain schedule exhausted"),
        ("NAN", r"'nan' at t = 0.02 s: step left NaN, infinity or an unwritten entry in cmd"),
        ("STATUS", r"'status' at t = 0.02 s: step returned status 7"),
    ],
)
def test_a_step_that_fails_at_run_time_is_reported(name: str, message: str) -> None:
    st = _stepper(name, fail_after_s=0.02)
    st.update(0.0, np.zeros(NXH), reference_row([0, 0, 0]))
    with pytest.raises(PluginError, match=message):
        st.update(0.02, np.zeros(NXH), reference_row([0, 0, 0]))


def test_quaternion_and_euler_states_agree() -> None:
    """xhat from a quaternion (x, y, z, w) of R = Rz(psi) Ry(theta) Rx(phi) equals xhat from
    the angles; Euler rates by eq. (3)."""
    phi, theta, psi = 0.2, -0.3, 2.5
    h = 0.5
    qx = (math.sin(h * phi), 0.0, 0.0, math.cos(h * phi))
    qy = (0.0, math.sin(h * theta), 0.0, math.cos(h * theta))
    qz = (0.0, 0.0, math.sin(h * psi), math.cos(h * psi))

    def mul(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, ...]:
        ax, ay, az, aw = a
        bx, by, bz, bw = b
        return (
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        )

    q = mul(mul(qz, qy), qx)
    a = xhat_from_state([1, 2, 3], [0, 0, 0], [0.1, 0.2, 0.3], quaternion=q)
    b = xhat_from_state([1, 2, 3], [0, 0, 0], [0.1, 0.2, 0.3], euler=[phi, theta, psi])
    assert np.allclose(a, b, atol=1e-12)
    assert b[14] == pytest.approx((math.sin(phi) * 0.2 + math.cos(phi) * 0.3) / math.cos(theta))


def test_params_are_checked_by_the_plugins_model() -> None:
    cfg = PluginControllerConfig(name="C", entry=f"{FIX}:PD", params={"kp": -1, "bogus": 1})
    with pytest.raises(PluginParamsError) as info:
        cfg.validate()
    locs = [loc for loc, _ in info.value.items]
    assert ("kp",) in locs and ("bogus",) in locs


SCENARIO = """\
name: plug-in test
simulation: {dt_s: 0.001, duration_s: 1.0}
controllers:
  - name: mine
    kind: plugin
    entry: "tests.plugin_fixtures:PD"
    params:
      kp: 2.0
      kd: -3.0
"""


def test_scenario_params_error_points_at_the_line() -> None:
    with pytest.raises(ScenarioError) as info:
        loads_scenario(SCENARIO, "s.yaml")
    assert str(info.value).startswith("s.yaml:9:11 controllers[0].params.kd: ")
    assert "greater than 0" in str(info.value)


def test_scenario_entry_error_points_at_the_line() -> None:
    text = SCENARIO.replace("tests.plugin_fixtures:PD", "tests.plugin_fixtures:NOPE")
    with pytest.raises(ScenarioError, match=r"^s.yaml:6:12 controllers\[0\].entry: plug-in"):
        loads_scenario(text, "s.yaml")


def test_a_good_scenario_gives_the_plugin_config() -> None:
    scn = loads_scenario(SCENARIO.replace("-3.0", "3.0"), "s.yaml")
    cfg = scn.controllers[0].config()
    assert isinstance(cfg, PluginControllerConfig)
    assert cfg.entry == "tests.plugin_fixtures:PD" and cfg.params == {"kp": 2.0, "kd": 3.0}


@pytest.mark.skipif(not HAVE_SE3, reason="examples/mfcbench-se3 not installed")
def test_schema_merges_the_installed_plugins_params() -> None:
    """Only on request (the committed schema file is the same on every machine)."""
    assert "allOf" not in scenario_json_schema()["$defs"]["PluginController"]
    schema = scenario_json_schema(plugins=True)
    plugin = schema["$defs"]["PluginController"]
    assert "se3" in plugin["properties"]["entry"]["examples"]
    (branch,) = [b for b in plugin["allOf"] if b["if"]["properties"]["entry"]["const"] == "se3"]
    props = branch["then"]["properties"]["params"]["properties"]
    assert {"position_gain", "attitude_gain"} <= set(props)


def test_unraisable_messages_stay_with_their_thread() -> None:
    """Batches on several threads (the threads executor) each collect the errors of their own
    plug-in steps (numba reports them from the thread that ran the step); the hook is the
    previous one again afterwards."""
    import sys
    import threading
    import types as pytypes

    from mfcbench.control.registry import capture_unraisable

    before = sys.unraisablehook
    inside = threading.Barrier(2)
    reported = threading.Barrier(2)
    got: dict[str, list[str]] = {}

    def batch(name: str) -> None:
        with capture_unraisable() as caught:
            inside.wait()  # both threads capture at once
            info = pytypes.SimpleNamespace(exc_value=ValueError(f"from {name}"))
            sys.unraisablehook(info)  # type: ignore[arg-type]
            reported.wait()
        got[name] = caught

    threads = [threading.Thread(target=batch, args=(n,)) for n in ("a", "b")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert got == {"a": ["ValueError: from a"], "b": ["ValueError: from b"]}
    assert sys.unraisablehook is before
