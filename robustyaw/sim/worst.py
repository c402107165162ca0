"""Worst cases found, not sampled: a global search of the actuator box and the a(t) band.

For one gain pair and each time-domain figure of merit of the time-varying model
(eq. 20) over the scenario's simulation span,

- ``peak_delta``: ``max_t |delta(t)|`` (rad),
- ``peak_delta_rate``: ``max_t |delta'(t)|`` (rad/s),
- ``psi_t1``: ``|psi(t1)|`` (rad) at the span's end,

:func:`worst_case_search` looks for the member of the box that maximises it: the
steering machine ``(tau1, tau2, zeta)`` anywhere in its intervals and, when the scenario
has a relative error ``e`` on a_psidelta, ``a(t) (1 + e(t))`` with ``e(t)`` linear over
the span and ``|e(t)| <= e`` (two more coordinates, ``e(t0)`` and ``e(t1)``).

Method (deterministic; budgeted in work, not seconds): every corner of the box and the
given seed members (e.g. the Monte Carlo draws, ranked by their own figures) are
evaluated; from the ``n_starts`` best distinct ones of each figure a compass search
(steps of ``step0`` of the box width along each coordinate, both ways, halved when no
neighbour is worse, down to ``step_min``; at most ``max_iter`` rounds) climbs to a local
maximum; all searches of all figures share one batched simulation per round
(:func:`robustyaw.sim.integrate.simulate_extremes`). The worst member of each figure is
re-simulated with the finer step ``dt_check``. The result is **sampled evidence**: the
largest value found, a lower bound on the true worst case, not an upper bound.

References
----------
Kolda, Lewis and Torczon, "Optimization by direct search: new perspectives on some
classical and modern methods", SIAM Review 45(3), 2003 (compass search).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np

from robustyaw.errors import ModelError
from robustyaw.sim.integrate import simulate_extremes

__all__ = ["FIGURES", "WorstMember", "WorstCaseSearch", "worst_case_search", "member_box",
           "grid_worst"]

#: The figures of merit searched: name -> (label, unit).
FIGURES = {"peak_delta": ("peak |delta|", "rad"),
           "peak_delta_rate": ("peak |delta'|", "rad/s"),
           "psi_t1": ("|psi(t1)|", "rad")}


@dataclass(frozen=True)
class WorstMember:
    """The worst member found for one figure of merit.

    Attributes
    ----------
    figure : str
        A key of :data:`FIGURES`.
    value : float
        The figure at ``member`` (re-simulated with the finer step).
    member : dict
        ``tau1`` (s), ``tau2`` (s), ``zeta``, ``a_error_t0``, ``a_error_t1`` (relative
        errors of a_psidelta at the span's ends).
    corner_value, seed_value : float
        The best value among the box corners alone, and among corners and seeds (what
        a sampled check would have reported).
    """

    figure: str
    value: float
    member: dict[str, float]
    corner_value: float
    seed_value: float
    at_corner: bool

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready figures."""
        label, unit = FIGURES[self.figure]
        return {"figure": self.figure, "label": label, "unit": unit, "value": self.value,
                "member": dict(self.member), "corner_value": self.corner_value,
                "seed_value": self.seed_value, "interior": not self.at_corner}


@dataclass(frozen=True)
class WorstCaseSearch:
    """Worst members of the box for one gain pair (sampled evidence).

    Attributes
    ----------
    kp, kd : float
    t_span : (float, float)
        Simulated span (s); the vehicle's initial state is applied at its start.
    worst : dict[str, WorstMember]
        One per figure of :data:`FIGURES`.
    n_evaluations : int
        Simulated members (the work spent).
    settings : dict
        The search's budget and steps.
    """

    kp: float
    kd: float
    t_span: tuple[float, float]
    worst: dict[str, WorstMember]
    n_evaluations: int
    settings: dict[str, Any]

    def value(self, figure: str) -> float:
        """Worst value found for ``figure``."""
        return self.worst[figure].value

    def members(self) -> np.ndarray:
        """The worst members as rows ``(tau1, tau2, zeta, e0, e1)`` (for a design set)."""
        return np.array([[w.member[k] for k in ("tau1", "tau2", "zeta", "a_error_t0",
                                                "a_error_t1")] for w in self.worst.values()])

    def summary(self) -> str:
        """One line per figure."""
        lines = [f"Worst-case search, Kp={self.kp:.4g}, Kd={self.kd:.4g}, t in "
                 f"[{self.t_span[0]:g}, {self.t_span[1]:g}] s, {self.n_evaluations} runs "
                 "[sampled evidence]"]
        for w in self.worst.values():
            m = ", ".join(f"{k}={v:.4g}" for k, v in w.member.items())
            lines.append(f"  {FIGURES[w.figure][0]}: {w.value:.5g} {FIGURES[w.figure][1]} at "
                         f"{m} (corners {w.corner_value:.5g}, corners + seeds "
                         f"{w.seed_value:.5g})")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready figures."""
        return {"kind": "sampled evidence (global search: corners, seeds, compass search)",
                "kp": self.kp, "kd_s": self.kd, "t_span_s": list(self.t_span),
                "n_evaluations": self.n_evaluations, "settings": dict(self.settings),
                "worst": {k: w.to_dict() for k, w in self.worst.items()}}


def member_box(scenario) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of the searched coordinates ``(tau1, tau2, zeta, e0, e1)``."""
    e = float(scenario.a_rel_error)
    lo = np.array([scenario.tau1[0], scenario.tau2[0], scenario.zeta[0], -e, -e])
    hi = np.array([scenario.tau1[1], scenario.tau2[1], scenario.zeta[1], e, e])
    return lo, hi


def _figures(kp, kd, members, scenario, span, dt) -> np.ndarray:
    """(n, 3) figures of :data:`FIGURES` of the members (rows tau1, tau2, zeta, e0, e1)."""
    m = np.asarray(members, float)
    e = simulate_extremes(kp, kd, m[:, 0], m[:, 1], m[:, 2], vehicle=scenario.vehicle,
                          t0=span[0], t_final=span[1], dt=dt,
                          a_error=m[:, 3:5] if np.any(m[:, 3:5]) else None)
    return np.stack([e.delta_abs_max, e.delta_rate_abs_max, np.abs(e.psi_final)], axis=1)


def worst_case_search(
    kp: float,
    kd: float,
    scenario,
    *,
    seeds=None,
    seed_values=None,
    n_starts: int = 3,
    n_seeds: int = 6,
    step0: float = 0.125,
    step_min: float = 1.0 / 512,
    max_iter: int = 40,
    dt: float = 5e-4,
    dt_check: float = 1e-4,
) -> WorstCaseSearch:
    """Search the box for the worst member of each figure of merit (module docstring).

    Parameters
    ----------
    kp, kd : float
        Gain pair.
    scenario : Scenario
        Box, a_psidelta error band, vehicle (initial state applied at the span's start)
        and span (``simulation_span``).
    seeds : array_like, shape (m, 3) or (m, 5), optional
        Members to seed the search with (e.g. Monte Carlo draws ``(tau1, tau2, zeta)``).
    seed_values : array_like, shape (m, 3), optional
        Their figures (:data:`FIGURES` order) from an earlier simulation; the
        ``n_seeds`` best seeds of each figure are then re-simulated, instead of all.
    n_starts : int
        Compass searches per figure, from the best distinct evaluated members.
    step0, step_min : float
        First and last compass step, as fractions of each interval's width.
    max_iter : int
        Rounds of the compass search (each one batched simulation): the work budget.
    dt, dt_check : float
        Integrator steps (s) of the search and of the final re-simulation.

    Examples
    --------
    >>> from robustyaw import Scenario
    >>> s = worst_case_search(1.33, 0.2, Scenario.paper(), max_iter=3, n_starts=1)
    >>> s.t_span, s.value("peak_delta") >= s.worst["peak_delta"].corner_value - 1e-6
    ((0.3, 0.7), True)
    """
    kp, kd = float(kp), float(kd)
    if not (np.isfinite(kp) and np.isfinite(kd)):
        raise ModelError(f"`kp` and `kd` must be finite, got {kp!r}, {kd!r}")
    span = scenario.simulation_span
    lo, hi = member_box(scenario)
    width = hi - lo
    free = np.flatnonzero(width > 0)
    corners = np.array(list(itertools.product(*[(lo[i], hi[i]) if width[i] > 0 else (lo[i],)
                                                for i in range(5)])))
    pool = [corners]
    if seeds is not None:
        s = np.asarray(seeds, float)
        if s.ndim != 2 or s.shape[1] not in (3, 5):
            raise ModelError(f"`seeds` must have shape (m, 3) or (m, 5), got {s.shape}")
        if s.shape[1] == 3:
            s = np.column_stack([s, np.zeros((len(s), 2))])
        if seed_values is not None:
            v = np.asarray(seed_values, float)
            if v.shape != (len(s), 3):
                raise ModelError(f"`seed_values` must have shape ({len(s)}, 3), got {v.shape}")
            pick = np.unique(np.concatenate([np.argsort(-v[:, j])[:int(n_seeds)]
                                             for j in range(3)]))
            s = s[pick]
        pool.append(np.clip(s, lo, hi))
    cand = np.unique(np.vstack(pool), axis=0)
    vals = _figures(kp, kd, cand, scenario, span, dt)
    n_eval = len(cand)
    is_corner = np.array([any(np.all(c == k) for k in corners) for c in cand])
    corner_best = vals[is_corner].max(axis=0)
    seed_best = vals.max(axis=0)
    # starts: the n_starts best members of each figure, at least 0.1 box widths apart
    u_all = np.where(width > 0, (cand - lo) / np.where(width > 0, width, 1.0), 0.0)
    starts, owner = [], []
    for j in range(3):
        chosen: list[np.ndarray] = []
        for i in np.argsort(-vals[:, j]):
            if all(np.max(np.abs(u_all[i] - c)) > 0.1 for c in chosen):
                chosen.append(u_all[i])
            if len(chosen) >= int(n_starts):
                break
        starts += chosen
        owner += [j] * len(chosen)
    u = np.array(starts)
    owner = np.array(owner)
    best = np.array([vals[np.argmin(np.max(np.abs(u_all - x), axis=1)), j]
                     for x, j in zip(u, owner, strict=True)])
    step = np.full(len(u), float(step0))
    dirs = np.vstack([np.eye(5)[free], -np.eye(5)[free]])
    for _ in range(int(max_iter)):
        active = np.flatnonzero(step >= step_min)
        if active.size == 0:
            break
        trial = np.clip(u[active, None, :] + step[active, None, None] * dirs[None], 0.0, 1.0)
        flat = trial.reshape(-1, 5)
        f = _figures(kp, kd, lo + flat * width, scenario, span, dt)
        n_eval += len(flat)
        f = f.reshape(len(active), len(dirs), 3)[np.arange(len(active)), :, owner[active]]
        k = np.argmax(f, axis=1)
        gain = f[np.arange(len(active)), k] > best[active]
        moved = active[gain]
        u[moved] = trial[gain, k[gain]]
        best[moved] = f[gain, k[gain]]
        step[active[~gain]] *= 0.5
    worst = {}
    names = list(FIGURES)
    picks = []
    for j in range(3):
        mine = np.flatnonzero(owner == j)
        i_cand = int(np.argmax(vals[:, j]))
        if mine.size and best[mine].max() > vals[i_cand, j]:
            picks.append(lo + u[mine[np.argmax(best[mine])]] * width)
        else:
            picks.append(cand[i_cand])
    picks_arr = np.array(picks)
    fine = _figures(kp, kd, picks_arr, scenario, span, dt_check)
    for j, name in enumerate(names):
        m = picks_arr[j]
        worst[name] = WorstMember(
            name, float(fine[j, j]),
            {"tau1": float(m[0]), "tau2": float(m[1]), "zeta": float(m[2]),
             "a_error_t0": float(m[3]), "a_error_t1": float(m[4])},
            float(corner_best[j]), float(seed_best[j]),
            bool(np.all((np.abs(m - lo) < 1e-12 * np.maximum(1, np.abs(lo)))
                        | (np.abs(m - hi) < 1e-12 * np.maximum(1, np.abs(hi))))))
    settings = {"n_starts": int(n_starts), "n_seeds": int(n_seeds), "step0": float(step0),
                "step_min": float(step_min), "max_iter": int(max_iter), "dt_s": float(dt),
                "dt_check_s": float(dt_check), "n_corners": int(len(corners)),
                "n_seed_members": 0 if seeds is None else int(len(pool[-1]))}
    return WorstCaseSearch(kp, kd, tuple(span), worst, int(n_eval + len(picks_arr)), settings)


def grid_worst(kp: float, kd: float, scenario, n: int, *, span, dt: float = 1e-4) -> np.ndarray:
    """The largest of each figure (:data:`FIGURES` order) over an ``n^3`` grid of the box.

    Brute force, sampled evidence: the actuator ``(tau1, tau2, zeta)`` on ``n`` equally
    spaced values of each interval (ends included), ``a_psidelta`` without error, over
    ``span`` (s; no default: a scenario's ``t`` or ``simulation_span``).

    Examples
    --------
    >>> from robustyaw import Scenario
    >>> sc = Scenario.paper()
    >>> w = grid_worst(1.33, 0.2, sc, 2, span=sc.t, dt=1e-3)
    >>> w.shape, bool(np.all(w > 0))
    ((3,), True)
    """
    axes = [np.linspace(lo, hi, int(n)) for lo, hi in np.array(scenario.actuator_box)]
    members = np.array(np.meshgrid(*axes, indexing="ij")).reshape(3, -1).T
    members = np.hstack([members, np.zeros((members.shape[0], 2))])
    return _figures(kp, kd, members, scenario, span, dt).max(axis=0)
