"""Reproducibility manifest: versions, scenario digest, tolerances, seeds and run time.

The manifest is plain JSON-ready data; it is written into ``results.json`` and shown
at the end of the HTML and PDF reports so that a reader can rerun the same analysis.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import platform
import sys
from importlib import metadata
from typing import Any

__all__ = ["DEPENDENCIES", "package_versions", "digest_of", "build_manifest"]

#: Distributions whose versions are recorded (the package first, then its dependencies).
DEPENDENCIES: tuple[str, ...] = (
    "robustyaw",
    "numpy",
    "scipy",
    "control",
    "cvxpy",
    "clarabel",
    "matplotlib",
    "shapely",
    "jinja2",
    "reportlab",
    "tqdm",
    "tomli-w",
)


def package_versions(names: tuple[str, ...] = DEPENDENCIES) -> dict[str, str | None]:
    """Installed version of each distribution in ``names`` (``None`` when not installed).

    Examples
    --------
    >>> v = package_versions(("numpy", "no-such-distribution-xyz"))
    >>> v["numpy"] is not None, v["no-such-distribution-xyz"] is None
    (True, True)
    """
    out: dict[str, str | None] = {}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def digest_of(data: Any) -> str:
    """SHA-256 of the canonical JSON form of ``data`` (sorted keys, no whitespace).

    Used when the scenario object does not provide its own ``digest()``.

    Examples
    --------
    >>> digest_of({"b": 1, "a": [1.0, 2]}) == digest_of({"a": [1.0, 2], "b": 1})
    True
    >>> len(digest_of({}))
    64
    """
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _utc_now() -> _dt.datetime:
    return _dt.datetime.now(_dt.timezone.utc)


def build_manifest(study: Any, *, command: list[str] | None = None) -> dict[str, Any]:
    """The reproducibility manifest of a study (the scenario itself is not repeated).

    Parameters
    ----------
    study : StudyResults
    command : list of str, optional
        The command line (default ``sys.argv``).
    """
    t = study.timings
    return {
        "scenario_name": study.scenario.name,
        "scenario_digest": study.scenario.digest(),
        "versions": package_versions(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "command": list(sys.argv if command is None else command),
        "settings": {**study.settings.to_dict(), "jobs": study.jobs},
        "seeds": {"monte_carlo": study.settings.seed, "design": study.settings.seed,
                  "worst_member_search": study.settings.seed},
        "finished_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "run_time_s": t.get("wall_s"),
        "cpu_time_s": t.get("cpu_s"),
        "step_times_s": dict(t.get("tasks_wall_s", {})),
        "step_cpu_times_s": dict(t.get("tasks_cpu_s", {})),
        "unavailable_sections": [f"{k}: {v}" for k, v in study.reasons.items()],
    }
