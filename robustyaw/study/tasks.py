"""The analyses of a study, one top-level function each (picklable for worker processes).

Every task takes the scenario, the :class:`StudySettings` and the results of the tasks
it depends on, and returns a result object of the stage it calls (region, design,
checks, time-varying certificates, simulation, Monte Carlo). Nothing here draws or
formats: the report renders what these functions return.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.analyses.polynomials import hurwitz_stable
from robustyaw.design.recommend import recommend_gains
from robustyaw.errors import RegionError
from robustyaw.family.frozen import characteristic_coefficients
from robustyaw.family.yaw import YawFamily
from robustyaw.model.actuator import PUBLISHED_ROOTS, DetailedSteeringMachine
from robustyaw.model.scenario import Scenario
from robustyaw.region import checks as checks_mod
from robustyaw.region.gain_region import GainRegion, RegionResolution, robust_gain_region
from robustyaw.region.parameter_map import ParameterMap, parameter_map
from robustyaw.region.yaw_oracle import YawOracle
from robustyaw.reproduction import paper as paper_mod
from robustyaw.sim.delayed import loop_delay_of
from robustyaw.sim.integrate import SimulationResult, simulate
from robustyaw.sim.montecarlo import MonteCarloResult, monte_carlo
from robustyaw.study.witness import find_witness
from robustyaw.timevarying.cell_region import (
    RegionSettings,
    TimeVaryingRegion,
    time_varying_gain_region,
)
from robustyaw.timevarying.certify import TimeVaryingResult, time_varying_certificate
from robustyaw.timevarying.finite_burn import FiniteBurnCertificate, finite_burn_certificate

__all__ = ["StudySettings", "PaperReproduction", "Witness", "is_paper_scenario",
           "task_region", "task_design", "task_checks", "task_time_varying",
           "task_time_varying_region", "task_finite_burn", "task_simulations", "task_monte_carlo",
           "task_witness", "task_paper", "task_requirements", "task_actuator_map",
           "task_front_envelopes", "front_pairs", "FRONT_ENVELOPES_DELAYED",
           "envelope_certified", "FINITE_BURN_SUPERSEDED", "FINITE_BURN_DELAYED",
           "actuator_map_bounds", "CHECKS",
           "PUBLISHED_DELTA_RANGE"]

#: Robustness checks applied to each gain pair: (function name, short name).
CHECKS = (
    ("kharitonov_check", "Kharitonov"),
    ("vertex_check", "vertices"),
    ("edge_check", "edge theorem"),
    ("valueset_check", "value set"),
    ("worst_member_search", "worst-member search"),
)

#: Published engine-angle range of the source paper's simulation (section 6, Fig. 16), rad.
PUBLISHED_DELTA_RANGE = (-0.015, 0.081)


@dataclass(frozen=True)
class StudySettings:
    """Resolutions and budgets of a study (recorded in the manifest).

    ``fast`` selects coarse resolutions for smoke tests; ``seed`` seeds every random
    draw; the ``tv_`` fields bound the time-varying computations (``tv_region_solves``:
    the LMI solves of the asymptotic time-varying region, 6 by default, about 6 s CPU;
    the recommended pair's own time-varying certificate does not depend on it); ``sim_rtol`` and
    ``sim_atol`` are the Radau tolerances of the plotted single simulations (their
    peaks agree with the integrator's defaults to about 1e-9 rad). ``envelope_max_boxes``
    is the box budget of :func:`robustyaw.timevarying.envelope.burn_envelope` for the
    recommended gains in the requirement check (0: not run; the finite-burn certificate
    alone then gives the certified bound). 160 boxes by default (about 8 s CPU on the
    paper scenario, within about 10 % of the worst member found); the fast settings run it
    with 4 boxes. The older finite-burn ellipsoid (:func:`task_finite_burn`, a looser peak
    |delta| bound only) runs when that envelope is not certified, or always with
    ``finite_burn_always``. ``front_envelopes`` is the number of distinct gain pairs of
    the design's phase-margin front (the best correction for each phase-margin floor) that
    get the same certified envelope, so that the front shows a certified peak |delta| beside
    the sampled one (about 3 s CPU each on the paper scenario; 0: none).
    """

    fast: bool = False
    seed: int = 0
    tv_max_boxes: int = 32
    tv_decay_tol_per_s: float | None = 0.02
    tv_region_solves: int = 6
    time_varying_region: bool = True
    finite_burn_lambdas: tuple[float, ...] | None = None
    sim_rtol: float = 1e-6
    sim_atol: float = 1e-9
    envelope_max_boxes: int = 160  # burn_envelope's box budget; 0: not run
    finite_burn_always: bool = False
    front_envelopes: int = 1  # phase-margin front pairs given a certified envelope; 0: none

    def __post_init__(self) -> None:
        counts = {"seed": (self.seed, 0), "tv_max_boxes": (self.tv_max_boxes, 1),
                  "tv_region_solves": (self.tv_region_solves, 0),
                  "envelope_max_boxes": (self.envelope_max_boxes, 0),
                  "front_envelopes": (self.front_envelopes, 0)}
        for name, (v, lo) in counts.items():
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
                raise ValueError(f"StudySettings.{name} must be an integer >= {lo}, got {v!r}")
        for name in ("sim_rtol", "sim_atol"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise ValueError(f"StudySettings.{name} must be a finite number > 0, got {v!r}")

    @classmethod
    def make(cls, fast: bool = False, seed: int = 0) -> StudySettings:
        """Default settings, or the coarse ones when ``fast``."""
        if fast:
            return cls(fast=True, seed=seed, tv_max_boxes=8, tv_decay_tol_per_s=None,
                       tv_region_solves=6, finite_burn_lambdas=(-0.25, 0.0),
                       envelope_max_boxes=4, front_envelopes=1)
        return cls(fast=False, seed=seed)

    @property
    def region_resolution(self) -> RegionResolution:
        """Resolution of the gain region."""
        # every certified cell is re-verified in outward-rounded ball arithmetic
        # (python-flint) before the report counts it
        if self.fast:
            return RegionResolution(n_actuator=3, n_times=5, grid=(16, 16), max_depth=2,
                                    recheck="rigorous")
        return RegionResolution(recheck="rigorous")

    @property
    def design_options(self) -> dict[str, int]:
        """Grid, screening and Monte Carlo sizes of the design step."""
        return ({"n_grid": 13, "n_screen": 2, "n_mc": 40} if self.fast
                else {"n_grid": 25, "n_screen": 4, "n_mc": 1000})

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready settings, with the resolutions actually used."""
        return {"fast": self.fast, "seed": self.seed,
                "region_resolution": self.region_resolution.to_dict(),
                "design": self.design_options,
                "time_varying": {"max_sub_boxes": self.tv_max_boxes,
                                 "decay_tol_per_s": self.tv_decay_tol_per_s, "eps": 1e-6,
                                 "region": self.time_varying_region,
                                 "region_max_solves": self.tv_region_solves,
                                 "finite_burn_lambdas_per_s": (
                                     None if self.finite_burn_lambdas is None
                                     else list(self.finite_burn_lambdas))},
                "simulation": {"rtol": self.sim_rtol, "atol": self.sim_atol},
                "envelope_max_boxes": self.envelope_max_boxes,
                "finite_burn_always": self.finite_burn_always,
                "front_envelopes": self.front_envelopes}


def is_paper_scenario(scenario: Scenario) -> bool:
    """True when ``scenario`` has the source paper's data (its name may differ).

    Examples
    --------
    >>> is_paper_scenario(Scenario.paper())
    True
    >>> is_paper_scenario(Scenario(tau1=(0.002, 0.02), tau2=(0.01, 0.03), zeta=(0.2, 0.5),
    ...                            t=(0.3, 0.7)))
    False
    """
    mine, ref = scenario.to_dict(), Scenario.paper().to_dict()
    mine.pop("name")
    ref.pop("name")
    return mine == ref


# ----------------------------------------------------------------------------- region
def task_region(scenario: Scenario, settings: StudySettings) -> GainRegion:
    """Sampled and certified robust gain region (frozen time, whole box)."""
    return robust_gain_region(scenario, resolution=settings.region_resolution)


def task_design(scenario: Scenario, settings: StudySettings, region: GainRegion):
    """Recommended gains inside the certified region (with its Monte Carlo runs, worst-case
    searches and requirement checks), over the scenario's simulation span.

    The paper's gains (and their damping specification) are compared for the paper's
    scenario only.
    """
    paper = is_paper_scenario(scenario)
    return recommend_gains(region, scenario,
                           paper_gains=paper_mod.PAPER_GAINS if paper else None,
                           seed=settings.seed, spec=paper, **settings.design_options)


def task_requirements(scenario: Scenario, settings: StudySettings, design,
                      finite_burn: dict | None = None) -> dict[str, Any]:
    """The requirement checks of the design's pairs, with the certified finite-burn row
    filled from the certified envelope of the recommended pair (and from the finite-burn
    ellipsoid certificates in ``finite_burn``, when given: each bound is the smallest
    certified one)."""
    out = {}
    for label, chk in design.requirements_by_label().items():
        certs = [c for c in ((finite_burn or {}).get(label),) if c is not None]
        if label == "recommended" and settings.envelope_max_boxes:
            from robustyaw.timevarying.envelope import burn_envelope

            try:
                certs.append(burn_envelope(scenario, (chk.kp, chk.kd),
                                           max_boxes=settings.envelope_max_boxes))
            except (ArithmeticError, ValueError) as exc:  # recorded, never a silent pass
                certs.append(_FailedEnvelope(scenario, f"{type(exc).__name__}: {exc}"))
        out[label] = chk if not certs else chk.with_envelope(scenario, certs)
    return out


def front_pairs(design, budget: int) -> list[tuple[float, float]]:
    """The distinct gain pairs of the design's phase-margin front, at most ``budget``.

    First the floors above the scenario's required one (the alternatives with more margin
    than the recommendation, which itself has its own certified envelope), ascending; then
    the required floor; then the lower floors, descending.
    """
    trade = getattr(design, "tradeoff", None)
    rows = [] if trade is None else [r for r in trade.margin_front() if r["kp"] is not None]
    floor = 0.0 if trade is None or trade.constraints is None else (trade.constraints.pm or 0.0)
    rows = ([r for r in rows if r["pm_min_deg"] > floor]
            + [r for r in rows if r["pm_min_deg"] == floor]
            + [r for r in rows if r["pm_min_deg"] < floor][::-1])
    out: list[tuple[float, float]] = []
    for r in rows:
        g = (float(r["kp"]), float(r["kd_s"]))
        if g not in out and len(out) < int(budget):
            out.append(g)
    return out


def task_front_envelopes(scenario: Scenario, settings: StudySettings, design
                         ) -> dict[tuple[float, float], Any]:
    """Certified finite-burn bounds (:class:`~robustyaw.design.check.EnvelopeBounds`) of the
    phase-margin front's pairs, by the envelope of the requirement check (same box budget).

    Each bound passes through :func:`robustyaw.design.check.certified_envelope`: the
    certificate re-verified (ball arithmetic) and checked against this scenario's claim for
    those gains, or not certified with the reason.
    """
    from robustyaw.design.check import certified_envelope
    from robustyaw.timevarying.envelope import burn_envelope

    out = {}
    for g in front_pairs(design, settings.front_envelopes):
        try:
            env = burn_envelope(scenario, g, max_boxes=settings.envelope_max_boxes)
        except (ArithmeticError, ValueError) as exc:  # recorded, never a silent pass
            env = _FailedEnvelope(scenario, f"{type(exc).__name__}: {exc}")
        out[g] = certified_envelope(scenario, env, g)
    return out


#: Why a study with a loop delay gives the phase-margin front no certified envelopes.
FRONT_ENVELOPES_DELAYED = (
    "not computed: with a loop delay the certified finite-burn envelope is a proof about the "
    "loop without the delay")


#: Why the default study does not run the finite-burn ellipsoid of :func:`task_finite_burn`.
FINITE_BURN_SUPERSEDED = (
    "not computed: the certified finite-burn envelope of the requirement check bounds peak "
    "|delta|, |delta'| and |psi(t1)| (the invariant-ellipsoid bound, peak |delta| only and "
    "looser, runs only when the envelope is not certified)")


#: Why a study with a loop delay does not run the finite-burn ellipsoid either.
FINITE_BURN_DELAYED = (
    "not computed: with a loop delay the finite-burn certificates (the envelope of the "
    "requirement check and this ellipsoid) are proofs about the loop without the delay, not "
    "claims about the delayed loop")


def envelope_certified(requirements: dict[str, Any] | None) -> bool:
    """True when the recommended pair's requirement check holds a certified envelope."""
    chk = (requirements or {}).get("recommended")
    env = getattr(chk, "envelope", None)
    return bool(env is not None and env.certified)


@dataclass(frozen=True)
class _FailedEnvelope:
    """Stands for an envelope computation that raised (not certified, with the reason)."""

    scenario: Scenario
    reason: str
    certified: bool = False
    delta_peak_rad: float = float("inf")
    delta_rate_peak_rad_s: float = float("inf")
    psi_t1_rad: float = float("inf")

    @property
    def t_span_s(self) -> tuple[float, float]:
        return tuple(self.scenario.t)


def actuator_map_bounds(scenario: Scenario) -> tuple[tuple[float, float], tuple[float, float]]:
    """The (tau1, zeta) plane of the actuator map: tau1 from a quarter of the scenario's
    lower bound to 50 times its upper bound (slow steering machines are what loses
    stability), zeta from a quarter of its lower bound to twice its upper bound (at
    least 1)."""
    (t0, t1), (z0, z1) = scenario.tau1, scenario.zeta
    return (0.25 * t0, 50.0 * t1), (0.25 * z0, max(1.0, 2.0 * z1))


def task_actuator_map(scenario: Scenario, settings: StudySettings,
                      gains: tuple[float, float]) -> ParameterMap:
    """Which steering machines (tau1, zeta) the recommended gains tolerate: a certified
    map of that plane, tau2 and a_psidelta over the scenario's ranges (with a loop delay,
    for every delay in ``[0, hi]``: the delayed family and its oracle)."""
    bx, bz = actuator_map_bounds(scenario)
    grid, depth = ((4, 4), 1) if settings.fast else ((8, 8), 3)
    if scenario.loop_delay is not None:
        from robustyaw.family.yaw import yaw_delay_family
        from robustyaw.region.yaw_delay_oracle import YawDelayOracle

        fam = yaw_delay_family(bx, scenario.tau2, bz, scenario.b_range,
                               (0.0, float(scenario.loop_delay[1])),
                               name=f"{scenario.name} (loop delay)")
        oracle = YawDelayOracle(fam)
    else:
        fam = YawFamily(bx, scenario.tau2, bz, scenario.b_range, name=scenario.name)
        oracle = YawOracle(fam)
    return parameter_map(fam, "tau1", "zeta", gains, grid=grid, max_depth=depth,
                         oracle=oracle)    # work-bounded (boxes), no time limit


def task_checks(scenario: Scenario, settings: StudySettings,
                pairs: dict[str, tuple[float, float]]) -> dict[str, list[Any]]:
    """The robustness checks of :data:`CHECKS` for each named gain pair."""
    out: dict[str, list[Any]] = {}
    for label, (kp, kd) in pairs.items():
        rows = []
        for name, _ in CHECKS:
            kw = {"seed": settings.seed} if name == "worst_member_search" else {}
            rows.append(getattr(checks_mod, name)(kp, kd, scenario.tau1, scenario.tau2,
                                                  scenario.zeta, window=scenario.t,
                                                  vehicle=scenario.vehicle, **kw))
        out[label] = rows
    return out


# ----------------------------------------------------------------------------- time-varying
def task_time_varying(scenario: Scenario, settings: StudySettings,
                      pairs: dict[str, tuple[float, float]]) -> dict[str, TimeVaryingResult]:
    """Time-varying LMI guarantee (with bounded budget) for each named gain pair.

    The decay rate is bisected for the recommended gains only.
    """
    out = {}
    for label, (kp, kd) in pairs.items():
        tol = settings.tv_decay_tol_per_s if label == "recommended" else None
        out[label] = time_varying_certificate(
            kp, kd, scenario=scenario, vehicle=scenario.vehicle,
            max_boxes=settings.tv_max_boxes, eps=1e-6, decay_tol=tol)
    return out


def task_time_varying_region(scenario: Scenario, settings: StudySettings,
                             region: GainRegion) -> TimeVaryingRegion | None:
    """Certified time-varying gain region: a union of gain cells, one LMI each.

    Refined from the cell lattice of :class:`RegionSettings` until the budget of
    ``settings.tv_region_solves`` LMI solves is spent (work, not time: identical runs
    certify identical cells), inside the bounding box of the frozen-time
    certified region ``region`` (whose area gives the ratio). Returns ``None`` when
    disabled in the settings.
    """
    if not settings.time_varying_region:
        return None
    return time_varying_gain_region(
        scenario, RegionSettings(max_solves=settings.tv_region_solves), frozen=region)


def task_finite_burn(scenario: Scenario, settings: StudySettings,
                     pairs: dict[str, tuple[float, float]]) -> dict[str, FiniteBurnCertificate]:
    """Finite-burn certificate (growth factor, peak |delta|) for the recommended gains."""
    kw = {} if settings.finite_burn_lambdas is None else {
        "lambdas": tuple(settings.finite_burn_lambdas)}
    return {label: finite_burn_certificate(kp, kd, scenario, **kw)
            for label, (kp, kd) in pairs.items() if label == "recommended"}


# ----------------------------------------------------------------------------- time domain
def task_monte_carlo(scenario: Scenario, settings: StudySettings,
                     pairs: dict[str, tuple[float, float]],
                     reuse: dict | None = None) -> dict[str, MonteCarloResult]:
    """Monte Carlo of the time-varying model over the box, reusing runs of the design."""
    n = settings.design_options["n_mc"]
    out = {}
    for label, (kp, kd) in pairs.items():
        mc = (reuse or {}).get((float(kp), float(kd)))
        if mc is None or len(mc.samples) != n or mc.seed != settings.seed:
            mc = monte_carlo(kp, kd, scenario, n=n, seed=settings.seed)
        out[label] = mc
    return out


def task_simulations(scenario: Scenario, settings: StudySettings, gains: tuple[float, float],
                     worst: dict[str, float] | None) -> dict[str, SimulationResult]:
    """Simulations of the recommended gains over the scenario's simulation span (initial
    state at its start): box-centre actuator and the worst actuator of the peak |delta|
    found by the global search; with a loop delay, the command applied at the worst
    latency (the upper end of ``loop_delay``)."""
    centre = {k: 0.5 * (lo + hi) for k, (lo, hi) in
              zip(("tau1", "tau2", "zeta"), scenario.actuator_box, strict=True)}
    cases = {"box centre": centre}
    if worst is not None:
        cases["worst actuator (search)"] = worst
    t0, t1 = scenario.simulation_span
    return {label: simulate(gains[0], gains[1], a["tau1"], a["tau2"], a["zeta"],
                            vehicle=scenario.vehicle, t0=t0, t_final=t1,
                            delta_limit=scenario.delta_limit, rtol=settings.sim_rtol,
                            atol=settings.sim_atol, loop_delay=loop_delay_of(scenario))
            for label, a in cases.items()}


@dataclass(frozen=True)
class Witness:
    """A gain pair outside the certified region with an unstable frozen member.

    ``member`` holds kp, kd, t, tau1, tau2, zeta, a_psidelta, abscissa and roots;
    ``simulation`` is the frozen-time run of that member; ``inside_certified`` must be
    False (a True value is a contradiction the report states).
    """

    member: dict[str, Any]
    simulation: SimulationResult
    inside_certified: bool | None
    t_final: float
    psi_growth: float
    grid: int


#: Thresholds (1/s) tried in turn for the witness's largest real part.
WITNESS_ABSCISSAE = (1.0, 0.3, 1e-3)


def task_witness(scenario: Scenario, settings: StudySettings,
                 region: GainRegion) -> Witness | None:
    """Nearest clearly unstable gain pair to the certified region's centroid, simulated."""
    n = 21 if settings.fast else 41
    geom = region.certified.geometry
    if geom.is_empty:
        geom = region.sampled.geometry
    if geom.is_empty:  # nothing certified nor sampled: the unstable pair of smallest gains
        ref = (float(scenario.kp_range[0]), float(scenario.kd_range[0]))
    else:
        c = geom.centroid
        ref = (float(c.x), float(c.y))
    w = None
    for bound in WITNESS_ABSCISSAE:
        w = find_witness(scenario, np.linspace(*scenario.kp_range, n),
                         np.linspace(*scenario.kd_range, n), reference=ref, min_abscissa=bound)
        if w is not None:
            break
    if w is None:
        return None
    inside = bool(region.certified.contains(w["kp"], w["kd"]))
    duration = float(min(20.0, max(0.4, 4.0 / w["abscissa"])))  # about e^4 growth
    # a frozen (time-invariant) member: its time runs from its initial state, not along the
    # burn (the figure's axis says so)
    r = simulate(w["kp"], w["kd"], w["tau1"], w["tau2"], w["zeta"], vehicle=scenario.vehicle,
                 freeze_at=w["t"], t0=0.0, t_final=duration, disturbances=False,
                 rtol=settings.sim_rtol, atol=settings.sim_atol)
    psi = np.abs(r.x[2])
    growth = float(psi[-1] / max(psi[0], 1e-300))
    return Witness(w, r, inside, duration, growth, n)


# ----------------------------------------------------------------------------- paper
@dataclass(frozen=True)
class PaperReproduction:
    """The source paper's published numbers against this package's (paper scenario only).

    Attributes
    ----------
    roots : list of dict
        Steering-machine characteristic roots, published vs computed.
    computed_roots : dict
        All computed roots by model (open loop, closed loop).
    reduction_error : list of dict
        Reduced (eq. 11) vs detailed model frequency-response errors.
    reduced_model : dict
        tau1, tau2, zeta of the reduced detailed model.
    areas : list of dict
        Single-member stability areas (Figs. 12-14), with a Hurwitz-grid cross-check;
        ``polygons`` hold the D-partition boundaries.
    simulation : SimulationResult
        The paper's simulation (section 6) of its gains and actuator.
    """

    roots: list[dict[str, Any]]
    computed_roots: dict[str, Any]
    reduction_error: list[dict[str, Any]]
    reduced_model: dict[str, float]
    loop_gain: float
    k4: float
    areas: list[dict[str, Any]]
    grid: int
    simulation: SimulationResult
    published: dict[str, Any] = field(default_factory=dict)


def _match_roots(ref, got) -> list[tuple[complex, complex]]:
    left = list(got)
    pairs = []
    for r in ref:
        i = int(np.argmin([abs(r - g) for g in left]))
        pairs.append((r, left.pop(i)))
    return pairs


def _grid_area(tau1, tau2, zeta, a, bounds, n) -> float:
    """Hurwitz test on an n x n gain grid (cell centres): area of one member's stable set."""
    (k0, k1), (d0, d1) = bounds
    kp = k0 + (np.arange(n) + 0.5) * (k1 - k0) / n
    kd = d0 + (np.arange(n) + 0.5) * (d1 - d0) / n
    KP, KD = np.meshgrid(kp, kd, indexing="ij")
    p0, p1, p2 = characteristic_coefficients(tau1, tau2, zeta, a)
    ok = hurwitz_stable(p0 + KP[..., None] * p1 + KD[..., None] * p2)
    return float(ok.mean() * (k1 - k0) * (d1 - d0))


def task_paper(scenario: Scenario, settings: StudySettings) -> PaperReproduction:
    """Reproduce the paper's published numbers (only meaningful for the paper scenario)."""
    if not is_paper_scenario(scenario):
        raise RegionError("the paper reproduction applies to the paper scenario only")
    sm = DetailedSteeringMachine()
    computed = {"open_loop": sm.open_loop_roots(), "closed_loop": sm.closed_loop_roots()}
    rows = []
    for model, ref in PUBLISHED_ROOTS.items():
        for pub, com in _match_roots(ref, computed[model]):
            err = abs(pub - com)
            rows.append({"model": model, "published": pub, "computed": com,
                         "abs_error": err, "rel_error": err / abs(pub)})
    errs = [sm.approximation_error(bw) for bw in (1.0, 10.0, 30.0, 100.0)]
    red = sm.reduced()
    vehicle = scenario.vehicle
    n_grid = 81 if settings.fast else 201
    taus = paper_mod.FIG12_TAUS[::2] if settings.fast else paper_mod.FIG12_TAUS
    t12, z12 = paper_mod.FIG12_T, paper_mod.FIG12_ZETA
    cases = []
    for fig, vary in (("Fig. 12", "tau1"), ("Fig. 13", "tau2")):
        members = [((tau, 0.01) if vary == "tau1" else (0.01, tau), tau) for tau in taus]
        wins = [paper_mod.gain_window(a1, a2, z12, vehicle.a_psidelta(t12))
                for (a1, a2), _ in members]
        bounds = ((0.0, max(w[0][1] for w in wins)), (0.0, max(w[1][1] for w in wins)))
        for (a1, a2), tau in members:
            cases.append((fig, t12, a1, a2, z12, bounds, f"{vary} = {tau:.2f} s"))
    t1, t2, z = paper_mod.PAPER_ACTUATOR
    cases.append(("Fig. 14", 0.6, t1, t2, z, ((0.0, 400.0), (0.0, 25.0)), "t = 0.6 s"))
    areas = []
    for fig, t, a1, a2, zz, bounds, label in cases:
        reg = paper_mod.member_region(a1, a2, zz, t, vehicle, bounds=bounds)
        areas.append({"figure": fig, "label": label, "t_s": t, "tau1_s": a1, "tau2_s": a2,
                      "zeta": zz, "bounds": [list(b) for b in bounds], "area_s": reg.area,
                      "grid_area_s": _grid_area(a1, a2, zz, vehicle.a_psidelta(t), bounds,
                                                n_grid),
                      "kp_max": reg.max_k1, "kd_max_s": reg.max_k2,
                      "polygons": [np.asarray(p).tolist() for p in reg.polygons]})
    kp, kd = paper_mod.PAPER_GAINS
    span = paper_mod.PAPER_SIM_SPAN  # the paper's own set-up (extrapolates before 0.3 s)
    sim = simulate(kp, kd, t1, t2, z, vehicle=vehicle, t0=span[0], t_final=span[1],
                   rtol=settings.sim_rtol, atol=settings.sim_atol)
    published = {"delta_range_rad": list(PUBLISHED_DELTA_RANGE),
                 "fig14": {"kp_max": 340.0, "kd_max_s": 22.0},
                 "fig12_t_s": t12, "fig12_zeta": z12}
    return PaperReproduction(rows, computed, errs,
                             {"tau1_s": red.tau1, "tau2_s": red.tau2, "zeta": red.zeta},
                             float(sm.loop_gain), float(sm.k4), areas, n_grid, sim, published)
