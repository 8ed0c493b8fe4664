"""`extends: base.yaml`: a base scenario plus variations, with errors located in the right file."""

from __future__ import annotations

from pathlib import Path

import pytest

from mfcbench.run import RunDir, run_scenario
from mfcbench.scenario import (
    ScenarioError,
    flat_text,
    load_scenario,
    load_scenario_sources,
    loads_scenario,
    sources_hash,
)

DATA = Path(__file__).resolve().parent / "data"


def test_child_replaces_top_level_keys_of_its_base() -> None:
    base = load_scenario(DATA / "mc.yaml")
    child, sources = load_scenario_sources(DATA / "mc-calm.yaml")
    assert [n for n, _ in sources] == [str(DATA / "mc-calm.yaml"), str(DATA / "mc.yaml")]
    assert child.name == "runner test, calm and gusty variation"
    assert [c.name for c in child.cases] == ["calm", "gust"]
    assert child.monte_carlo.samples == 2
    assert [c.name for c in child.controllers] == [c.name for c in base.controllers]
    assert child.simulation == base.simulation
    # one self-contained text for remote workers, same scenario
    assert loads_scenario(flat_text(sources), "flat.yaml") == child
    assert sources_hash(sources) != sources_hash(sources[1:])


def _write(tmp: Path, name: str, text: str) -> Path:
    path = tmp / name
    path.write_text(text)
    return path


def test_errors_name_the_file_they_are_in(tmp_path: Path) -> None:
    base = (DATA / "mc.yaml").read_text().replace("duration_s: 3.0", "duration_s: -3.0")
    _write(tmp_path, "base.yaml", base)
    child = _write(tmp_path, "child.yaml", "extends: base.yaml\nname: child\n")
    with pytest.raises(ScenarioError) as err:
        load_scenario(child)
    line = next(i for i, t in enumerate(base.splitlines(), 1) if "duration_s: -3.0" in t)
    assert str(err.value).startswith(f"{tmp_path / 'base.yaml'}:{line}:")
    assert "simulation.duration_s" in str(err.value)
    good = _write(tmp_path, "good.yaml", (DATA / "mc.yaml").read_text())
    bad_child = _write(tmp_path, "c2.yaml", f"extends: {good.name}\nseed: -1\n")
    with pytest.raises(ScenarioError, match=r"c2.yaml:2:7 seed: must be >= 0"):
        load_scenario(bad_child)


def test_missing_base_and_cycles_are_refused(tmp_path: Path) -> None:
    missing = _write(tmp_path, "m.yaml", "name: x\nextends: nowhere.yaml\n")
    with pytest.raises(ScenarioError, match=r"m.yaml:2:10 extends: cannot read nowhere.yaml"):
        load_scenario(missing)
    _write(tmp_path, "a.yaml", "extends: b.yaml\nname: a\n")
    b = _write(tmp_path, "b.yaml", "extends: a.yaml\nname: b\n")
    with pytest.raises(ScenarioError, match="cycle"):
        load_scenario(b)


def test_an_extended_scenario_runs_the_same_on_every_executor(tmp_path: Path) -> None:
    child = DATA / "mc-calm.yaml"
    serial = run_scenario(child, out=tmp_path / "s", executor="serial")
    proc = run_scenario(child, out=tmp_path / "p", executor="process", workers=2)
    assert (tmp_path / "s" / "metrics.csv").read_bytes() == (
        tmp_path / "p" / "metrics.csv"
    ).read_bytes()
    man = RunDir(serial.run_dir.path).manifest
    assert man["scenario"]["sources"][0]["text"] == (DATA / "mc.yaml").read_text()
    assert proc.n_runs == 2 * 2 * 2
