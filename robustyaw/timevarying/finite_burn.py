"""Finite-burn guarantees: certified growth and peak engine deflection over the window.

The burn lasts a fraction of a second, so asymptotic decay is not the whole question.
For one gain pair, every actuator of the scenario box (constant during the burn) and
every ``a(t)`` in the burn's range with ``|a'| <= rho``, a Lyapunov function
``V = z'P(q, a)z`` (the cell Lyapunov functions of :mod:`robustyaw.timevarying.gain_cell`,
natural coordinates ``z = (psi, psi', delta, tau2 delta', e - Kp psi - Kd psi')``)
gives two bounds:

* **growth**: ``V' <= 2 lambda V`` (``lambda`` may be positive) and
  ``I <= P <= kappa I`` give ``|z(t1)| <= gamma |z(t0)|`` with
  ``gamma = sqrt(kappa) exp(lambda (t1 - t0))``;
* **peak deflection**: with the disturbance ``w = M_z(t)``, ``|w| <= w_max`` over the
  window, ``V' <= 2 lambda V + mu w^2`` and ``P >= c'c`` (``delta = c z``) give, by
  Gronwall, ``V(t) <= exp(2 lambda t) V(t0) + mu w_max^2 (exp(2 lambda t) - 1)/(2 lambda)``
  and ``|delta(t)|^2 <= (c P^-1 c') V(t)``, so ``|delta(t)| <= sqrt(r V_max)`` over the
  window, from ``V(t0) <= beta = max x0'P x0`` (the initial state at the window's
  start). ``lambda`` is chosen on a grid (the LMIs are linear for fixed lambda).

Both are re-checked from their numbers by :meth:`FiniteBurnCertificate.verify`, which
rebuilds the vertex matrices, re-derives ``beta``, ``r = max c P^-1 c'`` (convex in P,
so its maximum over the polytope of P is at a vertex) and ``kappa``, and recomputes the
bounds. A failed search is reported ``NOT_CERTIFIED`` with the reason.

References
----------
S. Boyd, L. El Ghaoui, E. Feron, V. Balakrishnan, *Linear Matrix Inequalities in
System and Control Theory*, SIAM, 1994, sections 6.1.1 (invariant ellipsoids, reachable
sets with unit-peak inputs) and 6.2.2 (output peak).
"""

from __future__ import annotations

import enum
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.analyses.certificate import SolverStatus
from robustyaw.analyses.claims import at_least, positive
from robustyaw.analyses.lmi import balancing_scaling
from robustyaw.analyses.verification import Check, VerificationReport
from robustyaw.errors import CertificateError
from robustyaw.model.scenario import Scenario
from robustyaw.timevarying.cell_geometry import (
    CellGeometry,
    Coordinates,
    cell_matrix,
    q_box,
)
from robustyaw.timevarying.claim import BurnClaim
from robustyaw.timevarying.sdp import SDP
from robustyaw.validation import finite_float

__all__ = ["BurnVerdict", "FiniteBurnCertificate", "finite_burn_certificate"]

N = 5
COORDS = Coordinates.NATURAL
C_DELTA = np.eye(N)[2]
LAMBDAS = (-1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0, 2.0, 4.0)
#: Relative margin of a stated bound over its float recomputation.
STATED_MARGIN = 1e-9


class BurnVerdict(enum.Enum):
    """Outcome of a finite-burn bound."""

    CERTIFIED = "certified"
    NOT_CERTIFIED = "not certified"


def _sym(m):
    return 0.5 * (m + np.swapaxes(m, -1, -2))


def _growth_factor(lam: float, T: float) -> float:
    """``(exp(2 lam T) - 1) / (2 lam)`` (T when lam = 0)."""
    return T if lam == 0.0 else math.expm1(2.0 * lam * T) / (2.0 * lam)


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class BoundPart:
    """One Lyapunov bound: ``P(d, a) = Q0(a) + sum_i d_i Q_i(a)`` on two a nodes.

    ``kind`` is ``"growth"`` (no disturbance) or ``"peak"`` (with ``mu``).
    """

    kind: str
    lam: float
    mu: float
    Q0: np.ndarray          # (2, 5, 5)
    Q: np.ndarray           # (2, k, 5, 5)
    M: np.ndarray           # (k + 1, 5, 5) curvature slacks
    value: float            # the bound it claims (gamma or peak |delta|)


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class FiniteBurnCertificate:
    """Certified growth and peak engine deflection over the burn window.

    Attributes
    ----------
    kp, kd : float
    box : (tau1, tau2, zeta) intervals
    a_range : (float, float)
    a_rate : float
    window : (float, float)
        Burn window (s); the initial state is given at its start.
    x0 : numpy.ndarray, shape (5,)
        Initial cascade state (psi, psi', delta, delta', e).
    w_max : float
        Bound on ``|M_z(t)|`` over the window (1/s^2).
    verdict : BurnVerdict
    reason : str
        Why not certified (empty when certified).
    growth, peak : BoundPart or None
    scaling : numpy.ndarray
    eps : float
    elapsed : float
    """

    kp: float
    kd: float
    box: tuple[tuple[float, float], ...]
    a_range: tuple[float, float]
    a_rate: float
    window: tuple[float, float]
    x0: np.ndarray
    w_max: float
    verdict: BurnVerdict
    reason: str
    growth: BoundPart | None
    peak: BoundPart | None
    scaling: np.ndarray
    eps: float = 1e-7
    elapsed: float = 0.0
    assumptions: dict[str, str] = field(default_factory=dict)

    @property
    def certified(self) -> bool:
        """True when the verdict is CERTIFIED and :meth:`verify` passes."""
        return self.verdict is BurnVerdict.CERTIFIED and bool(self.verify())

    @property
    def gamma(self) -> float:
        """Certified ``|z(t1)| / |z(t0)|`` bound (nan when not certified)."""
        return self.growth.value if self.growth is not None else math.nan

    @property
    def delta_bound(self) -> float:
        """Certified bound on ``|delta(t)|`` over the window (rad; nan when not certified)."""
        return self.peak.value if self.peak is not None else math.nan

    def _geometry(self) -> CellGeometry:
        return CellGeometry.build((self.kp, self.kp), (self.kd, self.kd), self.box,
                                  np.array(self.a_range), self.scaling, COORDS)

    def _z0(self) -> np.ndarray:
        z = np.array(self.x0, dtype=float)
        z[4] -= self.kp * z[0] + self.kd * z[1]      # epsilon = e - Kp psi - Kd psi'
        return z / self.scaling

    def _check(self, part: BoundPart, geo: CellGeometry) -> tuple[list[Check], float]:
        """Derivative checks of one part, and the bound recomputed from its numbers."""
        t = self.scaling
        dep = [i for i in (2, 3, 4) if i in geo.grads]
        w = self.a_range[1] - self.a_range[0]
        d = geo.signs[:, dep]
        Pn = [_sym(part.Q0[j][None] + np.einsum("vk,kij->vij", d, part.Q[j])) for j in (0, 1)]
        dP = Pn[1] - Pn[0]
        extra, slack = 0.0, np.zeros((N, N))
        for k, i in enumerate(dep):
            Mi = _sym(part.M[k])
            curv = min(float(np.linalg.eigvalsh(Mi + _sym(
                np.swapaxes(geo.grads[i][j], 1, 2) @ part.Q[j, k]
                + part.Q[j, k] @ geo.grads[i][j]))[..., 0].min()) for j in (0, 1))
            extra += max(0.0, -curv) + max(0.0, -float(np.linalg.eigvalsh(Mi)[0]))
            slack = slack + Mi
        Ma = _sym(part.M[-1])
        AaT = np.swapaxes(geo.Aa, 1, 2)
        curv = float(np.linalg.eigvalsh(w * Ma[None] + _sym(AaT @ dP + dP @ geo.Aa))[..., 0]
                     .min()) / w
        extra += (w**2 / 4.0) * (max(0.0, -curv) + max(0.0, -float(np.linalg.eigvalsh(Ma)[0])))
        slack = slack + (w**2 / 4.0) * Ma
        B = np.zeros(N)
        B[1], B[4] = 1.0, -self.kd
        B = B / t
        worst = -math.inf
        for j in (0, 1):
            A, P = geo.A[j], Pn[j]
            F = np.swapaxes(A, 1, 2) @ P + P @ A + slack - 2.0 * part.lam * P
            for nu in (-self.a_rate, self.a_rate):
                blk = F + (nu / w) * dP
                if part.kind == "peak":
                    PB = P @ B
                    blk = np.block([[blk, PB[..., None]],
                                    [PB[:, None, :], -part.mu * np.ones((len(P), 1, 1))]])
                worst = max(worst, float(np.linalg.eigvalsh(_sym(blk))[..., -1].max()) + extra)
        checks = [Check.at_most(f"{part.kind}: dV/dt <= 2 lambda V"
                           + (" + mu w^2" if part.kind == "peak" else ""), worst,
                           -0.5 * self.eps)]
        Ps = np.concatenate(Pn)
        lmin = float(np.linalg.eigvalsh(Ps)[:, 0].min())
        checks.append(Check.at_most(f"{part.kind}: P > 0 at the vertices", -lmin, 0.0))
        if lmin <= 0:
            return checks, math.inf
        T = self.window[1] - self.window[0]
        if part.kind == "growth":
            tinv = 1.0 / t
            Pz = tinv[None, :, None] * Ps * tinv[None, None, :]
            ev = np.linalg.eigvalsh(Pz)
            kappa = float(ev[:, -1].max() / ev[:, 0].min())
            return checks, math.sqrt(kappa) * math.exp(part.lam * T)
        c = C_DELTA * t
        r = float(max(c @ np.linalg.solve(P, c) for P in Ps))
        z0 = self._z0()
        beta = float(max(z0 @ P @ z0 for P in Ps))
        vmax = max(beta, math.exp(2.0 * part.lam * T) * beta
                   + part.mu * self.w_max**2 * _growth_factor(part.lam, T))
        return checks, math.sqrt(r * vmax)

    def claim_checks(self, claim: Scenario | None = None,
                     gains: tuple[float, float] | None = None) -> list[Check]:
        """Own well-posedness, then (with ``claim``) coverage of the scenario's claim.

        Own: ``eps > 0``, a finite ``a_rate >= 0`` and ``w_max >= 0``, finite ``lambda``
        and ``mu >= 0`` in every stored bound. Claim: the certificate's box, a range
        and rate cover the scenario's (:class:`~robustyaw.timevarying.claim.BurnClaim`),
        its window is the scenario's burn window, its ``w_max`` at least the scenario's
        bound on ``|M_z|`` over it, and its initial state the vehicle's. ``gains``: the
        gain pair the bounds are used for (exactly the certificate's).
        """
        checks = [positive("eps", self.eps)]
        for name, x in (("a_rate", self.a_rate), ("w_max", self.w_max)):
            x = float(x)
            good = math.isfinite(x) and x >= 0
            checks.append(Check(f"{name} is a finite number >= 0", -x if good else math.inf,
                                0.0, bool(good)))
        for part in (self.growth, self.peak):
            if part is not None:
                good = math.isfinite(part.lam) and math.isfinite(part.mu) and part.mu >= 0
                checks.append(Check(f"{part.kind}: finite lambda, mu >= 0",
                                    0.0 if good else math.inf, 0.0, bool(good)))
        if gains is not None:
            same = (float(gains[0]), float(gains[1])) == (float(self.kp), float(self.kd))
            checks.append(Check(f"gains ({self.kp:.17g}, {self.kd:.17g}) are the claimed "
                                f"{tuple(gains)}", 0.0 if same else math.inf, 0.0, bool(same)))
        if claim is None:
            return checks
        if not isinstance(claim, Scenario):
            raise CertificateError(f"`claim` must be a Scenario, got {type(claim).__name__}")
        want = BurnClaim.from_scenario(claim).for_cell((self.kp, self.kp), (self.kd, self.kd))
        checks += want.checks(box=self.box, a_range=self.a_range, a_rate=self.a_rate,
                              kp=(self.kp, self.kp), kd=(self.kd, self.kd))
        same = tuple(map(float, self.window)) == tuple(map(float, claim.t))
        checks.append(Check(f"window {list(self.window)} is the scenario's {list(claim.t)}",
                            0.0 if same else math.inf, 0.0, bool(same)))
        if self.peak is not None:
            lo, hi = claim.vehicle.coefficient_range("M_z", claim.t)
            checks.append(at_least("|M_z| bound", self.w_max, max(abs(lo), abs(hi))))
        veh = claim.vehicle
        x0 = np.array([veh.psi0, veh.psi_rate0, 0.0, 0.0, 0.0])
        same = bool(np.array_equal(np.asarray(self.x0, dtype=float), x0))
        checks.append(Check("initial state is the vehicle's (psi0, psi_rate0, 0, 0, 0)",
                            0.0 if same else math.inf, 0.0, same))
        return checks

    def verify(self, claim: Scenario | None = None, *, rigorous: bool = False,
               gains: tuple[float, float] | None = None) -> VerificationReport:
        """Re-check both bounds from the stored numbers; truthy when they hold.

        Each stored bound must be at least the one recomputed from its matrices. With
        ``claim`` (the scenario the bounds are used for) and ``gains`` the certificate
        must cover them (:meth:`claim_checks`). With ``rigorous`` the float re-check is
        followed by a proof in outward-rounded ball arithmetic
        (:func:`robustyaw.timevarying.burn_balls.verify_burn_rigorous`).
        """
        if isinstance(claim, bool):
            raise CertificateError("pass `rigorous` by keyword: verify(rigorous=...)")
        pre = VerificationReport.from_checks(self.claim_checks(claim, gains),
                                             rigorous=rigorous)
        if not pre:
            return VerificationReport.failure(
                f"the certificate does not cover the claim: {pre.reason}", rigorous=rigorous,
                checks=pre.checks)
        floats = self._verify_float()
        if not rigorous or not floats:
            return (VerificationReport.failure(floats.reason, rigorous=rigorous,
                                               checks=floats.checks)
                    if rigorous else floats)
        from robustyaw.timevarying.burn_balls import verify_burn_rigorous

        return verify_burn_rigorous(self)

    def _verify_float(self) -> VerificationReport:
        """The numpy re-check of :meth:`verify`."""
        if self.growth is None and self.peak is None:
            return VerificationReport.failure("no bound to check")
        geo = self._geometry()
        checks: list[Check] = []
        for part in (self.growth, self.peak):
            if part is None:
                continue
            arrays = (part.Q0, part.Q, part.M)
            if not all(np.all(np.isfinite(a)) for a in arrays):
                checks.append(Check.at_most(f"{part.kind}: finite numbers", 1.0, 0.0))
                continue
            cks, value = self._check(part, geo)
            checks += cks
            checks.append(Check.at_most(f"{part.kind}: recomputed bound <= stated bound", value,
                                   part.value))
        return VerificationReport.from_checks(tuple(checks))

    def summary(self) -> str:
        """Readable account of both bounds (or the reason they are missing)."""
        head = (f"Finite-burn bounds, Kp={self.kp:g}, Kd={self.kd:g}, t in "
                f"[{self.window[0]:g}, {self.window[1]:g}] s: {self.verdict.value}")
        lines = [head]
        if self.growth is not None:
            lines.append(f"  growth: |z(t1)| <= {self.gamma:.4g} |z(t0)| (lambda = "
                         f"{self.growth.lam:g} 1/s)")
        if self.peak is not None:
            lines.append(f"  peak: |delta(t)| <= {self.delta_bound:.4g} rad "
                         f"({math.degrees(self.delta_bound):.3g} deg) from psi0 = "
                         f"{self.x0[0]:g} rad, psi'0 = {self.x0[1]:g} rad/s, "
                         f"|M_z| <= {self.w_max:.3g} 1/s^2 (lambda = {self.peak.lam:g} 1/s)")
        if self.reason:
            lines.append(f"  {self.reason}")
        return "\n".join(lines)

    @classmethod
    def from_dict(cls, data: Any) -> FiniteBurnCertificate:
        """Rebuild from :meth:`to_dict` data (see
        :func:`robustyaw.timevarying.burn_io.certificate_from_dict`)."""
        from robustyaw.timevarying.burn_io import certificate_from_dict

        return certificate_from_dict(data)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (every number :meth:`verify` needs)."""
        def part(p):
            if p is None:
                return None
            return {"kind": p.kind, "lambda": p.lam, "mu": p.mu, "Q0": p.Q0.tolist(),
                    "Q": p.Q.tolist(), "M": p.M.tolist(), "value": p.value}

        return {
            "kp": self.kp, "kd": self.kd, "box": [list(b) for b in self.box],
            "a_range": list(self.a_range), "a_rate": self.a_rate,
            "window": list(self.window), "x0": self.x0.tolist(), "w_max": self.w_max,
            "verdict": self.verdict.value, "reason": self.reason,
            "gamma": None if math.isnan(self.gamma) else self.gamma,
            "delta_bound": None if math.isnan(self.delta_bound) else self.delta_bound,
            "growth": part(self.growth), "peak": part(self.peak),
            "scaling": self.scaling.tolist(), "eps": self.eps,
            "assumptions": dict(self.assumptions),
        }


def _solve_part(kind: str, geo: CellGeometry, lam: float, a_range, a_rate, kd, z0, w_max,
                T, scaling, eps, physical: bool = False):
    """One LMI solve for a fixed lambda; the BoundPart or None."""
    eye = np.eye(N)
    dep = [i for i in (2, 3, 4) if i in geo.grads]
    w = a_range[1] - a_range[0]
    prog = SDP()
    Q0 = [prog.matrix(N) for _ in (0, 1)]
    Q = [[prog.matrix(N) for _ in dep] for _ in (0, 1)]
    Ms = [prog.matrix(N) for _ in range(len(dep) + 1)]

    def P(j, s):
        return [(Q0[j], 1.0)] + [(Y, s[i]) for Y, i in zip(Q[j], dep, strict=True) if s[i]]

    def lin(parts, coef=1.0, L=eye, R=eye):
        return [(Y, 0.5 * coef * c, L, R) for Y, c in parts]

    def lyap(parts, B, L=eye):     # embedded B'P + PB
        return [(Y, c, L, B @ L) for Y, c in parts]

    for k, i in enumerate(dep):
        prog.lmi([(Ms[k], 0.5, eye, eye)])
        for j in (0, 1):
            for G in np.unique(geo.grads[i][j].round(12), axis=0):
                prog.lmi([(Ms[k], 0.5, eye, eye), (Q[j][k], 1.0, eye, G)])
    prog.lmi([(Ms[-1], 0.5, eye, eye)])
    for v, s in enumerate(geo.signs):
        dP = P(1, s) + [(Y, -c) for Y, c in P(0, s)]
        prog.lmi([(Ms[-1], 0.5 * w, eye, eye)] + lyap(dP, geo.Aa[v]))
    slack = [(M, 0.5, eye, eye) for M in Ms[:-1]] + [(Ms[-1], 0.5 * w**2 / 4.0, eye, eye)]
    n_out = N + 1 if kind == "peak" else N
    E = np.eye(N, n_out)                                      # embeds the state block
    Bz = np.zeros(N)
    Bz[1], Bz[4] = 1.0, -kd
    Bz = Bz / scaling
    if kind == "peak":
        mu = prog.scalar()
        bound = prog.scalar()
        beta = prog.scalar()
        prog.minimise(bound)
        growth = math.exp(2.0 * lam * T)
        g = _growth_factor(lam, T)
        prog.lmi([(bound, np.ones((1, 1))), (beta, -np.ones((1, 1)))], N=1)
        prog.lmi([(bound, np.ones((1, 1))), (beta, -growth * np.ones((1, 1))),
                  (mu, -w_max**2 * g * np.ones((1, 1)))], N=1)
        cz = C_DELTA * scaling
        for j in (0, 1):
            for s in geo.signs:
                prog.lmi(lin(P(j, s)), -np.outer(cz, cz) - eps * eye)      # P >= c'c
                prog.lmi([(beta, np.ones((1, 1)))]                         # beta >= z0'Pz0
                         + [(Y, -0.5 * c, z0[:, None], z0[:, None]) for Y, c in P(j, s)],
                         N=1)
    else:
        # D <= P <= kappa D with D = T^2 (physical cond) or I (balanced coordinates,
        # better conditioned); gamma is recomputed from P_z = T^-1 P T^-1 by the re-check
        D = np.diag(scaling**2) if physical else eye
        kappa = prog.scalar()
        prog.minimise(kappa)
        for j in (0, 1):
            for s in geo.signs:
                prog.lmi(lin(P(j, s)), -D)                                # P >= D
                prog.lmi([(kappa, D)] + lin(P(j, s), -1.0), N=N)          # P <= kappa D
    for j in (0, 1):
        for v, s in enumerate(geo.signs):
            A = geo.A[j][v]
            dP = P(1, s) + [(Y, -c) for Y, c in P(0, s)]
            base = (lyap(P(j, s), A, E) + [(M, c, E, E) for M, c, _, _ in slack]
                    + lin(P(j, s), -2.0 * lam, E, E))
            if kind == "peak":
                last = np.eye(n_out)[N]
                base += [(Y, c, E, Bz[:, None] @ last[None, :]) for Y, c in P(j, s)]  # PB
                base += [(mu, -np.outer(last, last))]
            for sgn in (-1.0, 1.0):
                prog.lmi(base + lin(dP, sgn * a_rate / w, E, E), eps * np.eye(n_out),
                         sign=-1.0, N=n_out)
    status, x = prog.solve({"tol_gap_abs": 1e-8, "tol_gap_rel": 1e-7, "tol_feas": 1e-8,
                            "presolve_enable": False, "chordal_decomposition_enable": False})
    if x is None or status in (SolverStatus.INFEASIBLE, SolverStatus.ERROR):
        return None
    q0 = np.array([SDP.value(x, X) for X in Q0])
    qd = np.array([[SDP.value(x, Y) for Y in row] for row in Q]).reshape(2, len(dep), N, N)
    mv = np.array([SDP.value(x, X) for X in Ms])
    mu_v = SDP.value(x, mu) if kind == "peak" else 0.0
    return BoundPart(kind, lam, max(mu_v, 0.0), q0, qd, mv, math.nan)


def finite_burn_certificate(
    kp: float,
    kd: float,
    scenario: Scenario,
    *,
    x0=None,
    lambdas: tuple[float, ...] = LAMBDAS,
    disturbance: bool = True,
    eps: float = 1e-7,
) -> FiniteBurnCertificate:
    """Certified growth factor and peak |delta| over the scenario's burn window.

    Parameters
    ----------
    kp, kd : float
        Gain pair.
    scenario : Scenario
        Actuator box, burn window (range and rate bound of a_psidelta, bound on
        ``|M_z|``), vehicle (initial values ``psi0``, ``psi_rate0``).
    x0 : array_like of 5, optional
        Initial cascade state (psi, psi', delta, delta', e) at the window's start;
        default the vehicle's ``(psi0, psi_rate0, 0, 0, 0)``.
    lambdas : tuple of float
        Grid of ``lambda`` (1/s) tried for both bounds.
    disturbance : bool
        Include ``|M_z(t)| <= w_max`` in the peak bound.
    eps : float
        Margin of the derivative LMIs.

    Returns
    -------
    FiniteBurnCertificate

    Examples
    --------
    >>> sc = Scenario(tau1=(0.001, 0.002), tau2=(0.02, 0.021), zeta=(0.35, 0.4),
    ...               t=(0.55, 0.6))
    >>> cert = finite_burn_certificate(0.2975, 0.825, sc, lambdas=(0.0, 1.0))
    >>> cert.verdict.value, bool(cert.verify()), cert.delta_bound < sc.vehicle.delta_limit
    ('certified', True, True)
    """
    if not isinstance(scenario, Scenario):
        raise CertificateError(f"`scenario` must be a Scenario, got {type(scenario).__name__}")
    kp = finite_float(kp, "kp", CertificateError)
    kd = finite_float(kd, "kd", CertificateError)
    if not lambdas or not all(math.isfinite(x) for x in lambdas):
        raise CertificateError(f"`lambdas` must be a non-empty tuple of numbers, got {lambdas!r}")
    t_start = time.perf_counter()
    veh = scenario.vehicle
    x = np.array([veh.psi0, veh.psi_rate0, 0.0, 0.0, 0.0]) if x0 is None else np.array(
        x0, dtype=float)
    if x.shape != (N,) or not np.all(np.isfinite(x)):
        raise CertificateError(f"`x0` must be 5 finite numbers (psi, psi', delta, delta', e), "
                               f"got {x0!r}")
    box, a_range, a_rate = scenario.actuator_box, scenario.a_range, scenario.a_rate_bound
    if disturbance:
        lo, hi = veh.coefficient_range("M_z", scenario.t)
        w_max = max(abs(lo), abs(hi))
    else:
        w_max = 0.0
    T = scenario.t[1] - scenario.t[0]
    centre = [0.5 * (lo + hi) for lo, hi in q_box((kp, kp), (kd, kd), box, COORDS)]
    scaling = balancing_scaling(cell_matrix(centre, 0.5 * sum(a_range), COORDS))
    geo = CellGeometry.build((kp, kp), (kd, kd), box, np.array(a_range), scaling, COORDS)
    z0 = x.copy()
    z0[4] -= kp * x[0] + kd * x[1]
    z0 = z0 / scaling
    assumptions = {
        "actuator": "tau1, tau2, zeta constant during the burn, anywhere in the box",
        "a_psidelta": f"any a(t) in [{a_range[0]:.4g}, {a_range[1]:.4g}] with "
                      f"|a'| <= {a_rate:.4g}",
        "disturbance": f"|M_z(t)| <= {w_max:.4g} over t in {list(scenario.t)} s"
                       if disturbance else "none",
        "initial state": "x0 at the window's start t0",
        "norm": "|z| with z = (psi, psi', delta, tau2 delta', e - Kp psi - Kd psi')",
    }
    base = FiniteBurnCertificate(kp, kd, box, a_range, a_rate, scenario.t, x, w_max,
                                 BurnVerdict.NOT_CERTIFIED, "", None, None, scaling, eps,
                                 assumptions=assumptions)
    best: dict[str, BoundPart | None] = {"growth": None, "peak": None}
    trials = [("growth", lam, phys) for lam in lambdas for phys in (False, True)]
    trials += [("peak", lam, False) for lam in lambdas]
    for kind, lam, phys in trials:
        part = _solve_part(kind, geo, float(lam), a_range, a_rate, kd, z0, w_max, T,
                           scaling, eps, phys)
        if part is None:
            continue
        cks, value = _with(base, kind, part, math.inf)._check(part, geo)
        if not all(c.passed for c in cks) or not math.isfinite(value):
            continue
        # stated with a relative 1e-9 above the float value, so that the proof in balls
        # (outward-rounded eigenvalue bounds) fits under it
        value = value * (1.0 + STATED_MARGIN)
        if best[kind] is None or value < best[kind].value:
            best[kind] = BoundPart(kind, part.lam, part.mu, part.Q0, part.Q, part.M, value)
    missing = [k for k, v in best.items() if v is None]
    reason = ""
    if missing:
        reason = (f"not certified: no lambda in {list(lambdas)} gave a verified "
                  f"{' or '.join(missing)} LMI for the whole actuator box")
    verdict = BurnVerdict.NOT_CERTIFIED if missing else BurnVerdict.CERTIFIED
    return FiniteBurnCertificate(kp, kd, box, a_range, a_rate, scenario.t, x, w_max, verdict,
                                 reason, best["growth"], best["peak"], scaling, eps,
                                 time.perf_counter() - t_start, assumptions)


def _with(cert: FiniteBurnCertificate, kind: str, part: BoundPart, value: float):
    p = BoundPart(kind, part.lam, part.mu, part.Q0, part.Q, part.M, value)
    return FiniteBurnCertificate(cert.kp, cert.kd, cert.box, cert.a_range, cert.a_rate,
                                 cert.window, cert.x0, cert.w_max, cert.verdict, cert.reason,
                                 p if kind == "growth" else None,
                                 p if kind == "peak" else None, cert.scaling, cert.eps)
