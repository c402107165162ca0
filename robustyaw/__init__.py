"""robustyaw: robust-control analysis of launch-vehicle yaw attitude loops.

The pipeline (each stage imports only from those before it; one folder per stage)::

    model -> family -> analyses (dpartition | kharitonov/polytopic/valueset | lmi)
          -> region (sampled + certified engine) -> timevarying -> sim -> design
          -> report, cli

Heavy dependencies (control, cvxpy, shapely, matplotlib) are imported lazily: the names below
resolve on first use.
"""

from __future__ import annotations

from robustyaw._lazy import lazy_exports
from robustyaw.errors import (
    CertificateError,
    ModelError,
    PolynomialError,
    RegionError,
    RobustYawError,
    ScenarioError,
)
from robustyaw.model.vehicle import Vehicle

__version__ = "0.1.0"

#: public name -> module that defines it (imported on first access)
_LAZY = {
    "Scenario": "robustyaw.model.scenario",
    "DetailedSteeringMachine": "robustyaw.model.actuator",
    "ReducedSteeringMachine": "robustyaw.model.actuator",
    "FrozenFamily": "robustyaw.family.frozen",
    "build_family": "robustyaw.family.frozen",
    "actuator_samples": "robustyaw.family.frozen",
    "characteristic_coefficients": "robustyaw.family.frozen",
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
    "robust_region": "robustyaw.region.robust",
    "robust_stability": "robustyaw.region.robust",
    "RobustRegion": "robustyaw.region.robust",
    "parameter_map": "robustyaw.region.parameter_map",
    "ParameterMap": "robustyaw.region.parameter_map",
    "CertifiedRegion": "robustyaw.region.certified",
    "RefinementBudget": "robustyaw.region.certified",
    "Tightness": "robustyaw.region.certified",
    "ParametricFamily": "robustyaw.family.parametric",
    "YawFamily": "robustyaw.family.yaw",
    "DelayFamily": "robustyaw.family.delay",
    "certified_delay_margin": "robustyaw.region.delay_margin",
    "gamma_region": "robustyaw.region.gamma",
    "certified_damping": "robustyaw.region.gamma",
    "certified_decay": "robustyaw.region.gamma",
    "certified_dominant_damping": "robustyaw.region.dominant",
    "GainRegion": "robustyaw.region.gain_region",
    "simulate": "robustyaw.sim.integrate",
    "monte_carlo": "robustyaw.sim.montecarlo",
    "recommend_gains": "robustyaw.design.recommend",
    "pareto_design": "robustyaw.design.tradeoff",
    "box_margins": "robustyaw.design.margins",
    "zeta_spec": "robustyaw.design.spec",
}

__all__ = [
    "__version__",
    "Vehicle",
    "RobustYawError",
    "ModelError",
    "PolynomialError",
    "ScenarioError",
    "RegionError",
    "CertificateError",
    *_LAZY,
]

__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
