"""Time-varying stability guarantee of the burn: LMI certificates over the actuator box.

The steering-machine parameters (tau1, tau2, zeta) are constant during the burn but
unknown in a box; only ``a = a_psidelta(t)`` varies, inside its range over the burn
window and with ``|a'|`` bounded by the vehicle polynomial's rate bound. A
certificate for a gain pair is therefore piecewise: the actuator box is covered by
sub-boxes, each with its own Lyapunov certificate for the cascade embedding
(:mod:`robustyaw.timevarying.embedding`) of that sub-box and the whole ``a`` range. Tests, in
order of cost:

1. ``"quadratic"``: one P common to the 16 vertices of the sub-box embedding. It
   covers any time variation of ``a`` inside its range, at any rate.
2. ``"pdlf-rate"``: ``P(theta)`` affine in theta (Gahinet-Apkarian-Chilali
   multi-convexity conditions), with the actuator parameters constant and
   ``|a'| <= a_rate``.

Sub-boxes that fail both are split in two along their longest edge (normalised by
the scenario's box) until a depth or time budget runs out; the rest are reported as
uncovered. Only the sub-boxes listed as certified are proven.

:func:`robustyaw.timevarying.cell_region.time_varying_gain_region` proves a gain region
for this guarantee (a union of gain cells, one LMI each, with the gains as parameters);
:func:`robustyaw.timevarying.ray_region.time_varying_region` only estimates one, by
bisection along rays (labelled evidence).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.analyses.certificate import LyapunovCertificate
from robustyaw.analyses.lmi import pdlf_stability, quadratic_stability
from robustyaw.analyses.results import TIME_STOP, Verdict
from robustyaw.analyses.verification import VerificationReport
from robustyaw.errors import RegionError
from robustyaw.model.published import PAPER_BOX
from robustyaw.model.vehicle import Vehicle
from robustyaw.timevarying.claim import BurnClaim, claim_and_cover
from robustyaw.timevarying.embedding import OVERBOUNDING, YawEmbedding, cascade_matrix
from robustyaw.timevarying.verify import verify_result, verify_sub_box
from robustyaw.validation import finite_float, interval

__all__ = [
    "SubBoxCertificate",
    "TimeVaryingResult",
    "time_varying_certificate",
]

Box = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
Progress = Callable[[int, int, str], None] | None
DEFAULT_BOX: Box = PAPER_BOX
DEFAULT_T = (0.3, 0.7)


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class SubBoxCertificate:
    """One actuator sub-box and its best certificate.

    Attributes
    ----------
    box : ((float, float), (float, float), (float, float))
        (tau1, tau2, zeta) intervals.
    test : str or None
        ``"quadratic"``, ``"pdlf-rate"`` or ``None`` (not certified).
    certificate : LyapunovCertificate
        The certifying certificate, or the last failed attempt.
    decay : float
        Largest decay rate certified on this box (1/s; ``nan`` when not computed or
        not certified).
    depth : int
        Number of splits that produced the box.
    """

    box: Box
    test: str | None
    certificate: LyapunovCertificate
    decay: float = math.nan
    depth: int = 0

    @property
    def certified(self) -> bool:
        """True when a test certified the box (its certificate re-verified)."""
        return self.test is not None and self.certificate.certified

    def verify(self, rigorous: bool = True) -> VerificationReport:
        """Re-check the sub-box's certificate (falsy when it fails).

        Fails when no test certified the box or the solve was not ``OPTIMAL``;
        otherwise :meth:`LyapunovCertificate.verify`. That the certificate is about
        this box is checked by :meth:`TimeVaryingResult.verify`, which knows the gains.
        """
        return verify_sub_box(self, rigorous)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (the certificate in full)."""
        return {
            "box": {k: list(b) for k, b in zip(("tau1", "tau2", "zeta"), self.box, strict=True)},
            "test": self.test,
            "certified": self.certified,
            "decay": None if math.isnan(self.decay) else self.decay,
            "depth": self.depth,
            "certificate": self.certificate.to_dict(),
        }


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class TimeVaryingResult:
    """Time-varying guarantee for one gain pair over the scenario box.

    Attributes
    ----------
    kp, kd : float
    box : (tau1, tau2, zeta) intervals
    a_range : (float, float)
        Range of a_psidelta over the burn window (1/s^2).
    a_rate : float
        Bound on ``|a'|`` used by the rate-bounded test (1/s^3).
    sub_boxes : tuple of SubBoxCertificate
        The final cover: certified and uncovered sub-boxes.
    verdict : Verdict
        ``CERTIFIED_STABLE`` when every sub-box is certified; ``UNSTABLE_MEMBER``
        when a frozen member (constant a, a legal variation) is unstable;
        ``NOT_CERTIFIED`` otherwise.
    decay_rate : float
        Decay rate certified for the whole box (min over sub-boxes; ``nan`` if
        not certified or not computed).
    witness : dict or None
        For ``UNSTABLE_MEMBER``: the unstable frozen member.
    obstructions : tuple of (tau1, tau2, zeta)
        Single actuator points (box corners or centre) that fail every test on
        their own, with ``a`` over its whole range: no subdivision can then complete
        the cover, so the verdict is ``NOT_CERTIFIED`` whatever the budget.
    budget_exhausted : bool
        True when splitting stopped on the depth/box budget (or the opt-in time limit).
    stopped_by : str
        What stopped the splitting early: ``""`` (nothing), ``"box budget"``,
        ``"depth limit"`` or ``"stopped by time: machine-dependent"`` (the opt-in
        ``time_limit``).
    elapsed : float
        Wall time (s).
    """

    kp: float
    kd: float
    box: Box
    a_range: tuple[float, float]
    a_rate: float
    sub_boxes: tuple[SubBoxCertificate, ...]
    verdict: Verdict
    decay_rate: float = math.nan
    witness: dict[str, float] | None = None
    budget_exhausted: bool = False
    elapsed: float = 0.0
    assumptions: dict[str, str] = field(default_factory=dict)
    obstructions: tuple[tuple[float, float, float], ...] = ()
    stopped_by: str = ""

    @property
    def certified(self) -> bool:
        """True only for a ``CERTIFIED_STABLE`` verdict."""
        return self.verdict is Verdict.CERTIFIED_STABLE

    @property
    def claim(self) -> BurnClaim:
        """What the result proves: its gains (as points), box, a range and rate."""
        return BurnClaim(self.box, self.a_range, self.a_rate, (self.kp, self.kp),
                         (self.kd, self.kd))

    def verify(self, claim: BurnClaim | None = None, *,
               rigorous: bool = True) -> VerificationReport:
        """Re-verify the guarantee from the stored numbers; falsy unless it holds.

        With ``claim`` (e.g. ``BurnClaim.from_scenario(sc).for_cell((kp, kp), (kd, kd))``)
        the result's box, a range, rate bound and gains must also cover it.

        Passes only for a ``CERTIFIED_STABLE`` verdict whose sub-boxes tile the box
        exactly and whose every certificate is ``OPTIMAL``, proves its LMIs (ball
        arithmetic when ``rigorous``) and is about its sub-box (its matrices and
        parameter box are re-derived from the gains and the sub-box and compared);
        see :mod:`robustyaw.timevarying.verify`.

        Examples
        --------
        >>> res = time_varying_certificate(5.0, 1.0, (0.001, 0.001), (0.02, 0.02), (0.4, 0.4))
        >>> bool(res.verify())
        True
        """
        if isinstance(claim, bool):
            raise RegionError("pass `rigorous` by keyword: verify(rigorous=...)")
        if claim is not None and not isinstance(claim, BurnClaim):
            raise RegionError(f"`claim` must be a BurnClaim, got {type(claim).__name__}")
        start = claim_and_cover(self, claim, what="result", label="claim", rigorous=rigorous)
        if isinstance(start, VerificationReport):
            return start
        parts = start[1]
        parts.append(("proof", verify_result(self, rigorous)))
        return parts[0][1] if len(parts) == 1 else VerificationReport.combine(parts)

    @property
    def uncovered(self) -> tuple[Box, ...]:
        """Sub-boxes no test certified."""
        return tuple(s.box for s in self.sub_boxes if not s.certified)

    @property
    def certified_fraction(self) -> float:
        """Fraction of the (normalised) box volume that is certified."""
        full = np.prod([hi - lo for lo, hi in self.box])
        vol = sum(np.prod([hi - lo for lo, hi in s.box]) for s in self.sub_boxes if s.certified)
        return float(vol / full) if full > 0 else float(all(s.certified for s in self.sub_boxes))

    def summary(self) -> str:
        """Readable account: verdict, tests used, decay rate, uncovered boxes."""
        tests: dict[str, int] = {}
        for s in self.sub_boxes:
            tests[str(s.test)] = tests.get(str(s.test), 0) + 1
        lines = [
            f"Time-varying guarantee, Kp={self.kp:g}, Kd={self.kd:g}: {self.verdict.value}",
            f"  a in [{self.a_range[0]:.4g}, {self.a_range[1]:.4g}] 1/s^2, "
            f"|a'| <= {self.a_rate:.4g} 1/s^3; {len(self.sub_boxes)} sub-boxes "
            f"({', '.join(f'{k}: {v}' for k, v in tests.items())}), "
            f"certified volume {100 * self.certified_fraction:.1f} %",
        ]
        if not math.isnan(self.decay_rate):
            lines.append(f"  certified decay rate: {self.decay_rate:.4g} 1/s")
        if self.witness is not None:
            lines.append(f"  unstable frozen member: {self.witness}")
        for o in self.obstructions:
            lines.append(f"  fails on its own: tau1={o[0]:g}, tau2={o[1]:g}, zeta={o[2]:g}")
        for b in self.uncovered[:10]:
            lines.append(f"  uncovered: tau1 {b[0]}, tau2 {b[1]}, zeta {b[2]}")
        if self.budget_exhausted:
            lines.append(f"  (subdivision {self.stopped_by or 'budget exhausted'})")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "kp": self.kp,
            "kd": self.kd,
            "box": [list(b) for b in self.box],
            "a_range": list(self.a_range),
            "a_rate": self.a_rate,
            "verdict": self.verdict.value,
            "certified": self.certified,
            "decay_rate": None if math.isnan(self.decay_rate) else self.decay_rate,
            "witness": self.witness,
            "obstructions": [list(o) for o in self.obstructions],
            "budget_exhausted": self.budget_exhausted,
            "stopped_by": self.stopped_by,
            "elapsed": self.elapsed,
            "certified_fraction": self.certified_fraction,
            "assumptions": dict(self.assumptions),
            "sub_boxes": [s.to_dict() for s in self.sub_boxes],
        }

    def plot(self, ax=None):
        """Sub-boxes in the (tau2, zeta) plane, green certified, red uncovered."""
        import matplotlib.pyplot as plt
        from matplotlib.patches import Rectangle

        if ax is None:
            _, ax = plt.subplots()
        for s in self.sub_boxes:
            (_, _), (t2a, t2b), (za, zb) = s.box
            ax.add_patch(Rectangle((t2a, za), t2b - t2a, zb - za, alpha=0.3,
                                   color="tab:green" if s.certified else "tab:red"))
        ax.set_xlim(*self.box[1])
        ax.set_ylim(*self.box[2])
        ax.set_xlabel("tau2 (s)")
        ax.set_ylabel("zeta")
        ax.set_title(f"Kp={self.kp:g}, Kd={self.kd:g}: {self.verdict.value}")
        return ax


def _scenario(scenario, tau1, tau2, zeta, t, vehicle):
    if scenario is not None:
        tau1, tau2, zeta = scenario.tau1, scenario.tau2, scenario.zeta
        t = scenario.t
        vehicle = getattr(scenario, "vehicle", vehicle)
    vehicle = Vehicle.paper() if vehicle is None else vehicle
    box = (
        interval(tau1, "tau1", positive=True),
        interval(tau2, "tau2", positive=True),
        interval(zeta, "zeta", positive=True),
    )
    t = vehicle.check_window(t, "t")
    a_range = vehicle.coefficient_range("a_psidelta", t)
    a_rate = vehicle.coefficient_rate_bound("a_psidelta", t)
    if scenario is not None and hasattr(scenario, "a_range"):
        # a Scenario may widen both by a relative error on a_psidelta
        a_range = interval(scenario.a_range, "scenario.a_range", RegionError)
        a_rate = float(getattr(scenario, "a_rate_bound", a_rate))
    return box, a_range, a_rate


def _split(box: Box, full: Box) -> tuple[Box, Box]:
    widths = [(hi - lo) / max(fhi - flo, 1e-300)
              for (lo, hi), (flo, fhi) in zip(box, full, strict=True)]
    axis = int(np.argmax(widths))
    lo, hi = box[axis]
    mid = 0.5 * (lo + hi)
    left, right = list(box), list(box)
    left[axis], right[axis] = (lo, mid), (mid, hi)
    return tuple(left), tuple(right)  # type: ignore[return-value]


def _frozen_witness(kp, kd, box: Box, a_range) -> dict[str, float] | None:
    """An unstable frozen member among corners and centre of the box (None if all stable)."""
    grid = np.array(np.meshgrid(*box, a_range, indexing="ij")).reshape(4, -1).T
    pts = np.vstack([grid, [[0.5 * (lo + hi) for lo, hi in (*box, a_range)]]])
    eig = np.linalg.eigvals(cascade_matrix(*pts.T, kp, kd)).real.max(axis=-1)
    i = int(np.argmax(eig))
    if eig[i] < 0:
        return None
    return dict(zip(("tau1", "tau2", "zeta", "a"), map(float, pts[i]), strict=True)) | {
        "spectral_abscissa": float(eig[i])}


def _test_box(emb: YawEmbedding, use_pdlf: bool, eps: float, decay: float = 0.0):
    verts = emb.vertices()
    cert = quadratic_stability(verts, decay=decay, eps=eps, scaling=emb.scaling)
    if cert.certified or not use_pdlf:
        return ("quadratic" if cert.certified else None), cert
    A0, terms = emb.scaled_terms()
    cert2 = pdlf_stability(A0, terms, emb.theta_box, emb.rate_box, decay=decay, eps=eps,
                           scaling=emb.scaling)
    return ("pdlf-rate" if cert2.certified else None), cert2


def _box_decay(emb: YawEmbedding, use_pdlf: bool, eps: float, tol: float):
    """Bisection for the largest decay rate either test certifies on the box."""
    hi = -max(float(np.linalg.eigvals(m).real.max()) for m in emb.physical_vertices())
    lo, best, best_name = 0.0, None, None
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        name, cert = _test_box(emb, use_pdlf, eps, decay=mid)
        if name is not None:
            lo, best, best_name = mid, cert, name
        else:
            hi = mid
    return lo, best, best_name


def time_varying_certificate(
    kp: float,
    kd: float,
    tau1: tuple[float, float] = DEFAULT_BOX[0],
    tau2: tuple[float, float] = DEFAULT_BOX[1],
    zeta: tuple[float, float] = DEFAULT_BOX[2],
    t: tuple[float, float] = DEFAULT_T,
    *,
    scenario: Any = None,
    vehicle: Vehicle | None = None,
    use_pdlf: bool = True,
    max_depth: int = 6,
    max_boxes: int = 64,
    time_limit: float | None = None,
    decay_tol: float | None = None,
    check_points: bool = True,
    eps: float = 1e-6,
    progress: Progress = None,
) -> TimeVaryingResult:
    """Is the time-varying burn certified for the gains (kp, kd) over the actuator box?

    Parameters
    ----------
    kp, kd : float
        PD gains.
    tau1, tau2, zeta : (float, float)
        Steering-machine intervals (s, s, -); ignored when ``scenario`` is given.
    t : (float, float)
        Burn window (s) giving the range and rate bound of a_psidelta.
    scenario : object, optional
        Anything with ``.tau1, .tau2, .zeta, .t`` (and optionally ``.vehicle``, and
        ``.a_range`` / ``.a_rate_bound``, e.g. :class:`robustyaw.model.scenario.Scenario`
        with its relative error on a_psidelta, which then replace the vehicle's).
    vehicle : Vehicle, optional
        Defaults to :meth:`Vehicle.paper`.
    use_pdlf : bool
        Try the rate-bounded PDLF on boxes the quadratic test fails.
    max_depth, max_boxes : int, int
        Subdivision budget (work): split depth and number of boxes tested; identical
        runs give identical verdicts.
    time_limit : float or None
        Optional limit on this process's CPU time (s), an explicit opt-in: a stop by it
        is recorded as ``stopped_by = "stopped by time: machine-dependent"``. ``None``
        (default): none.
    decay_tol : float, optional
        When given, the largest decay rate of each certified box is found by
        bisection to this tolerance (1/s), with either test (the box's stored
        certificate and ``test`` are then the ones at that rate), and the minimum
        over the boxes is reported.
    check_points : bool
        First test the 8 corners and the centre of the actuator box as single
        points; if one fails every test, stop there with ``NOT_CERTIFIED`` and list
        it in ``obstructions``. Rationale: the strict LMIs are monotone (a P for a
        box also works for every point in it), so a box containing a failing point
        cannot pass; with the margin eps and the per-box scaling this holds only up
        to the margin, so the early stop is a (documented) heuristic; set
        ``check_points=False`` to subdivide regardless.
    eps : float
        LMI margin.
    progress : callable(done, total, message) or None
        Called after each box test.

    Returns
    -------
    TimeVaryingResult

    Examples
    --------
    The paper's actuator (tau1 = 0.001 s, tau2 = 0.02 s, zeta = 0.4) with a varying
    over the burn, for the well-damped gains (5, 1):

    >>> res = time_varying_certificate(5.0, 1.0, (0.001, 0.001), (0.02, 0.02), (0.4, 0.4))
    >>> res.verdict.value, res.sub_boxes[0].test
    ('certified stable', 'quadratic')
    """
    kp = finite_float(kp, "kp", RegionError)
    kd = finite_float(kd, "kd", RegionError)
    if max_depth < 0 or max_boxes < 1:
        raise RegionError(f"`max_depth` must be >= 0 and `max_boxes` >= 1, got "
                          f"{max_depth}, {max_boxes}")
    t0 = time.perf_counter()
    c0 = time.process_time()
    full, a_range, a_rate = _scenario(scenario, tau1, tau2, zeta, t, vehicle)
    assumptions = {
        "actuator": "tau1, tau2, zeta constant during the burn, anywhere in the box",
        "a_psidelta": f"any a(t) in [{a_range[0]:.4g}, {a_range[1]:.4g}]; the pdlf-rate "
                      f"test also assumes |a'| <= {a_rate:.4g}",
        "embedding": OVERBOUNDING,
    }
    witness = _frozen_witness(kp, kd, full, a_range)
    if witness is not None:
        emb = YawEmbedding(kp, kd, *full, a_range, a_rate)
        _, cert = _test_box(emb, False, eps)
        sub = (SubBoxCertificate(full, None, cert),)
        return TimeVaryingResult(kp, kd, full, a_range, a_rate, sub, Verdict.UNSTABLE_MEMBER,
                                 witness=witness, elapsed=time.perf_counter() - t0,
                                 assumptions=assumptions)
    if check_points:
        corners = [tuple(float(x) for x in c) for c in np.array(np.meshgrid(
            *full, indexing="ij")).reshape(3, -1).T]
        corners.append(tuple(0.5 * (lo + hi) for lo, hi in full))
        obstructions, failed = [], []
        for j, pt in enumerate(dict.fromkeys(corners)):
            emb = YawEmbedding(kp, kd, *((x, x) for x in pt), a_range, a_rate)
            name, cert = _test_box(emb, use_pdlf, eps)
            if progress is not None:
                progress(j + 1, len(corners), f"point {pt}: {name or 'failed'}")
            if name is None:
                obstructions.append(pt)
                failed.append(SubBoxCertificate(tuple((x, x) for x in pt), None, cert))
        if obstructions:
            return TimeVaryingResult(kp, kd, full, a_range, a_rate, tuple(failed),
                                     Verdict.NOT_CERTIFIED,
                                     elapsed=time.perf_counter() - t0, assumptions=assumptions,
                                     obstructions=tuple(obstructions))
    queue: list[tuple[Box, int]] = [(full, 0)]
    done: list[SubBoxCertificate] = []
    tested, exhausted, stopped_by = 0, False, ""
    while queue:
        box, depth = queue.pop(0)
        out_of_time = time_limit is not None and time.process_time() - c0 > time_limit
        if tested >= max_boxes or out_of_time:
            exhausted = True
            stopped_by = stopped_by or (TIME_STOP if out_of_time else "box budget")
            emb = YawEmbedding(kp, kd, *box, a_range, a_rate)
            done.append(SubBoxCertificate(box, None, quadratic_stability(
                emb.vertices(), eps=eps, scaling=emb.scaling), depth=depth))
            continue
        emb = YawEmbedding(kp, kd, *box, a_range, a_rate)
        name, cert = _test_box(emb, use_pdlf, eps)
        tested += 1
        if progress is not None:
            progress(tested, tested + len(queue), f"box depth {depth}: {name or 'failed'}")
        if name is not None:
            decay = math.nan
            if decay_tol is not None:
                decay, dcert, dname = _box_decay(emb, use_pdlf, eps, decay_tol)
                if dcert is not None:
                    cert, name = dcert, dname
            done.append(SubBoxCertificate(box, name, cert, decay, depth))
        elif depth < max_depth:
            queue.extend((b, depth + 1) for b in _split(box, full))
        else:
            exhausted = True
            stopped_by = stopped_by or "depth limit"
            done.append(SubBoxCertificate(box, None, cert, depth=depth))
    all_ok = all(s.certified for s in done)
    decay_rate = math.nan
    if all_ok and decay_tol is not None:
        decay_rate = min(s.decay for s in done)
    return TimeVaryingResult(
        kp, kd, full, a_range, a_rate, tuple(done),
        Verdict.CERTIFIED_STABLE if all_ok else Verdict.NOT_CERTIFIED,
        decay_rate=decay_rate, budget_exhausted=exhausted and not all_ok,
        stopped_by=stopped_by if exhausted and not all_ok else "",
        elapsed=time.perf_counter() - t0, assumptions=assumptions,
    )

