"""`mfcbench tune` on plug-in controllers: the search space a plug-in declares (the SE(3)
example's bandwidths) is searched within its bounds and improves a bad start; ``--only`` tunes
one controller and keeps the others' tuned values and records, with the result it has within
the full tuning; bad declared or overridden bounds are one-line errors naming file and field."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from mfcbench.cli import app
from mfcbench.control.plugin import BANDWIDTH_BOUNDS_RAD_S, Tunable
from mfcbench.scenario import ScenarioError, load_scenario, loads_scenario
from mfcbench.tune import tune_scenario
from mfcbench.tune.space import SpaceError, apply, plugin_space

pytest.importorskip("mfcbench_se3")

DATA = Path(__file__).parent / "data"
SCN = DATA / "tune-plugin.yaml"  # PID and SE3, both on a slow 0.6 rad/s position loop


def _result(c: dict[str, Any]) -> Any:
    return c["history"], c["best_cost"], c["parameters"]


@pytest.fixture(scope="module")
def full(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """Every controller of tune-plugin.yaml tuned (serial), files in a folder of their own."""
    tmp = tmp_path_factory.mktemp("plugtune")
    for name in ("tune.yaml", "tune-plugin.yaml"):
        shutil.copy(DATA / name, tmp / name)
    rec = tune_scenario(tmp / "tune-plugin.yaml", executor="serial").record
    return tmp, rec


def test_declared_space_searched_within_bounds_improves_bad_start(
    full: tuple[Path, dict[str, Any]],
) -> None:
    tmp, rec = full
    se3 = rec["controllers"]["SE3"]
    params = {p["path"]: p for p in se3["parameters"]}
    groups = ("position", "attitude", "yaw")
    assert list(params) == [f"params.bandwidth_rad_s.{g}" for g in groups]
    # the built-in laws' bandwidth bounds, the scenario's controller_bounds for SE3's attitude
    span = {g: (p["lo"], p["hi"]) for g in groups for p in [params[f"params.bandwidth_rad_s.{g}"]]}
    assert span["position"] == BANDWIDTH_BOUNDS_RAD_S["position"]
    assert span["yaw"] == BANDWIDTH_BOUNDS_RAD_S["yaw"]
    assert span["attitude"] == (4.0, 16.0)
    assert se3["history"][0]["values"]["params.bandwidth_rad_s.position"] == pytest.approx(0.6)
    for path, p in params.items():
        vals = [h["values"][path] for h in se3["history"]]
        assert p["lo"] <= min(vals) and max(vals) <= p["hi"], path
        assert len(set(vals)) > 5, path  # searched, not held
    assert se3["evaluations"] == rec["controllers"]["PID"]["evaluations"] == 10  # same budget
    assert se3["best_cost"] < 0.5 * se3["start_cost"]  # the 0.6 rad/s position loop was slow
    assert se3["best_cost"] == min(h["cost"] for h in se3["history"])
    tuned = load_scenario(tmp / "tune-plugin-tuned.yaml").controllers[1]
    got = tuned.params["bandwidth_rad_s"]  # type: ignore[union-attr]
    assert got == {g: params[f"params.bandwidth_rad_s.{g}"]["best"] for g in groups}
    assert "SE3" not in rec["skipped"]


def test_only_keeps_the_others_and_equals_the_full_result(
    full: tuple[Path, dict[str, Any]], tmp_path: Path
) -> None:
    src, rec = full
    names = ("tune.yaml", "tune-plugin.yaml", "tune-plugin-tuned.yaml", "tune-plugin-tuning.json")
    for name in names:
        shutil.copy(src / name, tmp_path / name)
    # mark the PID's tuned entry and record: --only SE3 must leave them as they are
    tuned_file = tmp_path / "tune-plugin-tuned.yaml"
    text = tuned_file.read_text()
    tuned = yaml.safe_load(text)
    tuned["controllers"][0]["gains"]["yaw"]["bandwidth_rad_s"] = 5.5
    tuned["controllers"][1]["params"]["bandwidth_rad_s"]["position"] = 7.0
    tuned_file.write_text(yaml.safe_dump(tuned, sort_keys=False))
    record_file = tmp_path / "tune-plugin-tuning.json"
    old = json.loads(record_file.read_text())
    old["controllers"]["PID"]["best_cost"] = 123.0
    del old["controllers"]["SE3"]
    record_file.write_text(json.dumps(old))
    res = CliRunner().invoke(
        app, ["tune", str(tmp_path / "tune-plugin.yaml"), "--only", "SE3", "--executor", "serial"]
    )
    assert res.exit_code == 0, res.output
    new = json.loads(record_file.read_text())
    assert new["controllers"]["PID"] == old["controllers"]["PID"]  # kept
    assert _result(new["controllers"]["SE3"]) == _result(rec["controllers"]["SE3"])  # = full
    assert new["updates"][-1]["controllers"] == ["SE3"]
    scn = load_scenario(tuned_file)
    assert scn.controllers[0].gains.yaw.bandwidth_rad_s == 5.5  # type: ignore[union-attr]
    full_se3 = load_scenario(src / "tune-plugin-tuned.yaml").controllers[1]
    assert scn.controllers[1].params == full_se3.params  # type: ignore[union-attr]
    # an unknown name, and an update with no tuned file to update: one line, exit 2
    bad = CliRunner().invoke(app, ["tune", str(tmp_path / "tune-plugin.yaml"), "--only", "LQR"])
    assert bad.exit_code == 2 and "--only: unknown controller 'LQR'" in bad.output
    assert len(bad.output.strip().splitlines()) == 1
    tuned_file.unlink()
    none = CliRunner().invoke(app, ["tune", str(tmp_path / "tune-plugin.yaml"), "--only", "PID"])
    assert none.exit_code == 2 and "tune every controller first" in none.output


def test_bad_bounds_are_located() -> None:
    text = SCN.read_text()
    good = "SE3: {params.bandwidth_rad_s.attitude: [4.0, 16.0]}"
    for new, want in [
        (
            "SE3: {params.bandwidth_rad_s.attitude: [16.0, 4.0]}",
            r"tune-plugin\.yaml:\d+:\d+ tuning\.controller_bounds\.SE3\.params\.bandwidth_rad_s"
            r"\.attitude: must be \[lo, hi\]",
        ),
        (
            "SE3: {params.bandwidth_rad_s.attitude: [0.0, 4.0]}",
            r"tuning\.controller_bounds\.SE3\.params\.bandwidth_rad_s\.attitude: must be \[lo, "
            r"hi\] with 0 < lo < hi",
        ),
        (
            "SE3: {params.bandwidth_rad_s.roll: [4.0, 16.0]}",
            r"controller_bounds\.SE3\.params\.bandwidth_rad_s\.roll: not a tunable parameter of "
            r"'SE3' \(params\.bandwidth_rad_s\.position",
        ),
        ("LQR: {gains.x.kp: [1.0, 2.0]}", r"controller_bounds\.LQR: unknown controller 'LQR'"),
        (
            "PID: {gains.position.bw: [1.0, 2.0]}",
            r"controller_bounds\.PID\.gains\.position\.bw: unknown parameter",
        ),
    ]:
        assert good in text
        with pytest.raises(ScenarioError, match=want):
            loads_scenario(text.replace(good, new), str(SCN))


def test_bad_declared_bounds_are_one_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(
        f"extends: {DATA / 'tune.yaml'}\n"
        "controllers:\n"
        "  - {name: P, kind: plugin, entry: 'tests.plugin_fixtures:BAD_TUNABLE'}\n"
    )
    res = CliRunner().invoke(app, ["validate", str(path)])
    assert res.exit_code == 2
    line = res.output.strip()
    assert len(line.splitlines()) == 1
    assert f"{path}:3:" in line and "controllers[0].entry" in line
    assert "tunable[0] 'kp': bounds of a log axis must be > 0" in line


def test_list_parameters_element_wise_and_linear_axis() -> None:
    entry = {"kind": "plugin", "name": "P", "params": {"gain": [81.0, 20.0], "offset": 0.5}}
    space = plugin_space(
        entry,
        [Tunable("gain", 10.0, 1000.0), Tunable("offset", -1.0, 1.0, "linear")],
        {"params.gain.1": [5.0, 50.0]},
    )
    assert [(p.path, p.lo, p.hi, p.start) for p in space] == [
        ("params.gain.0", 10.0, 1000.0, 81.0),
        ("params.gain.1", 5.0, 50.0, 20.0),
        ("params.offset", -1.0, 1.0, 0.5),
    ]
    assert [p.scale for p in space] == ["log10", "log10", "linear"]
    cand = apply(entry, space, np.array([2.0, np.log10(40.0), -0.25]))
    assert cand["params"] == {"gain": [100.0, pytest.approx(40.0)], "offset": -0.25}
    assert entry["params"]["gain"] == [81.0, 20.0]  # the original is left alone
    with pytest.raises(SpaceError, match=r"params\.missing: the plug-in declares it tunable"):
        plugin_space(entry, [Tunable("missing", 1.0, 2.0)])


def test_plugin_study_is_tuned_like_the_paper_study_and_judged_like_its_verdict() -> None:
    """scenarios/plugin-se3.yaml: the paper study's tuning settings, training set and built-in
    entries, so its built-in laws' tuned entries are the paper study's (each search depends on
    its own entry alone); SE3 tuned on its declared bandwidths with the same budget; the
    verdict file flies fair-verdict.yaml's held-out set (its cases, samples and seed)."""
    root = Path(__file__).parents[1] / "scenarios"
    study, paper = load_scenario(root / "plugin-se3.yaml"), load_scenario(root / "paper-study.yaml")
    assert study.tuning is not None and paper.tuning is not None
    same = ("objective", "budget", "population", "train", "seed", "bounds")
    assert study.tuning.model_dump(include=set(same)) == paper.tuning.model_dump(include=set(same))
    tuned = load_scenario(root / "plugin-se3-tuned.yaml")
    verdict = load_scenario(root / "fair-verdict.yaml")
    assert (tuned.seed, tuned.monte_carlo.samples) == (verdict.seed, verdict.monte_carlo.samples)
    assert [c.model_dump() for c in tuned.cases] == [c.model_dump() for c in verdict.cases]
    ours = [c.model_dump() for c in tuned.controllers]
    built_in = load_scenario(root / "paper-study-tuned.yaml").controllers
    assert ours[:6] == [c.model_dump() for c in built_in]
    rec = json.loads((root / "plugin-se3-tuning.json").read_text())["controllers"]
    se3 = rec["SE3"]
    assert se3["evaluations"] == rec["PID"]["evaluations"] == paper.tuning.budget
    best = {p["path"].rsplit(".", 1)[1]: p["best"] for p in se3["parameters"]}
    assert ours[6]["params"]["bandwidth_rad_s"] == best
