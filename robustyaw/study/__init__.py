"""The study: every analysis of a scenario, run once, as one results object.

:func:`run_study` calls the pipeline's stages (gain region, design, robustness checks,
time-varying certificates, simulation, Monte Carlo, the witness and, for the paper's
scenario only, the reproduction of the paper) and returns a :class:`StudyResults`.
The report renders that object; it computes nothing itself.

Optional results (``time_varying_region``, ``design``) are plain fields: a stage that
returns another result type with ``to_dict()`` (certified time-varying gain cells, a
Pareto front of designs) plugs in by replacing the task that fills the field.

Examples
--------
>>> from robustyaw.study import StudySettings
>>> StudySettings.make(fast=True).design_options["n_mc"]
40
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from robustyaw.model.scenario import Scenario
from robustyaw.reproduction.paper import PAPER_GAINS
from robustyaw.study.results import (
    SCHEMA_VERSION,
    actuator_map_data,
    design_data,
    gain_pair_data,
    jsonable,
    paper_data,
    pop_section_times,
    region_data,
    simulation_data,
    tv_cell_of,
    tv_region_data,
    witness_data,
)
from robustyaw.study.runner import ProgressEvents, Task, TaskOutcome, run_tasks
from robustyaw.study.tasks import (
    CHECKS,
    FINITE_BURN_DELAYED,
    FINITE_BURN_SUPERSEDED,
    FRONT_ENVELOPES_DELAYED,
    PaperReproduction,
    StudySettings,
    Witness,
    envelope_certified,
    is_paper_scenario,
    task_actuator_map,
    task_checks,
    task_design,
    task_finite_burn,
    task_front_envelopes,
    task_monte_carlo,
    task_paper,
    task_region,
    task_requirements,
    task_simulations,
    task_time_varying,
    task_time_varying_region,
    task_witness,
)

__all__ = ["StudyResults", "StudySettings", "run_study", "TASK_WEIGHTS", "TASKS",
           "PaperReproduction", "Witness", "is_paper_scenario", "ProgressEvents",
           "SCHEMA_VERSION"]

#: Task names in dependency order.
TASKS = ("region", "paper", "design", "witness", "time_varying_region", "monte_carlo",
         "checks", "time_varying", "requirements", "finite_burn", "simulation", "actuator_map",
         "front_envelopes")

#: Measured CPU seconds of each task in a default run of the paper scenario
#: (``robustyaw report``, manifest ``step_cpu_times_s``); used to weight progress.
TASK_WEIGHTS = {"region": 9.4, "paper": 1.2, "design": 18.4, "witness": 0.9,
                "time_varying_region": 6.2, "monte_carlo": 0.1, "checks": 0.2,
                "time_varying": 4.9, "requirements": 7.9, "finite_burn": 0.1,
                "simulation": 1.1, "actuator_map": 0.1, "front_envelopes": 4.0}


@dataclass(frozen=True, eq=False)
class StudyResults:
    """Everything computed for one scenario; ``None`` where a task has no result.

    Attributes
    ----------
    scenario : Scenario
    settings : StudySettings
    is_paper : bool
        True for the source paper's scenario (its gains are compared and its results
        reproduced only then).
    region : GainRegion or None
    design : Design or None
        Recommended gains and the comparison table.
    checks : dict or None
        Robustness-check results per gain-pair label.
    time_varying : dict or None
        Time-varying certificates per gain-pair label.
    time_varying_region : object with ``to_dict()`` or None
        Gain region of the time-varying burn (certified gain cells).
    finite_burn : dict or None
        Finite-burn certificates (growth factor, peak |delta|) per gain-pair label.
    monte_carlo : dict or None
        Monte Carlo results per gain-pair label.
    simulations : dict or None
        Runs of the recommended gains by actuator case.
    witness : Witness or None
    paper : PaperReproduction or None
    actuator_map : ParameterMap or None
        Certified (tau1, zeta) map of the steering machines the recommended gains tolerate.
    requirements : dict or None
        :class:`~robustyaw.design.check.RequirementCheck` per gain-pair label, with the
        certified finite-burn row filled where a certificate exists.
    front_envelopes : dict or None
        Certified finite-burn bounds (:class:`~robustyaw.design.check.EnvelopeBounds`) of
        the phase-margin front's gain pairs, by (Kp, Kd).
    reasons : dict
        Why a field is ``None`` (task name -> reason).
    timings : dict
        Wall and CPU seconds by task, and totals.
    """

    scenario: Scenario
    settings: StudySettings
    is_paper: bool
    region: Any = None
    design: Any = None
    checks: dict[str, list] | None = None
    time_varying: dict[str, Any] | None = None
    time_varying_region: Any = None
    finite_burn: dict[str, Any] | None = None
    monte_carlo: dict[str, Any] | None = None
    simulations: dict[str, Any] | None = None
    witness: Witness | None = None
    paper: PaperReproduction | None = None
    actuator_map: Any = None
    requirements: dict[str, Any] | None = None
    front_envelopes: dict[tuple[float, float], Any] | None = None
    reasons: dict[str, str] = field(default_factory=dict)
    timings: dict[str, Any] = field(default_factory=dict)
    jobs: int = 1

    @property
    def recommended(self) -> tuple[float, float] | None:
        """Recommended (Kp, Kd), or ``None`` without a design."""
        if self.design is None:
            return None
        return (float(self.design.recommended[0]), float(self.design.recommended[1]))

    @property
    def gain_pairs(self) -> dict[str, tuple[float, float]]:
        """Named gain pairs of the study: recommended, and the paper's for its scenario."""
        pairs = {}
        if self.recommended is not None:
            pairs["recommended"] = self.recommended
        if self.is_paper:
            pairs["paper"] = PAPER_GAINS
        return pairs

    def reason(self, name: str) -> str | None:
        """Why ``name`` has no result (None when it has one)."""
        return self.reasons.get(name)

    def to_dict(self, full: bool = False) -> dict[str, Any]:
        """``results.json`` data (see the JSON Schema ``robustyaw/report/schema``).

        Parameters
        ----------
        full : bool
            Include bulky data: single-member polygons, boundary stretches, sub-box
            certificates, the raw ``to_dict()`` of each result.
        """
        sc = self.scenario

        def missing(name: str) -> dict[str, Any]:
            return {"available": False, "reason": self.reasons.get(name, "not computed")}

        data: dict[str, Any] = {
            "schema_version": SCHEMA_VERSION,
            "scenario": {**sc.to_dict(), "digest": sc.digest(), "is_paper": self.is_paper,
                         "simulation_span_s": _span_or_none(sc),
                         "delta_limit_rad": sc.delta_limit,
                         "a_psidelta_range_per_s2": list(sc.a_range),
                         "a_psidelta_rate_bound_per_s3": sc.a_rate_bound},
            "recommended": None if self.recommended is None else
            {"kp": self.recommended[0], "kd_s": self.recommended[1]},
            "region": missing("region") if self.region is None else
            region_data(self.region, self.recommended, sc, full),
        }
        rows = {} if self.design is None else {
            ("paper" if str(r["label"]).startswith("paper") else r["label"]): r
            for r in self.design.table}
        pairs = []
        for label, g in self.gain_pairs.items():
            pairs.append(gain_pair_data(
                label, g, design_row=rows.get(label),
                mc=(self.monte_carlo or {}).get(label), tv=(self.time_varying or {}).get(label),
                fb=(self.finite_burn or {}).get(label),
                req=(self.requirements or (self.design.requirements_by_label()
                                           if self.design is not None else {})).get(label),
                search=None if self.design is None else self.design.searches.get(
                    (float(g[0]), float(g[1]))),
                checks=(self.checks or {}).get(label), check_names=CHECKS,
                tv_cell=tv_cell_of(self.time_varying_region, g, sc), full=full, scenario=sc))
        data["gain_pairs"] = pairs
        data["design"] = missing("design") if self.design is None else design_data(
            self.design, sc, self.is_paper, self.front_envelopes,
            self.reasons.get("front_envelopes"))
        if self.time_varying_region is not None:
            data["time_varying_region"] = tv_region_data(self.time_varying_region, full, sc)
        else:
            data["time_varying_region"] = missing("time_varying_region")
        data["simulations"] = missing("simulation") if not self.simulations else {
            "available": True, "reason": None,
            "runs": [simulation_data(s, label) for label, s in self.simulations.items()]}
        data["witness"] = missing("witness") if self.witness is None else witness_data(
            self.witness)
        if self.is_paper:
            data["paper_reproduction"] = missing("paper") if self.paper is None else \
                paper_data(self.paper, full)
        else:
            data["paper_reproduction"] = None
        data["actuator_map"] = missing("actuator_map") if self.actuator_map is None else \
            actuator_map_data(self.actuator_map, sc)
        data["unavailable"] = dict(self.reasons)
        # run times are kept in the manifest only: outside it, two runs of the same scenario
        # and settings give identical data
        data["manifest"] = {"section_times_s": pop_section_times(data)}
        return jsonable(data)


def _span_or_none(sc: Scenario) -> list[float] | None:
    """The scenario's simulation span, or None for a single-instant window without one."""
    try:
        return list(sc.simulation_span)
    except ValueError:
        return None


#: Why nothing is designed when the certified region is empty (a result, not a failure).
NOTHING_CERTIFIED = "nothing is certified for this box and gain window: no gain pair to recommend"


def _tasks(scenario: Scenario, settings: StudySettings, is_paper: bool,
           skip: tuple[str, ...]) -> list[Task]:
    sc, st = scenario, settings

    def pairs(design) -> dict[str, tuple[float, float]]:
        out = {"recommended": (float(design.recommended[0]), float(design.recommended[1]))}
        if is_paper:
            out["paper"] = PAPER_GAINS
        return out

    def worst(r):
        d = r["design"]
        s = d.searches.get((float(d.recommended[0]), float(d.recommended[1])))
        m = None if s is None else s.worst["peak_delta"].member
        return (sc, st, d.recommended, None if m is None else
                {k: m[k] for k in ("tau1", "tau2", "zeta")})

    tasks = [
        Task("region", task_region, (), lambda r: (sc, st)),
        Task("paper", task_paper, (), lambda r: (sc, st) if is_paper else None,
             "the paper reproduction applies to the paper scenario only"),
        Task("design", task_design, ("region",),
             lambda r: (sc, st, r["region"]) if r["region"].certified.area > 0 else None,
             NOTHING_CERTIFIED),
        Task("witness", task_witness, ("region",), lambda r: (sc, st, r["region"])),
        Task("time_varying_region", task_time_varying_region, ("region",),
             (lambda r: (sc, st, r["region"])) if settings.time_varying_region
             else (lambda r: None), "not computed (disabled in the settings)"),
        Task("monte_carlo", task_monte_carlo, ("design",),
             lambda r: (sc, st, pairs(r["design"]), r["design"].monte_carlo_runs)),
        Task("checks", task_checks, ("design",), lambda r: (sc, st, pairs(r["design"]))),
        Task("time_varying", task_time_varying, ("design",),
             lambda r: (sc, st, pairs(r["design"]))),
        Task("requirements", task_requirements, ("design",),
             lambda r: (sc, st, r["design"])),
        Task("finite_burn", task_finite_burn, ("design", "requirements"),
             lambda r: ((sc, st, pairs(r["design"])) if st.finite_burn_always
                        or not (envelope_certified(r["requirements"]) or sc.loop_delay)
                        else None),
             FINITE_BURN_DELAYED if sc.loop_delay else FINITE_BURN_SUPERSEDED),
        Task("simulation", task_simulations, ("design",), worst),
        Task("actuator_map", task_actuator_map, ("design",),
             lambda r: (sc, st, pairs(r["design"])["recommended"])),
        Task("front_envelopes", task_front_envelopes, ("design",),
             lambda r: (None if sc.loop_delay or not st.front_envelopes
                        or not st.envelope_max_boxes else (sc, st, r["design"])),
             FRONT_ENVELOPES_DELAYED if sc.loop_delay else
             "not computed (disabled in the settings)"),
    ]
    out = []
    for t in tasks:
        if t.name in skip:
            t = Task(t.name, t.fn, t.deps, lambda r: None, f"skipped on request ({t.name!r})")
        out.append(t)
    return out


_FIELDS = {"region": "region", "paper": "paper", "design": "design", "witness": "witness",
           "monte_carlo": "monte_carlo", "checks": "checks", "time_varying": "time_varying",
           "time_varying_region": "time_varying_region", "finite_burn": "finite_burn",
           "simulation": "simulations", "actuator_map": "actuator_map",
           "requirements": "requirements", "front_envelopes": "front_envelopes"}


def run_study(scenario: Scenario | None = None, *, jobs: int = 1, fast: bool = False,
              seed: int = 0, progress: ProgressEvents | None = None, strict: bool = False,
              skip: tuple[str, ...] = (), settings: StudySettings | None = None
              ) -> StudyResults:
    """Run every analysis for ``scenario``.

    Parameters
    ----------
    scenario : Scenario, optional
        Default :meth:`Scenario.paper`.
    jobs : int
        Worker processes for the independent analyses (1: all in this process).
    fast : bool
        Coarse resolutions and few Monte Carlo runs (smoke tests).
    seed : int
        Seed of every random draw.
    progress : ProgressEvents, optional
        Receives task start/finish events.
    strict : bool
        Re-raise a failing analysis instead of recording its reason.
    skip : tuple of str
        Task names (:data:`TASKS`) not to run.
    settings : StudySettings, optional
        Resolutions and budgets (default ``StudySettings.make(fast, seed)``), e.g.
        ``dataclasses.replace(StudySettings.make(), tv_region_solves=12)``; with it,
        ``fast`` and ``seed`` are taken from the settings and must not be passed.

    Raises
    ------
    ValueError
        For ``jobs < 1``, an unknown name in ``skip``, or ``settings`` that is not a
        :class:`StudySettings` or comes with ``fast`` or ``seed``.
    """
    scenario = Scenario.paper() if scenario is None else scenario
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"`jobs` must be an integer >= 1, got {jobs!r}")
    bad = sorted(set(skip) - set(TASKS))
    if bad:
        raise ValueError(f"`skip` has unknown task name(s) {bad}; allowed: {list(TASKS)}")
    if not isinstance(scenario, Scenario):
        raise ValueError(f"`scenario` must be a Scenario, got {type(scenario).__name__}")
    if settings is None:
        settings = StudySettings.make(fast=fast, seed=int(seed))
    elif not isinstance(settings, StudySettings):
        raise ValueError(f"`settings` must be a StudySettings, got {type(settings).__name__}")
    elif fast or seed:
        raise ValueError("`settings` already states `fast` and `seed`; got also "
                         f"fast={fast!r}, seed={seed!r}")
    is_paper = is_paper_scenario(scenario)
    w0, c0 = time.perf_counter(), time.process_time()
    outcomes: dict[str, TaskOutcome] = run_tasks(
        _tasks(scenario, settings, is_paper, tuple(skip)), jobs=jobs, events=progress,
        strict=strict)
    fields = {_FIELDS[n]: o.result for n, o in outcomes.items() if o.ok}
    reasons = {n: o.reason for n, o in outcomes.items()
               if not o.ok and (is_paper or n != "paper")}
    worker_cpu = sum(o.cpu_s for o in outcomes.values()) if jobs > 1 else 0.0
    timings = {"tasks_wall_s": {n: round(o.wall_s, 3) for n, o in outcomes.items() if o.ok},
               "tasks_cpu_s": {n: round(o.cpu_s, 3) for n, o in outcomes.items() if o.ok},
               "wall_s": round(time.perf_counter() - w0, 3),
               "cpu_s": round(time.process_time() - c0 + worker_cpu, 3)}
    return StudyResults(scenario, settings, is_paper, reasons=reasons, timings=timings,
                        jobs=jobs, **fields)
