"""Typed Lyapunov certificates that re-check themselves from their own numbers.

A :class:`LyapunovCertificate` stores the decision variables an LMI solver returned
(the P matrices), the matrices they certify, the margin ``eps`` used to make strict
inequalities non-strict, the state scaling, the method name and the solver status
(mapped once onto :class:`SolverStatus`). :meth:`LyapunovCertificate.verify`
rebuilds every LMI of the method from the stored numbers (no solver) and checks it
with half the margin, first in floating point, then as a proof in outward-rounded
ball arithmetic (:mod:`robustyaw.analyses.lmi_checks`); it returns a
:class:`~robustyaw.analyses.verification.VerificationReport`, falsy when it fails.
:attr:`LyapunovCertificate.certified` is true only for an ``OPTIMAL`` solve whose
numbers pass the rigorous :meth:`verify`.

Methods (the ``method`` field):

``"quadratic"``
    One ``P = P' > 0`` with ``A_i' P + P A_i + 2 decay P < 0`` for every stored
    vertex ``A_i`` (quadratic stability of the polytope ``conv{A_i}``; Boyd et al.
    1994, section 5.1). Covers arbitrary time variation inside the polytope.
``"pdlf-multiconvex"``
    ``P(theta) = P0 + sum_i theta_i P_i`` for ``A(theta) = A0 + sum_i theta_i A_i``
    on a parameter box with rate box ``theta_i' in [nu_lo, nu_hi]``; conditions of
    Gahinet, Apkarian and Chilali (1996): vertex negativity of
    ``A(theta)'P(theta) + P(theta)A(theta) + sum_i nu_i P_i + 2 decay P(theta)`` plus
    the multi-convexity constraints ``A_i' P_i + P_i A_i >= 0``. :meth:`verify` is
    sound even when a multi-convexity constraint is violated slightly: it adds the
    curvature allowance ``sum_i c_i w_i^2 / 4`` (``c_i`` = the violation, ``w_i`` the
    box width) to every vertex eigenvalue.
``"d-stability"``
    Common ``X = X' > 0`` for the dual-form pole-region LMIs of Chilali and Gahinet
    (1996): ``A X + X A' + 2 decay X < 0`` and, for a damping cone of half-angle
    ``t = acos(zeta_min)``, ``[[sin t (AX+XA'), cos t (AX-XA')], [cos t (XA'-AX),
    sin t (AX+XA')]] < 0``.

References
----------
S. Boyd, L. El Ghaoui, E. Feron, V. Balakrishnan, *Linear Matrix Inequalities in
System and Control Theory*, SIAM, 1994.
P. Gahinet, P. Apkarian, M. Chilali, "Affine parameter-dependent Lyapunov functions
and real parametric uncertainty", IEEE TAC 41(3), 436-442, 1996.
M. Chilali, P. Gahinet, "H-infinity design with pole placement constraints: an LMI
approach", IEEE TAC 41(3), 358-367, 1996.
"""

from __future__ import annotations

import enum
import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from robustyaw.analyses.claims import at_least, covers_box, positive
from robustyaw.analyses.lmi_checks import box_vertices, verify_certificate
from robustyaw.analyses.verification import Check, VerificationReport
from robustyaw.errors import CertificateError
from robustyaw.validation import json_fields

__all__ = ["SolverStatus", "Check", "VerificationReport", "LyapunovCertificate", "LmiClaim",
           "METHODS"]

METHODS = ("quadratic", "pdlf-multiconvex", "d-stability")


class SolverStatus(enum.Enum):
    """Solver outcome, mapped once from cvxpy's status strings.

    ``optimal`` -> OPTIMAL; ``optimal_inaccurate`` -> INACCURATE; ``infeasible`` and
    ``infeasible_inaccurate`` -> INFEASIBLE; anything else, or an exception -> ERROR.
    """

    OPTIMAL = "optimal"
    INACCURATE = "inaccurate"
    INFEASIBLE = "infeasible"
    ERROR = "error"

    @classmethod
    def from_cvxpy(cls, status: str | None) -> SolverStatus:
        """Map a cvxpy status string.

        Examples
        --------
        >>> SolverStatus.from_cvxpy("optimal_inaccurate")
        <SolverStatus.INACCURATE: 'inaccurate'>
        >>> SolverStatus.from_cvxpy("infeasible_inaccurate")
        <SolverStatus.INFEASIBLE: 'infeasible'>
        """
        return {
            "optimal": cls.OPTIMAL,
            "optimal_inaccurate": cls.INACCURATE,
            "infeasible": cls.INFEASIBLE,
            "infeasible_inaccurate": cls.INFEASIBLE,
        }.get(status or "", cls.ERROR)


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class LmiClaim:
    """What a :class:`LyapunovCertificate` is used for.

    Attributes
    ----------
    matrices : tuple of numpy.ndarray
        Unscaled vertex matrices (quadratic, d-stability) or ``(A0, A1, ..., Ak)``
        of the affine ``A(theta)`` (PDLF).
    param_box, rate_box : tuple of (float, float)
        PDLF only: the claimed box of theta and of its rates.
    decay : float
        The claimed decay rate (0: plain stability).
    zeta_min : float or None
        The claimed damping cone (d-stability).
    """

    matrices: tuple[np.ndarray, ...]
    param_box: tuple[tuple[float, float], ...] = ()
    rate_box: tuple[tuple[float, float], ...] = ()
    decay: float = 0.0
    zeta_min: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "matrices", tuple(_ro(m) for m in self.matrices))


def _ro(a: Any) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class LyapunovCertificate:
    """A Lyapunov certificate from an LMI solve, with the numbers needed to re-check it.

    Attributes
    ----------
    method : str
        One of :data:`METHODS` (see the module docstring for each method's LMIs).
    status : SolverStatus
        Solver outcome.
    matrices : tuple of numpy.ndarray
        ``"quadratic"`` / ``"d-stability"``: the vertex matrices ``A_i`` (already
        scaled); ``"pdlf-multiconvex"``: ``(A0, A1, ..., Ak)`` of the affine
        ``A(theta)``.
    P : tuple of numpy.ndarray
        ``(P,)``, ``(P0, P1, ..., Pk)`` or ``(X,)``; empty when the solve failed. They
        certify the stored (scaled) matrices.
    eps : float
        Margin of the strict inequalities (solved with ``eps``, verified with
        ``eps / 2``).
    decay : float
        Decay rate alpha (``A'P + PA + 2 alpha P < 0``); 0 for plain stability.
    scaling : numpy.ndarray, shape (n,)
        Diagonal ``T`` of the state scaling: stored matrices are ``T^-1 A_phys T``
        (all ones when unscaled); :meth:`physical_P` maps P back.
    param_box, rate_box : tuple of (float, float)
        PDLF only: the box of theta and of its rates (zero width for constants).
    zeta_min : float or None
        d-stability only: damping cone (``None`` for no cone).
    solver : str
    message : str
        Solver message (the exception text for ``ERROR``).
    solve_time : float
        Wall time of the solve (s).

    Examples
    --------
    >>> import numpy as np
    >>> cert = LyapunovCertificate(
    ...     method="quadratic", status=SolverStatus.OPTIMAL,
    ...     matrices=(np.diag([-1.0, -2.0]),), P=(np.eye(2),), eps=1e-6)
    >>> cert.certified, cert.verify().passed
    (True, True)
    """

    method: str
    status: SolverStatus
    matrices: tuple[np.ndarray, ...]
    P: tuple[np.ndarray, ...]
    eps: float
    decay: float = 0.0
    scaling: np.ndarray | None = None
    param_box: tuple[tuple[float, float], ...] = ()
    rate_box: tuple[tuple[float, float], ...] = ()
    zeta_min: float | None = None
    solver: str = "CLARABEL"
    message: str = ""
    solve_time: float = 0.0

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise CertificateError(f"`method` must be one of {METHODS}, got {self.method!r}")
        if not isinstance(self.status, SolverStatus):
            raise CertificateError(f"`status` must be a SolverStatus, got {self.status!r}")
        mats = tuple(_ro(m) for m in self.matrices)
        if not mats:
            raise CertificateError("`matrices` must hold at least one matrix")
        n = mats[0].shape[0] if mats[0].ndim == 2 else -1
        for i, m in enumerate(mats):
            if m.ndim != 2 or m.shape != (n, n) or not np.all(np.isfinite(m)):
                raise CertificateError(
                    f"`matrices[{i}]` must be a finite square matrix of shape ({n}, {n}), "
                    f"got shape {m.shape}"
                )
        ps = tuple(_ro(p) for p in self.P)
        for i, p in enumerate(ps):
            if p.shape != (n, n) or not np.all(np.isfinite(p)):
                raise CertificateError(
                    f"`P[{i}]` must be a finite ({n}, {n}) matrix, got shape {p.shape}"
                )
        expected = len(mats) if self.method == "pdlf-multiconvex" else 1
        if ps and len(ps) != expected:
            raise CertificateError(
                f"`P` must hold {expected} matrices for method {self.method!r}, got {len(ps)}"
            )
        if not (math.isfinite(self.eps) and self.eps > 0):
            raise CertificateError(f"`eps` must be a finite positive margin, got {self.eps!r}")
        if not math.isfinite(self.decay):
            raise CertificateError(f"`decay` must be finite, got {self.decay!r}")
        scaling = np.ones(n) if self.scaling is None else np.array(self.scaling, dtype=float)
        if scaling.shape != (n,) or not np.all(np.isfinite(scaling)) or np.any(scaling <= 0):
            raise CertificateError(f"`scaling` must hold {n} positive finite numbers")
        scaling.setflags(write=False)
        boxes = {}
        for name in ("param_box", "rate_box"):
            box = tuple((float(lo), float(hi)) for lo, hi in getattr(self, name))
            for lo, hi in box:
                if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                    raise CertificateError(f"`{name}` has an invalid interval ({lo}, {hi})")
            boxes[name] = box
        if self.method == "pdlf-multiconvex":
            k = len(mats) - 1
            if len(boxes["param_box"]) != k or len(boxes["rate_box"]) != k:
                raise CertificateError(
                    f"`param_box` and `rate_box` must have {k} intervals (one per A_i)"
                )
        if self.zeta_min is not None and not (0.0 <= self.zeta_min < 1.0):
            raise CertificateError(f"`zeta_min` must be in [0, 1), got {self.zeta_min!r}")
        object.__setattr__(self, "matrices", mats)
        object.__setattr__(self, "P", ps)
        object.__setattr__(self, "scaling", scaling)
        object.__setattr__(self, "param_box", boxes["param_box"])
        object.__setattr__(self, "rate_box", boxes["rate_box"])

    # ------------------------------------------------------------------ checks
    @property
    def n_states(self) -> int:
        """State dimension."""
        return int(self.matrices[0].shape[0])

    def vertex_matrices(self) -> tuple[np.ndarray, ...]:
        """Vertex matrices: stored ones, or ``A(theta)`` at each vertex of ``param_box``."""
        if self.method != "pdlf-multiconvex":
            return self.matrices
        out = []
        for v in box_vertices(self.param_box):
            m = np.array(self.matrices[0], dtype=float)
            for t, a in zip(v, self.matrices[1:], strict=True):
                m = m + t * a
            out.append(m)
        return tuple(out)

    def claim_checks(self, claim: LmiClaim | None) -> list[Check]:
        """``eps > 0``, then (with ``claim``) that the certificate covers the claim.

        Quadratic and d-stability: every claimed vertex, scaled by the certificate's
        ``scaling``, is one of the stored vertices (bit for bit); PDLF: the stored
        ``(A0, A1, ...)`` are the claimed ones scaled, the parameter and rate boxes
        contain the claimed boxes. The decay rate (and the damping cone) are at least
        the claimed ones.
        """
        checks = [positive("eps", self.eps)]
        if claim is None:
            return checks
        if not isinstance(claim, LmiClaim):
            raise CertificateError(f"`claim` must be an LmiClaim, got {type(claim).__name__}")
        t = self.scaling
        want = [(m / t[:, None]) * t[None, :] for m in claim.matrices]
        if self.method == "pdlf-multiconvex":
            same = len(want) == len(self.matrices) and all(
                np.array_equal(a, b) for a, b in zip(want, self.matrices, strict=True))
            checks.append(Check("stored A0, A1, ... are the claimed ones (scaled)",
                                0.0 if same else math.inf, 0.0, bool(same)))
            checks += covers_box("parameter box", self.param_box, claim.param_box)
            checks += covers_box("rate box", self.rate_box, claim.rate_box)
        else:
            missing = sum(not any(np.array_equal(w, m) for m in self.matrices) for w in want)
            checks.append(Check(f"every claimed vertex is a stored vertex ({missing} missing)",
                                0.0 if not missing and want else math.inf, 0.0,
                                bool(want) and not missing))
        checks.append(at_least("decay rate", self.decay, claim.decay))
        if claim.zeta_min is not None:
            z = math.nan if self.zeta_min is None else self.zeta_min
            checks.append(at_least("damping cone zeta_min", z, claim.zeta_min))
        return checks

    def verify(self, claim: LmiClaim | None = None, *,
               rigorous: bool = True) -> VerificationReport:
        """Re-check every LMI from the stored numbers; the report is falsy when it fails.

        With ``claim`` (what the certificate is used for: the matrices, boxes and rates
        of the container) the certificate must also cover it (:meth:`claim_checks`).

        No solver is called and nothing is re-derived: the stored matrices and P are
        the numbers checked (:mod:`robustyaw.analyses.lmi_checks` lists the LMIs,
        each with the margin ``eps / 2``). A floating-point pass (numpy
        eigenvalues) is the fast pre-check; with ``rigorous`` (the default) every
        LMI is then proven in outward-rounded ball arithmetic (python-flint ``arb``,
        LDL' with strictly positive pivot balls), so a pass does not depend on
        rounding. A certificate with no P (failed solve) fails. The solver status is
        not looked at (see :attr:`certified`).

        Parameters
        ----------
        rigorous : bool
            Prove the float pass in ball arithmetic (about 10-40 ms for a 5-state
            certificate with 52 LMIs); ``False`` stops at the float pre-check.

        Returns
        -------
        VerificationReport
            ``bool(report)`` is ``report.passed``; ``report.rigorous`` tells whether
            the checks are proofs.
        """
        if isinstance(claim, bool):
            raise CertificateError("pass `rigorous` by keyword: verify(rigorous=...)")
        pre = VerificationReport.from_checks(self.claim_checks(claim), rigorous=rigorous)
        if not pre:
            return VerificationReport.failure(
                f"the certificate does not cover the claim: {pre.reason}", rigorous=rigorous,
                checks=pre.checks)
        lmis = verify_certificate(self, rigorous=rigorous)
        if claim is None or not lmis:
            return lmis
        return VerificationReport(True, pre.checks + lmis.checks, "", lmis.rigorous)

    @property
    def certified(self) -> bool:
        """True only if the solve was ``OPTIMAL`` and :meth:`verify` proved every LMI (rigorous)."""
        if self.status is not SolverStatus.OPTIMAL:
            return False
        return self.verify(rigorous=True).passed

    def physical_P(self) -> tuple[np.ndarray, ...]:
        """P matrices for the unscaled state: ``T^-T P T^-1`` (``T X T`` for d-stability)."""
        tinv = 1.0 / self.scaling
        if self.method == "d-stability":
            return tuple(self.scaling[:, None] * p * self.scaling[None, :] for p in self.P)
        return tuple(tinv[:, None] * p * tinv[None, :] for p in self.P)

    # ---------------------------------------------------------------- output
    def summary(self) -> str:
        """Readable account: method, status, margins and the verification outcome."""
        lines = [
            f"LyapunovCertificate ({self.method}, n={self.n_states}, "
            f"{len(self.matrices)} matrices): {'CERTIFIED' if self.certified else 'not certified'}",
            f"  solver {self.solver}: {self.status.value} in {self.solve_time:.3g} s"
            + (f" ({self.message})" if self.message else ""),
            f"  eps = {self.eps:g}, decay = {self.decay:g}"
            + ("" if self.zeta_min is None else f", zeta_min = {self.zeta_min:g}"),
        ]
        if self.P:
            lines.append("  " + self.verify().summary().replace("\n", "\n  "))
        return "\n".join(lines)

    def plot(self, ax=None):
        """Plot :meth:`verify`'s margins (see :meth:`VerificationReport.plot`)."""
        ax = self.verify().plot(ax)
        ax.set_title(f"{self.method}: {'certified' if self.certified else 'not certified'}")
        return ax

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON data (lists of floats); inverse of :meth:`from_dict`."""
        return {
            "method": self.method,
            "status": self.status.value,
            "matrices": [m.tolist() for m in self.matrices],
            "P": [p.tolist() for p in self.P],
            "eps": self.eps,
            "decay": self.decay,
            "scaling": self.scaling.tolist(),
            "param_box": [list(b) for b in self.param_box],
            "rate_box": [list(b) for b in self.rate_box],
            "zeta_min": self.zeta_min,
            "solver": self.solver,
            "message": self.message,
            "solve_time": self.solve_time,
            "certified": self.certified,
        }

    def to_json(self) -> str:
        """JSON text of :meth:`to_dict`."""
        return json.dumps(self.to_dict())

    @classmethod
    def from_dict(cls, data: Any) -> LyapunovCertificate:
        """Rebuild from :meth:`to_dict` data, validating every field.

        Raises
        ------
        CertificateError
            Naming the field for a missing key, a wrong type or a wrong shape.
        """
        json_fields(data, ("method", "status", "matrices", "P", "eps"), "certificate",
                    CertificateError)
        try:
            status = SolverStatus(data["status"])
        except ValueError:
            allowed = [s.value for s in SolverStatus]
            raise CertificateError(
                f"`status` must be one of {allowed}, got {data['status']!r}"
            ) from None
        kwargs: dict[str, Any] = {
            "method": _str(data["method"], "method"),
            "status": status,
            "matrices": _matrices(data["matrices"], "matrices"),
            "P": _matrices(data["P"], "P"),
            "eps": _num(data["eps"], "eps"),
            "decay": _num(data.get("decay", 0.0), "decay"),
            "solver": _str(data.get("solver", "CLARABEL"), "solver"),
            "message": _str(data.get("message", ""), "message"),
            "solve_time": _num(data.get("solve_time", 0.0), "solve_time"),
        }
        if data.get("scaling") is not None:
            kwargs["scaling"] = _vector(data["scaling"], "scaling")
        for name in ("param_box", "rate_box"):
            raw = data.get(name, [])
            if not isinstance(raw, list):
                raise CertificateError(f"`{name}` must be a list of [lo, hi] pairs")
            box = []
            for j, pair in enumerate(raw):
                if not isinstance(pair, list) or len(pair) != 2:
                    raise CertificateError(f"`{name}[{j}]` must be a [lo, hi] pair")
                box.append((_num(pair[0], f"{name}[{j}][0]"), _num(pair[1], f"{name}[{j}][1]")))
            kwargs[name] = tuple(box)
        if data.get("zeta_min") is not None:
            kwargs["zeta_min"] = _num(data["zeta_min"], "zeta_min")
        return cls(**kwargs)

    @classmethod
    def from_json(cls, text: str) -> LyapunovCertificate:
        """Parse JSON text (plain data only; never pickle or eval) and validate it."""
        try:
            data = json.loads(text)
        except (TypeError, json.JSONDecodeError) as exc:
            raise CertificateError(f"certificate text is not valid JSON: {exc}") from None
        return cls.from_dict(data)


def _num(x: Any, name: str) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise CertificateError(f"`{name}` must be a number, got {type(x).__name__}")
    if not math.isfinite(x):
        raise CertificateError(f"`{name}` must be finite, got {x!r}")
    return float(x)


def _str(x: Any, name: str) -> str:
    if not isinstance(x, str):
        raise CertificateError(f"`{name}` must be a string, got {type(x).__name__}")
    return x


def _vector(x: Any, name: str) -> np.ndarray:
    if not isinstance(x, list):
        raise CertificateError(f"`{name}` must be a list of numbers")
    return np.array([_num(v, f"{name}[{i}]") for i, v in enumerate(x)])


def _matrices(x: Any, name: str) -> tuple[np.ndarray, ...]:
    if not isinstance(x, list):
        raise CertificateError(f"`{name}` must be a list of matrices")
    out = []
    for i, m in enumerate(x):
        if not isinstance(m, list) or not m or not all(isinstance(r, list) for r in m):
            raise CertificateError(f"`{name}[{i}]` must be a list of rows")
        width = len(m[0])
        if any(len(r) != width for r in m):
            raise CertificateError(f"`{name}[{i}]` has rows of different lengths")
        out.append(np.array([[_num(v, f"{name}[{i}]") for v in r] for r in m]))
    return tuple(out)
