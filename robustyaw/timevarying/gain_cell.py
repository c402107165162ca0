"""One LMI certificate for a whole cell of gains, the actuator box and the burn's a(t).

A cell is ``[Kp_lo, Kp_hi] x [Kd_lo, Kd_hi]`` times the scenario's actuator box, with
``a = a_psidelta(t)`` anywhere in the burn's range and ``|a'| <= rho``. In the
coordinates of :class:`~robustyaw.timevarying.cell_geometry.Coordinates` the closed-loop
matrix ``A(q, a)`` is multi-affine in the cell parameters q (gains and actuator) and
affine in a: the gains are polytopic parameters of the embedding, their products with
the actuator parameters are exact (no over-bounding). The default ``NATURAL``
coordinates, ``z = (psi, psi', delta, tau2 delta', e - Kp psi - Kd psi')`` with
``q = (Kp, Kd, 1/tau1, 1/tau2, zeta)``, cover the actuator box exactly; ``CASCADE`` and
``TRACKING`` bound ``(1/tau2^2, 2 zeta/tau2)`` by a box (kept to measure the step).

Lyapunov function (:class:`CellMethod`), in coordinates ``d_i in [-1, 1]`` of the q box
(``q_i = c_i + r_i d_i``)::

    V = z'P(d, a)z,   P(d, a) = Q0(a) + sum_{i in D} d_i Q_i(a),

D = the varying gains and actuator parameters (all constant during the burn, so
their rate is zero); every ``Q(a)`` is continuous and piecewise affine on the nodes
``a_0 < ... < a_N`` of the a range (the gains' ``Q_i`` constant in a). ``"quadratic"``
is one constant P (any rate of a).

The derivative ``F = A'P + PA + a' dP/da`` is quadratic in each coordinate of D and in
a, with curvature ``C_i = G_i'Q_i + Q_i G_i`` (``G_i = dA/dd_i``, multi-affine in the
other coordinates and affine in the piece's a, so checked at their vertices and both
nodes) and ``C_a = A_a'S + S A_a`` (``S`` the slope of the piece). Relaxed
multi-convexity (Gahinet, Apkarian and Chilali 1996, one slack per coordinate): with
``M_i >= 0`` and ``M_i + C_i >= 0``, ``F - sum_i (d_i - l_i)(u_i - d_i) M_i`` is convex in
every coordinate, so its maximum over the cell is at a vertex and
``F <= F(vertex) + sum_i (w_i^2/4) M_i``. The LMIs, on every piece, at every vertex of
q, both nodes and ``a' = +-rho``::

    F(vertex) + nu S + sum_i (w_i^2/4) M_i + (w_a^2/4) M_a < 0,

and ``P > 0`` at one point: with ``dV/dt < 0`` on the whole (connected) cell, ``P`` is
nonsingular everywhere, so its inertia is constant (Ostrowski-Schneider) and ``P > 0``
everywhere. ``M = 0`` gives the multi-convexity conditions of Gahinet et al.; ``V`` is
continuous in a (shared nodes), so the pieces join into one Lyapunov function.

References
----------
A. Ostrowski, H. Schneider, "Some theorems on the inertia of general matrices",
J. Math. Anal. Appl. 4, 72-84, 1962.
P. Gahinet, P. Apkarian, M. Chilali, "Affine parameter-dependent Lyapunov functions
and real parametric uncertainty", IEEE TAC 41(3), 436-442, 1996.
S. Boyd, L. El Ghaoui, E. Feron, V. Balakrishnan, *Linear Matrix Inequalities in
System and Control Theory*, SIAM, 1994, section 5.1.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from robustyaw.analyses.certificate import SolverStatus
from robustyaw.analyses.claims import interval_ok, positive
from robustyaw.analyses.lmi import balancing_scaling
from robustyaw.analyses.verification import Check, VerificationReport
from robustyaw.errors import CertificateError
from robustyaw.timevarying.cell_geometry import (
    N_STATES,
    CellGeometry,
    Coordinates,
    cell_matrix,
    q_box,
    unique,
)
from robustyaw.timevarying.claim import BurnClaim
from robustyaw.timevarying.sdp import SDP
from robustyaw.validation import finite_float, interval, json_fields

__all__ = ["CellMethod", "CellCertificate", "certify_cell", "transfer_certificate",
           "SOLVER_OPTIONS"]


class CellMethod(enum.Enum):
    """Lyapunov function of a cell certificate."""

    QUADRATIC = "quadratic"
    PIECEWISE = "piecewise"


def _sym(m):
    return 0.5 * (m + np.swapaxes(m, -1, -2))


def _lmax(m) -> float:
    return float(np.linalg.eigvalsh(_sym(np.asarray(m)))[..., -1].max())


def _lmin(m) -> float:
    return float(np.linalg.eigvalsh(_sym(np.asarray(m)))[..., 0].min())


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class CellCertificate:
    """Lyapunov certificate of one gain cell over an actuator box and the a range.

    Attributes
    ----------
    kp, kd : (float, float)
        The gain cell.
    box : ((float, float), (float, float), (float, float))
        (tau1, tau2, zeta) intervals.
    a_nodes : numpy.ndarray, shape (N + 1,)
        Increasing nodes spanning the range of a.
    a_rate : float
        ``rho`` in ``|a'| <= rho`` (1/s^3); not used by ``"quadratic"``.
    method : CellMethod
    coordinates : Coordinates
    depends : tuple of int
        Indices of the cell parameters (:attr:`Coordinates.parameters`) that P depends on
        (empty for ``"quadratic"``).
    Q0 : numpy.ndarray, shape (N + 1, 5, 5)
        ``Q0`` at the nodes (scaled coordinates).
    Q : numpy.ndarray, shape (N + 1, len(depends), 5, 5)
        ``Q_i`` at the nodes; the gains' ``Q_i`` are the same at every node.
    M : numpy.ndarray, shape (N, len(depends) + 1, 5, 5)
        Curvature slacks of each piece (coordinates of ``depends``, then a).
    scaling : numpy.ndarray, shape (5,)
    eps : float
        Margin (solved with eps, verified with eps/2).
    status : SolverStatus
    margin : float
    solve_time : float
    """

    kp: tuple[float, float]
    kd: tuple[float, float]
    box: tuple[tuple[float, float], ...]
    a_nodes: np.ndarray
    a_rate: float
    method: CellMethod
    coordinates: Coordinates
    depends: tuple[int, ...]
    Q0: np.ndarray
    Q: np.ndarray
    M: np.ndarray
    scaling: np.ndarray
    eps: float
    status: SolverStatus
    margin: float = math.nan
    solve_time: float = 0.0

    def __post_init__(self) -> None:
        for name in ("a_nodes", "Q0", "Q", "M", "scaling"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        n, k = self.a_nodes.shape[0], len(self.depends)
        if n < 2 or np.any(np.diff(self.a_nodes) <= 0):
            raise CertificateError("`a_nodes` must hold at least two increasing nodes")
        shapes = {"Q0": (n, 5, 5), "Q": (n, k, 5, 5), "M": (n - 1, k + 1, 5, 5)}
        for name, shape in shapes.items():
            if getattr(self, name).shape != shape:
                raise CertificateError(f"`{name}` must have shape {shape}, got "
                                       f"{getattr(self, name).shape}")
        for name in ("kp", "kd"):
            lo, hi = getattr(self, name)
            if lo > hi:      # NaN is left to verify(), which fails on it
                raise CertificateError(f"`{name}` must be an interval lo <= hi, got "
                                       f"{getattr(self, name)!r}")
        if not isinstance(self.method, CellMethod):
            raise CertificateError(f"`method` must be a CellMethod, got {self.method!r}")
        if not isinstance(self.coordinates, Coordinates):
            raise CertificateError(f"`coordinates` must be a Coordinates, got "
                                   f"{self.coordinates!r}")

    @property
    def certified(self) -> bool:
        """True when the stored numbers pass :meth:`verify`.

        The re-check is a proof by itself (numpy eigenvalues of every LMI, with the
        margin eps/2), so a solve reported ``inaccurate`` whose numbers pass is
        certified too; the solver status is kept for information.
        """
        return bool(self.verify())

    def P_at(self, node: int, signs: np.ndarray) -> np.ndarray:
        """``P(d, a_node)`` for vertices ``signs`` (n_v, 5), scaled coordinates."""
        d = signs[:, list(self.depends)] if self.depends else np.zeros((len(signs), 0))
        return _sym(self.Q0[node][None] + np.einsum("vk,kij->vij", d, self.Q[node]))

    def geometry(self) -> CellGeometry:
        """Vertex matrices rebuilt from the cell's own parameters."""
        return CellGeometry.build(self.kp, self.kd, self.box, self.a_nodes, self.scaling,
                                  self.coordinates)

    @property
    def claim(self) -> BurnClaim:
        """What this certificate proves: its gain cell, box, a range (the nodes' span)
        and rate (any rate for ``"quadratic"``, stated as its ``a_rate``)."""
        return BurnClaim(self.box, (float(self.a_nodes[0]), float(self.a_nodes[-1])),
                         self.a_rate, self.kp, self.kd)

    def claim_checks(self, claim: BurnClaim | None) -> list[Check]:
        """The certificate's own well-posedness, then (with ``claim``) its coverage of it.

        Own: ``eps > 0`` (the margin that makes every LMI strict), a finite
        ``a_rate >= 0``, finite ordered gain and box intervals. Claim: the cell, box
        and a range contain the claimed ones and ``a_rate`` is at least the claimed
        rate (not compared for ``"quadratic"``: one P holds at any rate).
        """
        checks = [positive("eps", self.eps)]
        rate = float(self.a_rate)
        checks.append(Check("a_rate is a finite number >= 0",
                            -rate if math.isfinite(rate) and rate >= 0 else math.inf, 0.0,
                            bool(math.isfinite(rate) and rate >= 0)))
        own = [("kp", self.kp), ("kd", self.kd)] + [(f"box[{i}]", b)
                                                   for i, b in enumerate(self.box)]
        bad = [name for name, iv in own if not interval_ok(iv)]
        bad += [] if len(self.box) == 3 and all(interval_ok(b) and b[0] > 0 for b in self.box) \
            else ["box (three positive intervals)"]
        checks.append(Check(f"finite ordered intervals{': ' + ', '.join(bad) if bad else ''}",
                            math.inf if bad else 0.0, 0.0, not bad))
        if claim is not None:
            if not isinstance(claim, BurnClaim):
                raise CertificateError(f"`claim` must be a BurnClaim, got "
                                       f"{type(claim).__name__}")
            checks += claim.checks(box=self.box, a_range=(self.a_nodes[0], self.a_nodes[-1]),
                                   a_rate=self.a_rate, kp=self.kp, kd=self.kd,
                                   any_rate=self.method is CellMethod.QUADRATIC)
        return checks

    def verify(self, claim: BurnClaim | None = None, *,
               rigorous: bool = False) -> VerificationReport:
        """Re-check every inequality with numpy from the cell's own numbers (margin eps/2).

        With ``claim`` (what the certificate is used for, e.g. a region's box, a range
        and rate for this cell) the certificate must also cover it
        (:meth:`claim_checks`); without, only its own statement is checked. With
        ``rigorous`` the same inequalities are then proven in ball arithmetic over
        the exact parameter box (:func:`robustyaw.timevarying.cell_balls.
        verify_cell_rigorous`).

        The vertex matrices are rebuilt from ``kp``, ``kd``, ``box`` and the nodes (not
        stored), so a certificate whose cell was enlarged fails. The curvature bound
        stays sound when the slack conditions hold only approximately: their
        violations are added to the derivative bound.
        """
        pre = VerificationReport.from_checks(self.claim_checks(claim), rigorous=rigorous)
        if not pre:
            return VerificationReport.failure(f"the certificate does not cover the claim: "
                                              f"{pre.reason}", rigorous=rigorous,
                                              checks=pre.checks)
        if rigorous:
            from robustyaw.timevarying.cell_balls import verify_cell_rigorous

            lmis = verify_cell_rigorous(self)
        else:
            lmis = self._verify_float()
        return VerificationReport.combine([("claim", pre), ("LMIs", lmis)])

    def _verify_float(self) -> VerificationReport:
        """The numpy re-check of every LMI (margin eps/2); see :meth:`verify`."""
        arrays = (self.Q0, self.Q, self.M, self.scaling)
        if not all(np.all(np.isfinite(a)) for a in arrays) or np.any(self.scaling <= 0):
            return VerificationReport.failure("the certificate holds non-finite numbers")
        geo = self.geometry()
        quad = self.method is CellMethod.QUADRATIC
        if not quad and not set(geo.depends(False)) <= set(self.depends) <= set(geo.depends()):
            return VerificationReport.failure(
                "P must depend on every varying actuator coordinate")
        tol = -0.5 * self.eps
        a = self.a_nodes
        checks = []
        gains = [k for k, i in enumerate(self.depends) if i in (0, 1)]
        if quad:
            same = max(float(np.abs(self.Q0 - self.Q0[0]).max()),
                       float(np.abs(self.Q).max(initial=0.0)))
            checks.append(Check.at_most("quadratic: one constant P", same, 0.0))
        elif gains:
            same = float(np.abs(self.Q[:, gains] - self.Q[:1, gains]).max())
            checks.append(Check.at_most("gain terms of P constant in a", same, 0.0))
        # P > 0 at the cell centre and a_0; with dV/dt < 0 on the whole connected cell,
        # P(q, a) is nonsingular everywhere, so positive everywhere (inertia theorem)
        checks.append(Check.at_most(f"P > 0 at the cell centre, a={a[0]:.4g}", -_lmin(self.Q0[0]),
                               tol))
        AaT = np.swapaxes(geo.Aa, 1, 2)
        for j in range(len(a) - 1):
            w = a[j + 1] - a[j]
            dP = self.P_at(j + 1, geo.signs) - self.P_at(j, geo.signs)
            extra, slack = 0.0, np.zeros((5, 5))
            if not quad:
                for k, i in enumerate(self.depends):
                    Mi = _sym(self.M[j, k])
                    G = geo.grads[i]
                    curv = min(_lmin(Mi + _sym(np.swapaxes(G[node], 1, 2) @ self.Q[node, k]
                                               + self.Q[node, k] @ G[node]))
                               for node in (j, j + 1))
                    extra += max(0.0, -curv) + max(0.0, -_lmin(Mi))
                    slack = slack + Mi
                Ma = _sym(self.M[j, -1])
                curv = _lmin(w * Ma[None] + _sym(AaT @ dP + dP @ geo.Aa)) / w
                extra += (w**2 / 4.0) * (max(0.0, -curv) + max(0.0, -_lmin(Ma)))
                slack = slack + (w**2 / 4.0) * Ma
            rates = (0.0,) if quad else (-self.a_rate, self.a_rate)
            for node in (j, j + 1):
                A = geo.A[node]
                P = self.P_at(node, geo.signs)
                F = np.swapaxes(A, 1, 2) @ P + P @ A + slack
                worst = max(_lmax(F + (nu / w) * dP) for nu in rates) + extra
                checks.append(Check.at_most(f"piece {j}, a={a[node]:.4g}: dV/dt < 0", worst, tol))
        return VerificationReport.from_checks(tuple(checks))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (every number :meth:`verify` needs)."""
        return {
            "kp": list(self.kp), "kd": list(self.kd), "box": [list(b) for b in self.box],
            "a_nodes": self.a_nodes.tolist(), "a_rate": self.a_rate,
            "method": self.method.value, "coordinates": self.coordinates.value,
            "depends": [self.coordinates.parameters[i] for i in self.depends],
            "Q0": self.Q0.tolist(), "Q": self.Q.tolist(), "M": self.M.tolist(),
            "scaling": self.scaling.tolist(), "eps": self.eps, "status": self.status.value,
            "margin": None if math.isnan(self.margin) else self.margin,
            "solve_time": self.solve_time,
        }

    @classmethod
    def from_dict(cls, data: Any) -> CellCertificate:
        """Rebuild from :meth:`to_dict` data (plain JSON; nothing is executed).

        Raises
        ------
        CertificateError
            Naming the field that is missing or malformed.
        """
        json_fields(data, ("kp", "kd", "box", "a_nodes", "a_rate", "method", "coordinates",
                           "depends", "Q0", "Q", "M", "scaling", "eps", "status"),
                    "cell certificate", CertificateError)
        try:
            coords = Coordinates(data["coordinates"])
            method = CellMethod(data["method"])
            status = SolverStatus(data["status"])
            depends = tuple(coords.parameters.index(name) for name in data["depends"])
            arrays = {k: np.array(data[k], dtype=float) for k in ("a_nodes", "Q0", "Q", "M",
                                                                   "scaling")}
            if arrays["Q"].size == 0:       # no P_i (quadratic): JSON keeps no inner shape
                arrays["Q"] = np.zeros((arrays["a_nodes"].shape[0], len(depends), 5, 5))
        except (ValueError, TypeError) as exc:
            raise CertificateError(f"cell certificate is malformed: {exc}") from None
        margin = data.get("margin")
        return cls(interval(data["kp"], "kp", CertificateError),
                   interval(data["kd"], "kd", CertificateError),
                   tuple(interval(b, f"box[{i}]", CertificateError, positive=True)
                         for i, b in enumerate(data["box"])),
                   arrays["a_nodes"], finite_float(data["a_rate"], "a_rate", CertificateError),
                   method, coords, depends, arrays["Q0"], arrays["Q"], arrays["M"],
                   arrays["scaling"], finite_float(data["eps"], "eps", CertificateError),
                   status, math.nan if margin is None else float(margin),
                   float(data.get("solve_time", 0.0)))


def _assemble(geo: CellGeometry, nodes: np.ndarray, a_rate: float, depends: tuple[int, ...],
              quadratic: bool, eps: float):
    """The cell's SDP (maximise the margin m) and its matrix variables."""
    n, eye = N_STATES, np.eye(N_STATES)
    pieces = len(nodes) - 1
    prog = SDP()
    m = prog.scalar()
    prog.minimise(m, -1.0)
    n_q = 1 if quadratic else len(nodes)
    Q0 = [prog.matrix(n) for _ in range(n_q)]
    shared = {i: prog.matrix(n) for i in depends if i in (0, 1)}
    Q = [[shared.get(i) or prog.matrix(n) for i in depends] for _ in range(n_q)]
    trace: dict[int, float] = {}
    for X in Q0:
        for k, v in prog.trace_coefs(X).items():
            trace[k] = trace.get(k, 0.0) + v
    prog.equal(trace, float(n * n_q))

    def P(node, s_dep):
        """``P(d, a_node)`` as (variable, coefficient) pairs."""
        j = 0 if quadratic else node
        return [(Q0[j], 1.0)] + [(Y, sk) for Y, sk in zip(Q[j], s_dep, strict=True) if sk]

    def lin(parts, coef=1.0):      # coef * P
        return [(Y, 0.5 * coef * c, eye, eye) for Y, c in parts]

    def lyap(parts, B):            # B'P + PB
        return [(Y, c, eye, B) for Y, c in parts]

    def diff(j, sd):               # P(j + 1) - P(j)
        return P(j + 1, sd) + [(Y, -c) for Y, c in P(j, sd)]

    # one positivity LMI: dV/dt < 0 on the whole (connected) cell makes P(q, a)
    # nonsingular everywhere, so its inertia is constant (Ostrowski-Schneider)
    prog.lmi(lin([(Q0[0], 1.0)]), -eps * eye)
    Ms: list[list] = []
    for j in range(pieces):
        w = nodes[j + 1] - nodes[j]
        slack = []
        Ms.append([None] * (len(depends) + 1))
        if not quadratic:
            total = prog.matrix(n)   # sum_i M_i + (w^2/4) M_a
            parts = [(total, -0.5, eye, eye)]
            for k, i in enumerate(depends):
                Mk = Ms[j][k] = prog.matrix(n)
                prog.lmi([(Mk, 0.5, eye, eye)])
                for node in (j, j + 1):
                    for G in unique(geo.grads[i][node]):
                        prog.lmi([(Mk, 0.5, eye, eye), (Q[node][k], 1.0, eye, G)])
                parts.append((Mk, 0.5, eye, eye))
            Ma = Ms[j][-1] = prog.matrix(n)
            prog.lmi([(Ma, 0.5, eye, eye)])
            seen: set = set()
            for v, s in enumerate(geo.signs):
                key = (tuple(s[i] for i in depends if i not in (0, 1)), geo.Aa[v].tobytes())
                if key in seen:
                    continue
                seen.add(key)
                sd = tuple(s[i] for i in depends)
                prog.lmi([(Ma, 0.5 * w, eye, eye)] + lyap(diff(j, sd), geo.Aa[v]))
            parts.append((Ma, 0.5 * w**2 / 4.0, eye, eye))
            prog.lmi(parts, N=n, zero=True)
            slack = [(total, 0.5, eye, eye)]
        for node in (j, j + 1):
            for v, s in enumerate(geo.signs):
                sd = tuple(s[i] for i in depends)
                base = lyap(P(node, sd), geo.A[node][v]) + slack + [(m, eye)]
                if quadratic:
                    prog.lmi(base, sign=-1.0, N=n)
                    continue
                for sgn in (-1.0, 1.0):
                    prog.lmi(base + lin(diff(j, sd), sgn * a_rate / w), sign=-1.0, N=n)
    return prog, m, Q0, Q, Ms


SOLVER_OPTIONS = {"tol_gap_abs": 1e-6, "tol_gap_rel": 1e-6, "tol_feas": 1e-7,
                  "presolve_enable": False, "chordal_decomposition_enable": False}


def certify_cell(
    kp: tuple[float, float],
    kd: tuple[float, float],
    box: tuple[tuple[float, float], ...],
    a_range: tuple[float, float],
    a_rate: float,
    *,
    n_pieces: int = 1,
    gain_dependent: bool = True,
    coordinates: Coordinates = Coordinates.NATURAL,
    eps: float = 1e-6,
) -> CellCertificate:
    """Search one Lyapunov function for the whole gain cell, actuator box and a range.

    Parameters
    ----------
    kp, kd : (float, float)
        Gain cell.
    box : (tau1, tau2, zeta) intervals
    a_range : (float, float)
        Range of a_psidelta over the burn (1/s^2).
    a_rate : float
        Bound on ``|a'|`` (1/s^3), used by the piecewise function only.
    n_pieces : int
        0 for the quadratic test (one P, any rate of a); N >= 1 for ``P(d, a)`` affine
        in the cell coordinates and piecewise affine in a on N equal pieces.
    gain_dependent : bool
        Let P depend affinely on the gains too (they are constant during the burn).
    coordinates : Coordinates
        State coordinates of the LMIs.
    eps : float
        Margin of the strict inequalities.

    Returns
    -------
    CellCertificate
        Check :attr:`CellCertificate.certified` (a numpy re-check of every LMI).

    Examples
    --------
    >>> c = certify_cell((1.9, 2.1), (0.95, 1.05), ((0.001, 0.01), (0.01, 0.03),
    ...                  (0.1, 0.4)), (-2.791, -1.003), 23.63)
    >>> c.method.value, c.certified
    ('piecewise', True)
    """
    kp = interval(kp, "kp", CertificateError)
    kd = interval(kd, "kd", CertificateError)
    box = tuple(interval(b, f"box[{i}]", CertificateError, positive=True)
                for i, b in enumerate(box))
    if len(box) != 3:
        raise CertificateError(f"`box` must hold (tau1, tau2, zeta) intervals, got {len(box)}")
    a_range = interval(a_range, "a_range", CertificateError, allow_degenerate=False)
    a_rate = finite_float(a_rate, "a_rate", CertificateError)
    if a_rate < 0 or isinstance(n_pieces, bool) or int(n_pieces) != n_pieces or n_pieces < 0:
        raise CertificateError(f"`a_rate` must be >= 0 and `n_pieces` an integer >= 0, got "
                               f"{a_rate!r}, {n_pieces!r}")
    if not isinstance(coordinates, Coordinates):
        raise CertificateError(f"`coordinates` must be one of {[c.value for c in Coordinates]}"
                               f", got {coordinates!r}")
    quad = n_pieces == 0
    pieces = max(1, int(n_pieces))
    nodes = np.linspace(a_range[0], a_range[1], pieces + 1)
    centre = [0.5 * (lo + hi) for lo, hi in q_box(kp, kd, box, coordinates)]
    t = balancing_scaling(cell_matrix(centre, 0.5 * sum(a_range), coordinates))
    geo = CellGeometry.build(kp, kd, box, nodes, t, coordinates)
    depends = () if quad else geo.depends(gain_dependent)
    prog, m, Q0, Q, Ms = _assemble(geo, nodes, a_rate, depends, quad, eps)
    t0 = time.perf_counter()
    status, x = prog.solve(SOLVER_OPTIONS)
    elapsed = time.perf_counter() - t0
    margin = SDP.value(x, m) if x is not None else math.nan
    if status is SolverStatus.OPTIMAL and not margin >= eps:
        status = SolverStatus.INFEASIBLE
    k = len(depends)
    q0 = np.full((pieces + 1, 5, 5), np.nan)
    qd = np.full((pieces + 1, k, 5, 5), np.nan)
    mv = np.zeros((pieces, k + 1, 5, 5))
    if x is not None:
        q0 = np.array([SDP.value(x, X) for X in Q0])
        qd = np.array([[SDP.value(x, Y) for Y in row] for row in Q]).reshape(len(Q0), k, 5, 5)
        if quad:
            q0 = np.repeat(q0, pieces + 1, axis=0)
            qd = np.zeros((pieces + 1, 0, 5, 5))
        for j, row in enumerate(Ms):
            for r, X in enumerate(row):
                if X is not None:
                    mv[j, r] = SDP.value(x, X)
    method = CellMethod.QUADRATIC if quad else CellMethod.PIECEWISE
    return CellCertificate(kp, kd, box, nodes, a_rate, method, coordinates, depends, q0, qd,
                           mv, t, eps, status, margin, elapsed)


def transfer_certificate(cert: CellCertificate, kp: tuple[float, float],
                         kd: tuple[float, float]) -> CellCertificate:
    """The Lyapunov function of ``cert`` written as a certificate of another gain cell.

    ``P(q, a)`` is affine in the physical cell parameters q; re-expressed in the
    normalised coordinates of the new cell (``Q0`` moved to its centre, the ``Q_i``
    and the curvature slacks ``M_i`` rescaled to its widths, the scaling, nodes and
    a-slacks kept) it is the same function. Nothing is assumed to hold on the new
    cell: check :attr:`CellCertificate.certified` (the new cell's vertex matrices are
    rebuilt by :meth:`CellCertificate.verify`).

    Examples
    --------
    >>> box = ((0.001, 0.01), (0.01, 0.03), (0.1, 0.4))
    >>> c = certify_cell((2.0, 3.0), (1.0, 1.5), box, (-2.791, -1.003), 23.63)
    >>> half = transfer_certificate(c, (2.0, 2.5), (1.0, 1.25))
    >>> half.kp, half.certified, transfer_certificate(c, (12.0, 13.0), (0.2, 0.3)).certified
    ((2.0, 2.5), True, False)
    """
    if not isinstance(cert, CellCertificate):
        raise CertificateError(f"`cert` must be a CellCertificate, got {type(cert).__name__}")
    kp = interval(kp, "kp", CertificateError)
    kd = interval(kd, "kd", CertificateError)
    old = np.array(q_box(cert.kp, cert.kd, cert.box, cert.coordinates))
    new = np.array(q_box(kp, kd, cert.box, cert.coordinates))
    dep = list(cert.depends)
    r_old = 0.5 * (old[dep, 1] - old[dep, 0])
    if np.any(r_old <= 0):
        raise CertificateError("`cert` has a degenerate coordinate it depends on")
    shift = (new[dep].mean(axis=1) - old[dep].mean(axis=1)) / r_old
    ratio = 0.5 * (new[dep, 1] - new[dep, 0]) / r_old
    M = np.array(cert.M)
    M[:, :len(dep)] *= (ratio**2)[None, :, None, None]
    return dataclasses.replace(
        cert, kp=kp, kd=kd, Q0=cert.Q0 + np.einsum("k,nkij->nij", shift, cert.Q),
        Q=cert.Q * ratio[None, :, None, None], M=M, margin=math.nan, solve_time=0.0)
