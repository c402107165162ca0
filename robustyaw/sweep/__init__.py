"""Sweeps: many independent certified problems, on Dask or serially, stored in Parquet.

A study file (:mod:`robustyaw.sweep.study`) names the kind -- a tolerance map over a
gain grid, a list or grid of scenarios, or a large Monte Carlo -- and its ranges; the
study is cut into tasks of a few seconds (:mod:`robustyaw.sweep.tasks`), run on a
Dask cluster or serially (:mod:`robustyaw.sweep.execute`) and written task by task to
Parquet (:mod:`robustyaw.sweep.store`), so an interrupted sweep resumes. Results
(:mod:`robustyaw.sweep.results`) have ``summary()``, ``plot()``, ``to_dict()``.
All calls into the certified engine go through :mod:`robustyaw.sweep.engine`.
"""

from __future__ import annotations

from robustyaw.sweep.execute import run_sweep
from robustyaw.sweep.results import MonteCarloSweep, ScenarioSweep, ToleranceMap, load_sweep
from robustyaw.sweep.store import SweepError
from robustyaw.sweep.study import Study, StudyError, StudyKind, load_study

__all__ = ["run_sweep", "load_sweep", "load_study", "Study", "StudyKind", "StudyError",
           "SweepError", "ToleranceMap", "ScenarioSweep", "MonteCarloSweep"]
