"""robustyaw: robust-control analysis of launch-vehicle yaw attitude loops.

The pipeline (each stage imports only from those before it)::

    scenario -> family -> analyses (dpartition | kharitonov/polytopic/valueset | lmi)
             -> region -> sim / montecarlo -> design -> report, cli

Heavy dependencies (cvxpy, shapely, matplotlib) are imported lazily: the names below
resolve on first use.
"""

from __future__ import annotations

import importlib
from typing import Any

from robustyaw.errors import (
    CertificateError,
    ModelError,
    PolynomialError,
    RegionError,
    RobustYawError,
    ScenarioError,
)
from robustyaw.family.frozen import (
    FrozenFamily,
    actuator_samples,
    build_family,
    characteristic_coefficients,
)
from robustyaw.model.actuator import DetailedSteeringMachine, ReducedSteeringMachine
from robustyaw.model.vehicle import Vehicle

__version__ = "0.1.0"

#: public name -> module that defines it (imported on first access)
_LAZY = {
    "Scenario": "robustyaw.model.scenario",
    "stability_region": "robustyaw.analyses.dpartition",
    "Region": "robustyaw.analyses.dpartition",
    "kharitonov": "robustyaw.analyses.kharitonov",
    "vertex_test": "robustyaw.analyses.polytopic",
    "edge_test": "robustyaw.analyses.polytopic",
    "zero_exclusion_test": "robustyaw.analyses.valueset",
    "MultilinearFamily": "robustyaw.analyses.valueset",
    "Verdict": "robustyaw.analyses.results",
    "RobustnessResult": "robustyaw.analyses.results",
    "quadratic_stability": "robustyaw.analyses.lmi",
    "max_decay_rate": "robustyaw.analyses.lmi",
    "pdlf_stability": "robustyaw.analyses.lmi",
    "pole_region": "robustyaw.analyses.lmi",
    "LyapunovCertificate": "robustyaw.analyses.certificate",
    "SolverStatus": "robustyaw.analyses.certificate",
    "VerificationReport": "robustyaw.analyses.verification",
    "robust_gain_region": "robustyaw.region.gain_region",
    "GainRegion": "robustyaw.region.gain_region",
    "simulate": "robustyaw.sim.integrate",
    "monte_carlo": "robustyaw.sim.montecarlo",
    "recommend_gains": "robustyaw.design.recommend",
}

__all__ = [
    "__version__",
    "Vehicle",
    "DetailedSteeringMachine",
    "ReducedSteeringMachine",
    "FrozenFamily",
    "build_family",
    "actuator_samples",
    "characteristic_coefficients",
    "RobustYawError",
    "ModelError",
    "PolynomialError",
    "ScenarioError",
    "RegionError",
    "CertificateError",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'robustyaw' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
