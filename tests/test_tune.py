"""`mfcbench tune`: deterministic for a seed and on two executors, improves a bad start,
respects the bounds, writes a valid tuned scenario; the search space of each law."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from mfcbench.cli import app
from mfcbench.scenario import ScenarioError, load_scenario, loads_scenario
from mfcbench.tune import search_space, tune_scenario
from mfcbench.tune.space import apply

DATA = Path(__file__).parent / "data"
TUNE = DATA / "tune.yaml"


SHIPPED = Path(__file__).parents[1] / "scenarios" / "monte-carlo.yaml"


def _shipped_study(tmp: Path) -> Path:
    """The shipped Monte Carlo study, shortened to 4 s, with a tiny tuning block for PID."""
    path = tmp / "mc-tune.yaml"
    path.write_text(
        f"""extends: {SHIPPED}
simulation: {{dt_s: 0.001, duration_s: 4.0}}
tuning:
  objective: {{metric: pos3d.rmse_ss, penalties: [{{metric: u_phi.chattering, weight: 1e-6}}]}}
  budget: 10
  population: 5
  train: {{samples: 2, seed: 11}}
  holdout: {{samples: 100, seed: 12}}
  seed: 4
  controllers: [PID]
"""
    )
    return path


def _result(rec: dict[str, Any]) -> Any:
    return {
        n: (c["history"], c["best_cost"], c["parameters"]) for n, c in rec["controllers"].items()
    }


def test_shipped_study_same_seed_same_result_on_two_executors(tmp_path: Path) -> None:
    src = _shipped_study(tmp_path)
    a = tune_scenario(src, out_dir=tmp_path / "a", executor="serial").record
    b = tune_scenario(src, out_dir=tmp_path / "b", executor="serial").record
    assert _result(a) == _result(b)
    c = tune_scenario(src, out_dir=tmp_path / "c", executor="process", workers=2).record
    assert _result(c) == _result(a)
    assert a["controllers"]["PID"]["evaluations"] == 10
    tuned_a = (tmp_path / "a" / "mc-tune-tuned.yaml").read_text()
    assert tuned_a == (tmp_path / "c" / "mc-tune-tuned.yaml").read_text()


@pytest.fixture(scope="module")
def serial_runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """tune.yaml: a slow PID and an ADRC tuned side by side (serial)."""
    tmp = tmp_path_factory.mktemp("tune")
    return tmp, tune_scenario(TUNE, out_dir=tmp / "serial0", executor="serial").record


def test_improves_a_bad_start_within_the_bounds(
    serial_runs: tuple[Path, dict[str, Any]], tmp_path: Path
) -> None:
    tmp, rec = serial_runs
    pid = rec["controllers"]["PID"]
    assert pid["evaluations"] == 10 and pid["generations"] == 1  # budget 10, population 5
    assert pid["history"][0]["values"]["gains.position.bandwidth_rad_s"] == pytest.approx(0.6)
    assert pid["best_cost"] < 0.5 * pid["start_cost"]  # the 0.6 rad/s position loop was slow
    assert pid["best_cost"] == min(h["cost"] for h in pid["history"])
    for p in pid["parameters"]:
        vals = [h["values"][p["path"]] for h in pid["history"]]
        assert p["lo"] <= min(vals) and max(vals) <= p["hi"], p["path"]
    bw = {p["path"]: p for p in pid["parameters"]}["gains.position.bandwidth_rad_s"]
    assert (bw["lo"], bw["hi"]) == (0.3, 3.0)  # the scenario's bounds replace the default
    # the tuned scenario: extends the original, held-out seed and samples, the best values
    tuned = load_scenario(tmp / "serial0" / "tune-tuned.yaml")
    assert tuned.seed == 12 and tuned.monte_carlo.samples == 3
    assert [c.name for c in tuned.cases] == ["calm"]  # the held-out cases
    assert tuned.output.history_cases == []  # gust is not flown there
    assert [c.name for c in tuned.controllers] == ["PID", "ADRC"]
    best = {p["path"]: p["best"] for p in pid["parameters"]}
    got = tuned.controllers[0].gains.position
    assert got is not None and got.bandwidth_rad_s == best["gains.position.bandwidth_rad_s"]
    on_disk = json.loads((tmp / "serial0" / "tune-tuning.json").read_text())
    assert on_disk["controllers"]["PID"]["best_cost"] == pid["best_cost"]
    # PID tuned alone searches exactly as beside ADRC (their generations share one batch)
    alone = tmp_path / "pid.yaml"
    alone.write_text(TUNE.read_text() + "  controllers: [PID]\n")
    solo = tune_scenario(alone, out_dir=tmp_path, executor="serial").record
    assert _result(solo)["PID"] == _result(rec)["PID"]
    # ADRC not tuned there: it keeps its derived values, written in (the start of its search)
    kept = load_scenario(tmp_path / "pid-tuned.yaml").controllers[1]
    start = rec["controllers"]["ADRC"]["history"][0]["values"]
    observer = kept.observer.bandwidth_rad_s.position  # type: ignore[union-attr]
    assert observer == pytest.approx(start["observer.bandwidth_rad_s.position"])
    assert rec["derived"] == {"ADRC": ["gains", "observer"]}


def test_search_space_of_every_law() -> None:
    from mfcbench.scenario.models import TuningSpec
    from mfcbench.tune.search_setup import complete_entries

    scn = load_scenario(Path(__file__).parents[1] / "scenarios" / "paper-study.yaml")
    # the shipped study derives its gains: the tuner starts from the derived values
    tuning = TuningSpec.model_validate(
        {"objective": {"metric": "pos3d.rmse"}, "train": {"seed": 1}, "holdout": {"seed": 2}}
    )
    completed, _, skipped = complete_entries(scn, tuning)
    named = {e["name"]: e for e in completed if e["name"] not in skipped}
    spaces = {n: search_space(e) for n, e in named.items()}
    paths = {n: [p.path for p in s] for n, s in spaces.items()}
    gains = [f"gains.{g}.bandwidth_rad_s" for g in ("position", "attitude", "yaw")]
    assert paths["PID"] == gains
    assert paths["iPID"] == [*gains, "estimator.window"]
    assert paths["SMC"] == gains + [
        f"sliding.{k}.{g}"
        for k in ("ks", "boundary_layer")
        for g in ("position", "attitude", "yaw")
    ]
    assert paths["SMC-MFC"] == paths["SMC"] + ["estimator.window"]
    assert paths["ADRC"][3:] == [
        f"observer.bandwidth_rad_s.{g}" for g in ("position", "attitude", "yaw")
    ]
    adrc = {p.path: p for p in spaces["ADRC"]}
    dt = scn.controllers[-1].dt_s
    assert adrc["observer.bandwidth_rad_s.attitude"].hi <= 0.9 * math.pi / dt  # Nyquist cap
    window = {p.path: p for p in spaces["iPID"]}["estimator.window"]
    decoded = {window.decode(u) for u in np.linspace(*window.bounds, 200)}
    assert decoded == set(range(3, 42, 2))  # every odd window, nothing else
    # a candidate is a valid controller entry
    entry = named["SMC-MFC"]
    u = [p.bounds[1] for p in spaces["SMC-MFC"]]
    cand = apply(entry, spaces["SMC-MFC"], np.array(u))
    assert cand["estimator"]["window"] == 41 and cand["sliding"]["ks"]["attitude"] == 50.0
    assert entry["estimator"]["window"] == 21  # the original is left alone


def test_tuning_block_errors_are_located() -> None:
    text = TUNE.read_text()
    with pytest.raises(ScenarioError, match=r"tuning\.holdout\.seed: must differ from train"):
        loads_scenario(text.replace("seed: 12", "seed: 11"), "t.yaml")
    with pytest.raises(ScenarioError, match=r"tuning\.train\.cases\[0\]: unknown case 'windy'"):
        loads_scenario(text.replace("train: {cases: [gust]", "train: {cases: [windy]"), "t.yaml")
    with pytest.raises(ScenarioError, match=r"tuning\.objective\.metric: unknown metric"):
        loads_scenario(text.replace("metric: pos3d.rmse,", "metric: pos3d.rms,"), "t.yaml")
    with pytest.raises(ScenarioError, match=r"tuning\.bounds\.gains\.position\.bw: unknown"):
        loads_scenario(text.replace("position.bandwidth_rad_s:", "position.bw:"), "t.yaml")
    with pytest.raises(ScenarioError, match=r"tuning\.budget: must be >= 2 x population"):
        loads_scenario(text.replace("budget: 10", "budget: 9"), "t.yaml")


def test_cli_tune_without_tuning_block(tmp_path: Path) -> None:
    path = tmp_path / "plain.yaml"
    path.write_text(TUNE.read_text().split("tuning:")[0])
    res = CliRunner().invoke(app, ["tune", str(path), "--executor", "serial"])
    assert res.exit_code == 2
    assert res.output.strip() == f"error: {path}: no tuning: block (docs/tuning.md)"
    assert not list(tmp_path.glob("*-tuned.yaml"))


def test_tuned_file_obeys_the_schema(serial_runs: tuple[Path, dict[str, Any]]) -> None:
    import jsonschema
    import yaml

    from mfcbench.scenario import scenario_json_schema

    text = (serial_runs[0] / "serial0" / "tune-tuned.yaml").read_text()
    assert text.startswith("# yaml-language-server: $schema=../schema/scenario.schema.json\n")
    jsonschema.Draft202012Validator(scenario_json_schema()).validate(yaml.safe_load(text))


def test_search_space_takes_the_given_alphas() -> None:
    entry = {"kind": "ipid", "name": "iPID", "dt_s": 0.005, "alpha": {"x": 9.81, "z": 0.8},
             "gains": {"position": {"bandwidth_rad_s": 2.0}}}  # fmt: skip
    space = {p.path: p for p in search_space(entry)}
    assert set(space) == {"gains.position.bandwidth_rad_s", "alpha.x", "alpha.z"}
    assert (space["alpha.z"].lo, space["alpha.z"].hi) == pytest.approx((0.08, 8.0))


def test_derived_parts_are_written_in_and_tuned() -> None:
    """A controller that leaves its gains, sliding term or observer to the derived-gains rule
    is tuned from exactly what it would fly: the completed entry builds the same controller
    as ControllerSpec.config(nominal), and its search space holds the derived parts."""
    from mfcbench.tune.search_setup import complete_entries

    text = TUNE.read_text().split("controllers:")[0] + (
        "controllers:\n"
        "  - {name: SMC-MFC, kind: smc_mfc, dt_s: 0.01}\n"
        "  - {name: ADRC, kind: adrc, dt_s: 0.01}\n"
        + "disturbances:"
        + TUNE.read_text().split("disturbances:", 1)[1]
    )
    scn = loads_scenario(text, "derived.yaml")
    entries, derived, skipped = complete_entries(scn, scn.tuning)
    assert derived == {
        "SMC-MFC": ["gains", "sliding", "estimator.filter_tau_s"],
        "ADRC": ["gains", "observer"],
    }
    assert skipped == {}
    nominal = scn.case(0).airframe.build(extra=scn.nominal.overrides)
    for spec, entry in zip(scn.controllers, entries, strict=True):
        want_cfg = spec.config(nominal)
        got_cfg = (
            loads_scenario(
                text.split("controllers:")[0] + "controllers: [" + json.dumps(entry) + "]\n",
                "completed.yaml",
            )
            .controllers[0]
            .config(nominal)
        )
        assert got_cfg.filter_tau_s == pytest.approx(want_cfg.filter_tau_s, rel=1e-12)
        want, got = want_cfg.gains, got_cfg.gains
        for ch, g in want.items():
            for field in ("kp", "ki", "kd", "ks", "phi", "observer_bandwidth"):
                assert getattr(got[ch], field) == pytest.approx(getattr(g, field), rel=1e-12)
        paths = {p.path for p in search_space(entry, scn.tuning.bounds)}
        assert "gains.position.bandwidth_rad_s" in paths
        part = "sliding.ks.position" if spec.kind == "smc_mfc" else "observer.bandwidth_rad_s.yaw"
        assert part in paths


def test_geometric_mean_weighs_runs_by_their_relative_change() -> None:
    """geomean: exp(mean(log c)); halving a millimetre-level run counts as much as halving a
    metre-level one, where the mean sees only the large run. A bad name is located."""
    from mfcbench.tune.objective import aggregate

    assert aggregate([0.002, 0.8], "geomean") == pytest.approx(math.sqrt(0.002 * 0.8))
    assert aggregate([0.001, 0.8], "geomean") == pytest.approx(aggregate([0.002, 0.4], "geomean"))
    assert aggregate([0.001, 0.8], "mean") > aggregate([0.002, 0.4], "mean")
    assert aggregate([1.0, 2.0, 9.0], "median") == 2.0
    with pytest.raises(ScenarioError, match=r"tuning\.objective\.aggregate: must be mean, median"):
        loads_scenario(
            TUNE.read_text().replace("metric: pos3d.rmse,", "metric: pos3d.rmse, aggregate: gm,"),
            "t.yaml",
        )


def test_fair_verdict_judges_the_training_cases_on_held_out_samples() -> None:
    """scenarios/fair-verdict.yaml: the tuned controllers of the paper study, the cases the
    tuning trained on (same definitions), >= 100 samples, a seed the tuning never used."""
    root = Path(__file__).parents[1] / "scenarios"
    study = load_scenario(root / "paper-study.yaml")
    tuned_path = root / "paper-study-tuned.yaml"
    if not tuned_path.exists():
        pytest.skip("paper-study-tuned.yaml not written yet (make tune STUDY=paper-study)")
    tuned = load_scenario(tuned_path)
    verdict = load_scenario(root / "fair-verdict.yaml")
    spec = study.tuning
    assert spec is not None and spec.train.cases is not None
    assert verdict.seed != spec.train.seed and verdict.monte_carlo.samples >= 100
    names = [c.name for c in study.cases]
    for i, case in enumerate(verdict.cases):
        assert case.name == spec.train.cases[i]
        j = names.index(case.name)
        got, want = verdict.case(i), study.case(j)
        for part in ("airframe", "plant", "disturbances", "latency", "sensors", "estimation"):
            assert getattr(got, part) == getattr(want, part), (case.name, part)
        assert verdict.case(i).estimation.kind == "ekf"
    assert [c.model_dump() for c in verdict.controllers] == [
        c.model_dump() for c in tuned.controllers
    ]
    assert verdict.report.reference_controller == "PID"


def test_rule_space_tunes_one_set_of_multipliers_for_every_airframe(tmp_path: Path) -> None:
    """``space: rule``: the search starts at the file's multipliers (1 where the file gives
    none), improves the slowed PID, stays within the bounds, and the tuned file gives each
    airframe its own derived bandwidths times the one tuned multiplier."""
    src = DATA / "tune-rule.yaml"
    rec = tune_scenario(src, out_dir=tmp_path, executor="serial").record
    pid, adrc = rec["controllers"]["PID"], rec["controllers"]["ADRC"]
    start = pid["history"][0]["values"]
    assert start["rule_scale.bandwidth.position"] == pytest.approx(0.25)
    assert start["rule_scale.bandwidth.attitude"] == pytest.approx(1.0)
    assert {p["path"] for p in adrc["parameters"]} == {
        f"rule_scale.{part}.{g}"
        for part in ("bandwidth", "observer")
        for g in ("position", "attitude", "yaw")
    }
    assert pid["best_cost"] < 0.7 * pid["start_cost"]  # the quarter-speed position loop
    for c in (pid, adrc):
        for p in c["parameters"]:
            vals = [h["values"][p["path"]] for h in c["history"]]
            assert p["lo"] <= min(vals) and max(vals) <= p["hi"], p["path"]
    tuned = load_scenario(tmp_path / "tune-rule-tuned.yaml")
    spec = tuned.controllers[0]
    assert spec.gains is None and spec.rule_scale is not None
    m = spec.rule_scale.factors()["bandwidth"]
    best = {p["path"]: p["best"] for p in pid["parameters"]}
    assert m["position"] == best["rule_scale.bandwidth.position"]
    widths = []
    for i in range(len(tuned.cases)):
        af = tuned.case(i).airframe.build(extra=tuned.nominal.overrides)
        rule = spec.model_copy(update={"rule_scale": None}).config(af)
        got = spec.config(af)
        for ch, grp in (("x", "position"), ("phi", "attitude"), ("psi", "yaw")):
            assert got.gains[ch].kd == pytest.approx(m[grp] * rule.gains[ch].kd, rel=1e-12)
        widths.append(got.gains["phi"].kd)
    assert widths[0] != pytest.approx(widths[1], rel=0.05)  # each airframe its own rule
    # the space is a setting of the search: --only on the absolute space is refused
    other = tmp_path / "tune-rule.yaml"
    other.write_text(src.read_text().replace("space: rule", "space: absolute"))
    with pytest.raises(ValueError, match=r"other settings \(space differ"):
        tune_scenario(other, out_dir=tmp_path, executor="serial", only=["ADRC"])
