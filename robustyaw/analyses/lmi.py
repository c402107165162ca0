"""Generic LMI stability analyses on vertex matrices (cvxpy + Clarabel).

Nothing here knows about rockets: every function takes plain square matrices and
returns a :class:`~robustyaw.analyses.certificate.LyapunovCertificate` that can be
re-checked without a solver (:meth:`~LyapunovCertificate.verify`).

* :func:`quadratic_stability` - one P for all vertices (quadratic stability; it also
  covers arbitrarily fast time variation inside the polytope).
* :func:`max_decay_rate` - bisection on the decay rate alpha of that test.
* :func:`pdlf_stability` - affine parameter-dependent Lyapunov function with the
  multi-convexity conditions of Gahinet, Apkarian and Chilali (1996), for constant
  or rate-bounded parameters.
* :func:`pole_region` - quadratic D-stability (decay and damping cone) in the dual
  form of Chilali and Gahinet (1996).
* :func:`balancing_scaling` - a diagonal state scaling that makes the LMIs
  numerically tractable (entries from 1 to 1e4 otherwise defeat the solver).

Strict inequalities are written with an explicit margin: ``P >> eps I`` and
``... << -eps I``; ``eps`` is stored in the certificate. Numerically, each test is
solved as "maximise the margin m of ``... << -m I`` over P normalised to
``trace P = n``" (bounded and strictly feasible, which Clarabel handles reliably);
the eps-LMIs are feasible exactly when the optimal m >= eps.

References
----------
S. Boyd, L. El Ghaoui, E. Feron, V. Balakrishnan, *Linear Matrix Inequalities in
System and Control Theory*, SIAM, 1994, sections 5.1 and 5.3.
P. Gahinet, P. Apkarian, M. Chilali, "Affine parameter-dependent Lyapunov functions
and real parametric uncertainty", IEEE TAC 41(3), 436-442, 1996, Theorem 3.1.
M. Chilali, P. Gahinet, "H-infinity design with pole placement constraints: an LMI
approach", IEEE TAC 41(3), 358-367, 1996.
"""

from __future__ import annotations

import functools
import itertools
import math
import time
import warnings
from collections.abc import Sequence
from typing import Literal

import cvxpy as cp
import numpy as np
import scipy.linalg

from robustyaw.analyses.certificate import LyapunovCertificate, SolverStatus
from robustyaw.errors import CertificateError
from robustyaw.validation import interval

__all__ = [
    "quadratic_stability",
    "max_decay_rate",
    "pdlf_stability",
    "pole_region",
    "balancing_scaling",
    "scale_matrices",
]

SolverName = Literal["CLARABEL", "SCS"]
_SOLVERS = ("CLARABEL", "SCS")


def _matrix_list(vertices, name: str) -> tuple[np.ndarray, ...]:
    try:
        mats = [np.array(v, dtype=float) for v in vertices]
    except (TypeError, ValueError):
        raise CertificateError(f"`{name}` must be a sequence of real square matrices") from None
    if not mats:
        raise CertificateError(f"`{name}` must hold at least one matrix")
    n = mats[0].shape[0] if mats[0].ndim == 2 else 0
    for i, m in enumerate(mats):
        if m.ndim != 2 or m.shape != (n, n) or n == 0:
            raise CertificateError(
                f"`{name}[{i}]` must be square and match `{name}[0]`, got shape {m.shape}"
            )
        if not np.all(np.isfinite(m)):
            raise CertificateError(f"`{name}[{i}]` contains NaN or inf")
    return tuple(mats)


def _check_common(eps: float, solver: str) -> None:
    if not (math.isfinite(eps) and eps > 0):
        raise CertificateError(f"`eps` must be a positive finite margin, got {eps!r}")
    if solver not in _SOLVERS:
        raise CertificateError(f"`solver` must be one of {_SOLVERS}, got {solver!r}")


def _sym(expr):
    return 0.5 * (expr + expr.T)


def _solve(problem, margin, eps: float, solver: str) -> tuple[SolverStatus, str, float]:
    """Maximise ``margin`` subject to ``constraints``; map the outcome onto SolverStatus.

    The LMIs are posed as ``... << -margin I`` with a normalised P (``trace P = n``),
    a bounded, strictly feasible problem that interior-point solvers handle far
    better than the bare feasibility problem. The eps-LMIs are feasible exactly when
    the optimal margin is >= eps, so an optimal margin below eps is reported as
    ``INFEASIBLE`` (the stored P then shows by how much it fails).
    """
    t0 = time.perf_counter()
    note = ""
    try:
        with warnings.catch_warnings():
            # an inaccurate solution is reported through SolverStatus.INACCURATE
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver=solver)
            if problem.status == "optimal_inaccurate" and solver == "CLARABEL":
                # one retry with stronger static regularisation (Clarabel's default
                # 1e-8 stalls on the badly conditioned yaw-loop LMIs)
                problem.solve(solver=solver, static_regularization_constant=1e-7)
                note = " (retried, static_regularization_constant=1e-7)"
    except (cp.error.SolverError, ArithmeticError, ValueError) as exc:
        return SolverStatus.ERROR, f"{type(exc).__name__}: {exc}", time.perf_counter() - t0
    elapsed = time.perf_counter() - t0
    status = SolverStatus.from_cvxpy(problem.status)
    if status in (SolverStatus.OPTIMAL, SolverStatus.INACCURATE) and margin.value is not None:
        m = float(margin.value)
        msg = f"{problem.status}{note}, margin {m:.3g}"
        if m < eps:
            return SolverStatus.INFEASIBLE, msg + f" < eps = {eps:g}", elapsed
        return status, msg, elapsed
    return status, str(problem.status) + note, elapsed


def _value(var, status: SolverStatus) -> tuple[np.ndarray, ...]:
    if status is not SolverStatus.ERROR and var.value is not None:
        return (np.array(var.value, dtype=float),)
    return ()


def balancing_scaling(A) -> np.ndarray:
    """Diagonal state scaling ``T`` (vector) balancing ``A``: ``T^-1 A T`` is balanced.

    Uses :func:`scipy.linalg.matrix_balance` without permutation (powers of two, so
    the similarity is exact in floating point).

    Examples
    --------
    >>> A = np.array([[0.0, 1.0], [-1e4, -1e2]])
    >>> t = balancing_scaling(A)
    >>> B = scale_matrices([A], t)[0]
    >>> float(np.abs(B).max()) < 1e3
    True
    """
    (A,) = _matrix_list([A], "A")
    _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    return np.asarray(scale, dtype=float)


def scale_matrices(matrices, scaling) -> tuple[np.ndarray, ...]:
    """Apply the similarity ``T^-1 A T`` with ``T = diag(scaling)`` to every matrix."""
    t = np.asarray(scaling, dtype=float)
    return tuple((m / t[:, None]) * t[None, :] for m in matrices)


class _Template:
    """A parameterised (DPP) LMI problem, compiled once and reused for one shape.

    cvxpy spends most of the time of these small problems compiling them; with the
    data as Parameters the compilation is cached and only the numbers change. The
    same builders, given the numbers instead (``data``), build the plain problem,
    used as a fallback when the parameterised one is solved inaccurately (its dense
    parameter pattern conditions Clarabel slightly differently). The cached
    templates are shared state: not thread-safe.
    """

    def __init__(self, problem, margin, params, variables):
        self.problem, self.margin = problem, margin
        self.params, self.variables = params, variables


def _p(data, key, shape=()):
    """The number ``data[key]`` (plain-problem mode) or a new Parameter (template mode)."""
    if data is None:
        return cp.Parameter(shape, nonneg=True) if key == "eps" else cp.Parameter(shape)
    return data[key]


def _fill(params, data) -> None:
    if isinstance(params, cp.Parameter):
        params.value = data
        return
    if isinstance(params, dict):
        for key, par in params.items():
            _fill(par, data[key])
        return
    for par, value in zip(params, data, strict=True):
        _fill(par, value)


def _run(template, build, shape, data, eps: float, solver: str):
    """Solve with the cached template; on INACCURATE, once more as a plain problem."""
    tpl = template(*shape)
    _fill(tpl.params, data)
    status, msg, elapsed = _solve(tpl.problem, tpl.margin, eps, solver)
    if status is SolverStatus.INACCURATE:
        plain = build(*shape, data=data)
        status2, msg2, elapsed2 = _solve(plain.problem, plain.margin, eps, solver)
        if status2 is not SolverStatus.ERROR:
            return status2, msg2 + " (plain re-solve)", elapsed + elapsed2, plain
    return status, msg, elapsed, tpl


def _quadratic_build(n: int, k: int, data=None) -> _Template:
    eye = np.eye(n)
    A = [cp.Parameter((n, n)) for _ in range(k)] if data is None else data["A"]
    decay, eps = _p(data, "decay"), _p(data, "eps")
    P = cp.Variable((n, n), symmetric=True)
    m = cp.Variable()
    cons = [P - eps * eye >> 0, cp.trace(P) == n]
    cons += [_sym(Ai.T @ P + P @ Ai + 2 * decay * P) + m * eye << 0 for Ai in A]
    return _Template(cp.Problem(cp.Maximize(m), cons), m,
                     {"A": A, "decay": decay, "eps": eps}, {"P": P})


def _pole_build(n: int, k: int, sector: bool, data=None) -> _Template:
    eye = np.eye(n)

    def mats(key):
        return [cp.Parameter((n, n)) for _ in range(k)] if data is None else data[key]

    A, sA, cA = mats("A"), mats("sA"), mats("cA")
    decay, eps = _p(data, "decay"), _p(data, "eps")
    X = cp.Variable((n, n), symmetric=True)
    m = cp.Variable()
    cons = [X - eps * eye >> 0, cp.trace(X) == n]
    for i in range(k):
        cons.append(_sym(A[i] @ X + X @ A[i].T + 2 * decay * X) + m * eye << 0)
        if sector:
            h = sA[i] @ X + X @ sA[i].T
            g = cA[i] @ X - X @ cA[i].T
            cons.append(_sym(cp.bmat([[h, g], [-g, h]])) + m * np.eye(2 * n) << 0)
    return _Template(cp.Problem(cp.Maximize(m), cons), m,
                     {"A": A, "sA": sA, "cA": cA, "decay": decay, "eps": eps}, {"X": X})


def _pdlf_build(n: int, nv: int, active: tuple[int, ...], n_rates: int, data=None) -> _Template:
    """Normalised PDLF: vertices d in {-1, 1}^nv; Q_j for the varying positions in
    ``active``; ``n_rates`` rate vertices (scalar rate values per active Q)."""
    eye = np.eye(n)
    if data is None:
        Ad = [cp.Parameter((n, n)) for _ in range(2**nv)]
        T = [cp.Parameter((n, n)) for _ in active]
        nu = [[cp.Parameter() for _ in active] for _ in range(n_rates)]
    else:
        Ad, T, nu = data["Ad"], data["T"], data["nu"]
    decay, eps = _p(data, "decay"), _p(data, "eps")
    Q0 = cp.Variable((n, n), symmetric=True)
    Q = [cp.Variable((n, n), symmetric=True) for _ in active]
    m = cp.Variable()
    cons = [cp.trace(Q0) == n]
    for v, d in enumerate(itertools.product((-1.0, 1.0), repeat=nv)):
        Pd = Q0 + sum((d[j] * Qj for j, Qj in zip(active, Q, strict=True)), 0 * eye)
        cons.append(Pd - eps * eye >> 0)
        base = Ad[v].T @ Pd + Pd @ Ad[v] + 2 * decay * Pd
        for r in range(n_rates):
            rate = sum((nu[r][j] * Qj for j, Qj in enumerate(Q)), 0 * eye)
            cons.append(_sym(base + rate) + m * eye << 0)
    for Tj, Qj in zip(T, Q, strict=True):
        cons.append(_sym(Tj.T @ Qj + Qj @ Tj) >> 0)
    return _Template(cp.Problem(cp.Maximize(m), cons), m,
                     {"Ad": Ad, "T": T, "nu": nu, "decay": decay, "eps": eps},
                     {"Q0": Q0, "Q": Q})


_quadratic_template = functools.lru_cache(maxsize=32)(_quadratic_build)
_pole_template = functools.lru_cache(maxsize=32)(_pole_build)
_pdlf_template = functools.lru_cache(maxsize=32)(_pdlf_build)


def quadratic_stability(
    vertices: Sequence[np.ndarray],
    decay: float = 0.0,
    eps: float = 1e-6,
    solver: SolverName = "CLARABEL",
    scaling: np.ndarray | None = None,
) -> LyapunovCertificate:
    """Quadratic stability of ``conv{A_i}``: one P for every vertex.

    Finds ``P = P' >> eps I`` (normalised to ``trace P = n``) with
    ``A_i' P + P A_i + 2 decay P << -eps I`` for all i. Feasibility proves that
    ``V = x'Px`` decays at rate at least ``2 decay`` for every ``x' = A(t) x`` with
    ``A(t)`` anywhere in the polytope, however fast it varies (Boyd et al. 1994,
    section 5.1). Infeasibility proves nothing about stability: the polytope may
    still be robustly stable (see :func:`pdlf_stability`).

    Parameters
    ----------
    vertices : sequence of (n, n) array_like
        Vertex matrices (already scaled, if a scaling is used).
    decay : float
        Decay rate alpha >= 0 (or negative to allow growth).
    eps : float
        Margin of the strict inequalities, stored in the certificate.
    solver : {"CLARABEL", "SCS"}
    scaling : array_like, optional
        Diagonal of the state scaling already applied to ``vertices`` (recorded
        in the certificate only).

    Returns
    -------
    LyapunovCertificate
        ``method == "quadratic"``.

    Examples
    --------
    >>> cert = quadratic_stability([np.array([[-1.0, 1.0], [0.0, -1.0]]),
    ...                             np.array([[-1.0, 0.0], [1.0, -1.0]])])
    >>> cert.certified
    True
    """
    mats = _matrix_list(vertices, "vertices")
    _check_common(eps, solver)
    decay = float(decay)
    n = mats[0].shape[0]
    data = {"A": list(mats), "decay": decay, "eps": eps}
    status, msg, elapsed, tpl = _run(_quadratic_template, _quadratic_build, (n, len(mats)),
                                     data, eps, solver)
    P = tpl.variables["P"]
    return LyapunovCertificate(
        method="quadratic", status=status, matrices=mats, P=_value(P, status), eps=eps,
        decay=decay, scaling=scaling, solver=solver, message=msg, solve_time=elapsed,
    )


def max_decay_rate(
    vertices: Sequence[np.ndarray],
    tol: float = 1e-3,
    eps: float = 1e-6,
    solver: SolverName = "CLARABEL",
    scaling: np.ndarray | None = None,
    max_iter: int = 60,
) -> LyapunovCertificate:
    """Largest decay rate alpha certified by :func:`quadratic_stability`, by bisection.

    The search interval is ``[0, min_i (-max Re eig A_i)]``: no common P can give a
    rate above the slowest vertex's own decay. Bisection stops when the interval is
    narrower than ``tol`` (absolute, in 1/s).

    Returns
    -------
    LyapunovCertificate
        The certificate at the best certified alpha (its ``decay`` field); when even
        ``alpha = 0`` is not certified, the failed certificate at 0 (``certified``
        is then False).

    Examples
    --------
    >>> cert = max_decay_rate([np.diag([-1.0, -3.0])], tol=1e-4)
    >>> abs(cert.decay - 1.0) < 1e-3, cert.certified
    (True, True)
    """
    mats = _matrix_list(vertices, "vertices")
    if not (math.isfinite(tol) and tol > 0):
        raise CertificateError(f"`tol` must be a positive number, got {tol!r}")
    best = quadratic_stability(mats, 0.0, eps, solver, scaling)
    if not best.certified:
        return best
    lo, hi = 0.0, min(-float(np.max(np.linalg.eigvals(A).real)) for A in mats)
    for _ in range(max_iter):
        if hi - lo <= tol:
            break
        mid = 0.5 * (lo + hi)
        cert = quadratic_stability(mats, mid, eps, solver, scaling)
        if cert.certified:
            lo, best = mid, cert
        else:
            hi = mid
    return best


def _box(box, name: str) -> tuple[tuple[float, float], ...]:
    if isinstance(box, (str, bytes)) or not isinstance(box, Sequence):
        raise CertificateError(f"`{name}` must be a sequence of (lo, hi) intervals")
    return tuple(interval(b, f"{name}[{i}]", CertificateError) for i, b in enumerate(box))


def pdlf_stability(
    A0: np.ndarray,
    A_terms: Sequence[np.ndarray],
    param_box: Sequence[tuple[float, float]],
    rate_box: Sequence[tuple[float, float]] | None = None,
    depends: Sequence[bool] | None = None,
    decay: float = 0.0,
    eps: float = 1e-6,
    solver: SolverName = "CLARABEL",
    scaling: np.ndarray | None = None,
) -> LyapunovCertificate:
    """Affine parameter-dependent Lyapunov function, multi-convexity conditions.

    For ``A(theta) = A0 + sum_i theta_i A_i`` on the box ``theta_i in [lo_i, hi_i]``
    with rates ``theta_i' in [nu_lo_i, nu_hi_i]``, search
    ``P(theta) = P0 + sum_i theta_i P_i`` such that ``V = x'P(theta)x`` is positive
    and decreasing:

    * ``P(v) >> eps I`` at every vertex v of the parameter box;
    * ``A(v)'P(v) + P(v)A(v) + sum_i nu_i P_i + 2 decay P(v) << -eps I`` at every
      vertex v of the parameter box and every vertex nu of the rate box;
    * multi-convexity: ``A_i'P_i + P_i A_i >> 0`` for each i.

    The derivative matrix is quadratic in theta (products theta_i theta_j), so
    vertex negativity alone is not sufficient; the last constraint makes it convex
    along every axis, so its maximum over the box is at a vertex (Gahinet,
    Apkarian and Chilali 1996, Theorem 3.1). This is the method recorded in the
    certificate (``"pdlf-multiconvex"``); no slack-variable (extended) LMI is used.

    Parameters
    ----------
    A0 : (n, n) array_like
    A_terms : sequence of k (n, n) array_like
    param_box : sequence of k (lo, hi)
    rate_box : sequence of k (lo, hi), optional
        Rate bounds; ``None`` means constant parameters (all rates zero).
    depends : sequence of k bool, optional
        Which parameters P depends on (default all); ``P_i = 0`` for the others.
    decay, eps, solver, scaling
        As in :func:`quadratic_stability`.

    Returns
    -------
    LyapunovCertificate
        ``method == "pdlf-multiconvex"``, ``matrices = (A0, A1, ..., Ak)``.

    Examples
    --------
    >>> A0 = np.array([[0.0, 1.0], [-2.0, -1.0]])
    >>> A1 = np.array([[0.0, 0.0], [-1.0, 0.0]])
    >>> pdlf_stability(A0, [A1], [(0.0, 10.0)]).certified
    True
    """
    (A0,) = _matrix_list([A0], "A0")
    terms = _matrix_list([A0, *A_terms], "A_terms")[1:] if len(A_terms) else ()
    k = len(terms)
    pbox = _box(param_box, "param_box")
    rbox = tuple((0.0, 0.0) for _ in range(k)) if rate_box is None else _box(rate_box, "rate_box")
    if len(pbox) != k or len(rbox) != k:
        raise CertificateError(
            f"`param_box` and `rate_box` must have one interval per A_i ({k}), "
            f"got {len(pbox)} and {len(rbox)}"
        )
    dep = [True] * k if depends is None else [bool(d) for d in depends]
    if len(dep) != k:
        raise CertificateError(f"`depends` must have {k} entries, got {len(dep)}")
    _check_common(eps, solver)
    n = A0.shape[0]
    # Solve in normalised coordinates theta_i = c_i + r_i d_i, d_i in [-1, 1] (the raw
    # parameters may be ~1e4 and make the solver fail); constants (r_i = 0) fold into
    # the centre matrix and get no P_i.
    c = np.array([0.5 * (lo + hi) for lo, hi in pbox])
    r = np.array([0.5 * (hi - lo) for lo, hi in pbox])
    active = [i for i in range(k) if dep[i] and r[i] > 0.0]
    Ac = A0 + sum((ci * Ai for ci, Ai in zip(c, terms, strict=True)), np.zeros((n, n)))
    varying = [i for i in range(k) if r[i] > 0.0]
    pos = {i: j for j, i in enumerate(varying)}
    rates = {i: (rbox[i][0] / r[i], rbox[i][1] / r[i]) for i in active}
    rverts = list(itertools.product(*[sorted(set(rates[i])) for i in active]))
    data = {
        "Ad": [Ac + sum((dj * r[i] * terms[i] for dj, i in zip(d, varying, strict=True)),
                        np.zeros((n, n)))
               for d in itertools.product((-1.0, 1.0), repeat=len(varying))],
        "T": [terms[i] for i in active],
        "nu": [list(nu) for nu in rverts],
        "decay": float(decay),
        "eps": eps,
    }
    shape = (n, len(varying), tuple(pos[i] for i in active), len(rverts))
    status, msg, elapsed, tpl = _run(_pdlf_template, _pdlf_build, shape, data, eps, solver)
    Q0 = tpl.variables["Q0"]
    Q = dict(zip(active, tpl.variables["Q"], strict=True))
    values: tuple[np.ndarray, ...] = ()
    if status is not SolverStatus.ERROR and Q0.value is not None:
        # back to P(theta) = P0 + sum theta_i P_i:  P_i = Q_i / r_i, P0 = Q0 - sum c_i P_i
        Pi = [np.zeros((n, n)) for _ in range(k)]
        for i in active:
            Pi[i] = np.array(Q[i].value) / r[i]
        P0v = np.array(Q0.value) - sum((c[i] * Pi[i] for i in active), np.zeros((n, n)))
        values = (P0v, *Pi)
    return LyapunovCertificate(
        method="pdlf-multiconvex", status=status, matrices=(A0, *terms), P=values, eps=eps,
        decay=float(decay), scaling=scaling, param_box=pbox, rate_box=rbox, solver=solver,
        message=msg, solve_time=elapsed,
    )


def pole_region(
    vertices: Sequence[np.ndarray],
    decay: float = 0.0,
    zeta_min: float | None = None,
    eps: float = 1e-6,
    solver: SolverName = "CLARABEL",
    scaling: np.ndarray | None = None,
) -> LyapunovCertificate:
    """Quadratic D-stability: every vertex's poles in ``{Re s < -decay}`` and a damping cone.

    One ``X = X' >> eps I`` with, for every vertex A,
    ``A X + X A' + 2 decay X << -eps I`` and, when ``zeta_min`` is given, the
    conic-sector LMI of Chilali and Gahinet (1996) with ``t = acos(zeta_min)``::

        [[sin t (AX + XA'), cos t (AX - XA')],
         [cos t (XA' - AX), sin t (AX + XA')]] << -eps I.

    Feasibility places the eigenvalues of every matrix in the polytope in the
    intersection of the half-plane and the cone (damping >= zeta_min).

    Examples
    --------
    >>> A = np.array([[-1.0, 2.0], [-2.0, -1.0]])  # poles -1 +- 2j, damping 0.447
    >>> pole_region([A], zeta_min=0.4).certified, pole_region([A], zeta_min=0.5).certified
    (True, False)
    """
    mats = _matrix_list(vertices, "vertices")
    _check_common(eps, solver)
    if zeta_min is not None and not (0.0 <= zeta_min < 1.0):
        raise CertificateError(f"`zeta_min` must be in [0, 1), got {zeta_min!r}")
    n = mats[0].shape[0]
    t = math.acos(zeta_min) if zeta_min is not None else 0.0
    data = {"A": list(mats), "sA": [math.sin(t) * A for A in mats],
            "cA": [math.cos(t) * A for A in mats], "decay": float(decay), "eps": eps}
    status, msg, elapsed, tpl = _run(_pole_template, _pole_build,
                                     (n, len(mats), zeta_min is not None), data, eps, solver)
    X = tpl.variables["X"]
    return LyapunovCertificate(
        method="d-stability", status=status, matrices=mats, P=_value(X, status), eps=eps,
        decay=float(decay), zeta_min=zeta_min, scaling=scaling, solver=solver, message=msg,
        solve_time=elapsed,
    )
