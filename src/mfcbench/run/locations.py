"""Where results folders live: the default root, the time-stamped name of a new folder, and
the most recently created complete folder (what ``report`` and ``findings`` read when no
folder is given)."""

from __future__ import annotations

import datetime as _dt
import re
from pathlib import Path

from .results import ResultsError, check_manifest, read_json_file

DEFAULT_RESULTS_ROOT = Path("results")


def _slug(text: str) -> str:
    """A scenario name as a folder name: lower case, dashes, at most 40 characters."""
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-").lower()[:40] or "run"


def default_out_dir(name: str, root: Path = DEFAULT_RESULTS_ROOT) -> Path:
    """A new time-stamped results folder name under ``root``: <YYYYmmdd-HHMMSS>-<name>."""
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    out_dir = root / f"{stamp}-{_slug(name)}"
    k = 1
    while out_dir.exists():
        out_dir = root / f"{stamp}-{_slug(name)}-{k}"
        k += 1
    return out_dir


def _created(folder: Path) -> tuple[float, str] | None:
    """(creation time, name) of a complete results folder from its manifest, None otherwise."""
    if not (folder / "metrics.csv").is_file():
        return None
    try:
        man = check_manifest(read_json_file(folder / "manifest.json"), folder / "manifest.json")
        stamp = _dt.datetime.fromisoformat(str(man["created_utc"])).timestamp()
    except (ResultsError, KeyError, ValueError, OverflowError):
        return None
    return stamp, folder.name


def latest_run(root: Path = DEFAULT_RESULTS_ROOT) -> Path | None:
    """The most recently created complete results folder under ``root`` (by the manifest's
    ``created_utc``, not by name: ``--out`` folders may be named anything)."""
    if not root.is_dir():
        return None
    found = []
    for p in root.iterdir():
        if p.is_dir():
            key = _created(p)
            if key is not None:
                found.append((key, p))
    return max(found)[1] if found else None
