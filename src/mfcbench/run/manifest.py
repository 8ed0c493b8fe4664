"""The manifest of a results folder (manifest.json, written last: a folder with one is
complete): the scenario's text and fingerprints, seed and samples, each controller and case
(airframe, plant, disturbances, saturation limits for the report), every run, and where and
with what the runs were computed (executor, package versions, host, timings)."""

from __future__ import annotations

import datetime as _dt
import math
import os
import platform
import socket
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from .results import SCHEMA_VERSION


def _packages() -> dict[str, str]:
    """The versions of Python and of the packages that the numbers depend on."""
    out = {"python": sys.version.split()[0]}
    for name in ("numpy", "numba", "scipy", "pandas", "pydantic", "matplotlib", "distributed"):
        try:
            out[name] = _version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


def _version(name: str) -> str:
    """``metadata.version(name)`` read from the Version line of the metadata's header, without
    parsing all of it as e-mail (numpy's and scipy's carry their licences): 20 -> 7 ms for
    the manifest's packages."""
    dist = metadata.distribution(name)
    for line in (dist.read_text("METADATA") or "").splitlines():
        if line.startswith("Version:"):
            return line[len("Version:") :].strip()
        if not line:  # end of the header
            break
    return dist.version


def _controller_info(c: Any) -> dict[str, Any]:
    """Name, kind and period of a controller; a plug-in also gives its entry and the version
    of the distribution that provides it."""
    info: dict[str, Any] = {"name": c.name, "kind": c.kind, "dt_s": c.dt_s}
    entry = getattr(c, "entry", None)
    if entry is not None:
        from ..control.registry import plugin_distribution

        info["entry"] = entry
        dist = plugin_distribution(entry)
        if dist is not None:
            info["package"] = dist
    return info


def _case_info(scenario: Any, tasks: list[Any]) -> dict[str, Any]:
    """Airframe geometry, plant and disturbance summary of each case (for reports)."""
    from ..scenario import build_spec, describe_disturbances

    info: dict[str, Any] = {}
    for t in tasks:
        if t.case in info:
            continue
        spec = build_spec(scenario, t)
        af = spec.plant.airframe
        info[t.case] = {
            "airframe": af.name,
            "rotors": [[*r.position_m, r.spin] for r in af.rotors],
            "mass_kg": af.mass_kg,
            "model": spec.plant.model,
            "effects": spec.plant.effects.enabled() if spec.plant.model == "full" else [],
            "fault_time_s": spec.fault_time_s if math.isfinite(spec.fault_time_s) else None,
            "dt_s": spec.dt_s,
            "duration_s": spec.duration_s,
            "disturbances": describe_disturbances(scenario.case(t.case_index).disturbances),
            "limits": _limits(af),
            "history_period_s": spec.dt_s * scenario.simulation.history_stride,
        }
    return info


def _limits(af: Any) -> dict[str, Any]:
    """Saturation limits for the report's plots: rotor speeds [rad/s] and, per input of eq.
    (18), the range u = Theta Omega^2 can reach on that axis alone (every rotor at its speed
    limit on the side that helps): u_z [N], u_phi, u_theta, u_psi [N m]."""
    from ..airframe.allocation import mixer_matrix

    theta = mixer_matrix(af, np.ones(af.n_rotors))
    lo2, hi2 = af.omega_min_rad_s**2, af.omega_max_rad_s**2
    reach = np.stack([theta * lo2, theta * hi2])
    u_lo, u_hi = reach.min(axis=0).sum(axis=1), reach.max(axis=0).sum(axis=1)
    return {
        "omega_min_rad_s": af.omega_min_rad_s,
        "omega_max_rad_s": af.omega_max_rad_s,
        "u_min": [float(v) for v in u_lo],
        "u_max": [float(v) for v in u_hi],
    }


def build_manifest(
    *,
    scenario: Any,
    path: Path,
    tasks: list[Any],
    text: str,
    sources: list[tuple[str, str]],
    digest: str,
    parsed: str,
    used_seed: int,
    n_samples: int,
    runs: list[dict[str, Any]],
    executor: str,
    n_workers: int,
    wall_s: float,
    simulate_s: float,
    resumed: bool,
) -> dict[str, Any]:
    """The manifest of a completed run of ``scenario`` (``path``: its file, ``text`` and
    ``sources``: what it is made of, ``digest`` and ``parsed``: its fingerprints)."""
    manifest: dict[str, Any] = {
        "schema_version": SCHEMA_VERSION,
        "mfcbench_version": __version__,
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "scenario": {
            "name": scenario.name,
            "file": path.name,
            "sha256": digest,
            "parsed_sha256": parsed,
            "text": text,
            "sources": [{"file": n, "text": t} for n, t in sources[1:]],
        },
        "seed": used_seed,
        "samples": n_samples,
        "cases": list(dict.fromkeys(t.case for t in tasks)),
        "controllers": [_controller_info(c) for c in scenario.controllers],
        "case_info": _case_info(scenario, tasks),
        "report": {"reference_controller": scenario.reference_controller()},
        "runs": runs,
        "executor": executor,
        "workers": n_workers,
        "packages": _packages(),
        "host": {
            "hostname": socket.gethostname(),
            "platform": platform.platform(),
            "machine": platform.machine(),
            "cpu_count": os.cpu_count(),
        },
        "timings": {
            "wall_s": wall_s,
            "simulate_s": round(simulate_s, 3),
            "resumed": resumed,
        },
    }
    return manifest
