"""Tests of the generic LMI analyses (robustyaw.analyses.lmi) against published facts.

Sources
-------
[BEFB94] S. Boyd, L. El Ghaoui, E. Feron, V. Balakrishnan, "Linear Matrix Inequalities
    in System and Control Theory", SIAM 1994: section 5.1 (quadratic stability of a
    polytope = one P for all vertices), section 5.1.3 (decay rate: for one matrix the
    best alpha is -max Re eig(A)).
[SN03] R. Shorten, K. Narendra, "Necessary and sufficient conditions for the existence
    of a common quadratic Lyapunov function for a finite number of stable second
    order linear time-invariant systems", Int. J. Adaptive Control and Signal
    Processing 16, 2002/2003: two Hurwitz 2x2 matrices A1, A2 have a CQLF iff
    A1 A2 and A1 A2^-1 have no negative real eigenvalue.
[GAC96] P. Gahinet, P. Apkarian, M. Chilali, "Affine parameter-dependent Lyapunov
    functions and real parametric uncertainty", IEEE TAC 41(3), 1996.
[CG96] M. Chilali, P. Gahinet, "H-infinity design with pole placement constraints:
    an LMI approach", IEEE TAC 41(3), 1996 (LMI regions: for a single matrix the
    region LMI is feasible iff all eigenvalues lie in the region).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robustyaw.analyses.certificate import SolverStatus
from robustyaw.analyses.lmi import (
    balancing_scaling,
    max_decay_rate,
    pdlf_stability,
    pole_region,
    quadratic_stability,
    scale_matrices,
)
from robustyaw.errors import CertificateError

# Damped oscillator x'' + c x' + k x = 0, k in [k_lo, k_hi]: every member is stable
# (c, k > 0), but a wide stiffness range with light damping has no common quadratic
# Lyapunov function (the classic motivation of parameter-dependent Lyapunov
# functions, [GAC96] section I; [BEFB94] section 5.1).
C_DAMP = 0.2
OSC_A0 = np.array([[0.0, 1.0], [0.0, -C_DAMP]])
OSC_A1 = np.array([[0.0, 0.0], [-1.0, 0.0]])


def _has_negative_real_eig(m: np.ndarray) -> bool:
    ev = np.linalg.eigvals(m)
    return bool(np.any((np.abs(ev.imag) < 1e-9 * (1 + np.abs(ev))) & (ev.real < 0)))


def shorten_narendra_cqlf(a1: np.ndarray, a2: np.ndarray) -> bool:
    """[SN03]: a CQLF of two Hurwitz 2x2 matrices exists iff neither product below has a
    negative real eigenvalue."""
    return not (_has_negative_real_eig(a1 @ a2) or _has_negative_real_eig(a1 @ np.linalg.inv(a2)))


def independent_quadratic_check(vertices, P, margin):
    """Eigenvalues of A_i'P + P A_i and of P computed here, not by the certificate."""
    P = 0.5 * (P + P.T)
    worst = max(np.linalg.eigvalsh(A.T @ P + P @ A).max() for A in vertices)
    return np.linalg.eigvalsh(P).min() >= margin and worst <= -margin


def test_quadratically_stable_polytope_boyd_section_5_1():
    # Two lower/upper triangular vertices with symmetric part -[[2, -1], [-1, 2]] < 0:
    # P = I is a common Lyapunov function, so the polytope is quadratically stable.
    verts = [np.array([[-1.0, 1.0], [0.0, -1.0]]), np.array([[-1.0, 0.0], [1.0, -1.0]])]
    cert = quadratic_stability(verts)
    assert cert.status is SolverStatus.OPTIMAL
    assert cert.certified
    assert independent_quadratic_check(verts, cert.P[0], cert.eps / 2)
    # and on random convex combinations (quadratic stability covers the hull)
    rng = np.random.default_rng(0)
    for lam in rng.random(20):
        A = lam * verts[0] + (1 - lam) * verts[1]
        assert independent_quadratic_check([A], cert.P[0], cert.eps / 2)


@pytest.mark.parametrize("k_hi", [1.5, 3.0, 10.0])
def test_oscillator_no_cqlf_but_pdlf_certifies_constant_k(k_hi):
    box = (1.0, k_hi)
    verts = [OSC_A0 + k * OSC_A1 for k in box]
    # [SN03] analytic test: no CQLF exists for these two vertices ...
    assert not shorten_narendra_cqlf(*verts)
    # ... every member is stable ...
    ks = np.linspace(*box, 50)
    assert all(np.linalg.eigvals(OSC_A0 + k * OSC_A1).real.max() < 0 for k in ks)
    # ... so the quadratic test must not certify ...
    q = quadratic_stability(verts)
    assert not q.certified
    assert q.status is SolverStatus.INFEASIBLE
    # ... while the multi-convex PDLF [GAC96] certifies constant k.
    p = pdlf_stability(OSC_A0, [OSC_A1], [box])
    assert p.certified
    assert p.method == "pdlf-multiconvex"
    # independent re-check on a fine grid of k (not only vertices)
    P0, P1 = p.P
    for k in ks:
        A, P = OSC_A0 + k * OSC_A1, P0 + k * P1
        assert np.linalg.eigvalsh(P).min() > 0
        assert np.linalg.eigvalsh(A.T @ P + P @ A).max() < 0


def test_pdlf_rate_bounds_slow_certified_fast_not():
    # [GAC96] section IV: with rate bounds the P_i terms enter the derivative; a slowly
    # varying stiffness keeps the certificate, a fast one (rate 10/s over a range of
    # 9) cannot be certified (a switching stiffness can pump energy: parametric
    # resonance of the lightly damped oscillator).
    box = [(1.0, 10.0)]
    assert pdlf_stability(OSC_A0, [OSC_A1], box, [(-0.1, 0.1)]).certified
    assert not pdlf_stability(OSC_A0, [OSC_A1], box, [(-10.0, 10.0)]).certified


def _neg_real_margin(m: np.ndarray) -> float:
    """Distance-like number to the [SN03] boundary for a 2x2 product (small = borderline)."""
    tr, det = np.trace(m), np.linalg.det(m)
    disc = tr**2 - 4 * det
    return abs(disc) / (tr**2 + abs(det))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 100_000))
def test_quadratic_test_agrees_with_shorten_narendra(seed):
    rng = np.random.default_rng(seed)

    def hurwitz():
        while True:
            m = rng.normal(size=(2, 2)) * 2
            if np.linalg.eigvals(m).real.max() < -0.1:
                return m

    a1, a2 = hurwitz(), hurwitz()
    if min(_neg_real_margin(a1 @ a2), _neg_real_margin(a1 @ np.linalg.inv(a2))) < 0.05:
        return  # borderline pair: the margin eps decides, not the theorem
    cert = quadratic_stability([a1, a2])
    assert cert.status is not SolverStatus.ERROR
    if cert.status is SolverStatus.INACCURATE:
        return
    assert cert.certified == shorten_narendra_cqlf(a1, a2)


def test_shorten_narendra_both_outcomes_seeded():
    # the same cross-check on fixed seeds, asserting both outcomes occur
    outcomes = []
    rng = np.random.default_rng(2024)
    while len(outcomes) < 30:
        a1, a2 = (rng.normal(size=(2, 2)) * 2 for _ in range(2))
        if max(np.linalg.eigvals(a).real.max() for a in (a1, a2)) > -0.1:
            continue
        if min(_neg_real_margin(a1 @ a2), _neg_real_margin(a1 @ np.linalg.inv(a2))) < 0.05:
            continue
        cert = quadratic_stability([a1, a2])
        assert cert.status in (SolverStatus.OPTIMAL, SolverStatus.INFEASIBLE)
        exists = shorten_narendra_cqlf(a1, a2)
        assert cert.certified == exists
        outcomes.append(exists)
    assert any(outcomes) and not all(outcomes)


def test_decay_rate_single_matrix_boyd_5_1_3():
    # For one matrix the largest certified decay rate is -max Re eig(A) [BEFB94].
    A = np.array([[-0.7, 3.0, 0.0], [-3.0, -0.7, 1.0], [0.0, 0.0, -2.5]])
    alpha_true = -np.linalg.eigvals(A).real.max()
    cert = max_decay_rate([A], tol=1e-3)
    alpha = cert.decay
    assert cert.certified
    assert alpha == pytest.approx(alpha_true, abs=2e-3)
    assert alpha <= alpha_true


def test_decay_rate_diagonal_polytope_analytic():
    # Diagonal (normal, commuting) vertices: P = I is optimal and the best common rate
    # is the slowest vertex eigenvalue, here 0.5.
    cert = max_decay_rate([np.diag([-1.0, -3.0]), np.diag([-2.0, -0.5])], tol=1e-4)
    assert cert.decay == pytest.approx(0.5, abs=2e-4)
    assert cert.certified
    # independent: A_i'P + P A_i + 2 alpha P < 0 with the stored P
    P = cert.P[0]
    for A in cert.matrices:
        assert np.linalg.eigvalsh(A.T @ P + P @ A + 2 * cert.decay * P).max() < 0


def test_decay_rate_unstable_not_certified():
    cert = max_decay_rate([np.diag([0.1, -1.0])])
    assert not cert.certified and cert.decay == 0.0


@pytest.mark.parametrize(("zeta_min", "expected"), [(0.40, True), (0.44, True), (0.46, False),
                                                    (0.6, False)])
def test_sector_lmi_single_matrix_chilali_gahinet(zeta_min, expected):
    # poles -1 +- 2j: damping 1/sqrt(5) = 0.4472; [CG96] the sector LMI with
    # t = acos(zeta_min) is feasible iff the damping exceeds zeta_min.
    A = np.array([[-1.0, 2.0], [-2.0, -1.0]])
    assert pole_region([A], zeta_min=zeta_min).certified is expected


@pytest.mark.parametrize(("decay", "expected"), [(0.9, True), (1.1, False)])
def test_shifted_decay_region(decay, expected):
    A = np.array([[-1.0, 2.0], [-2.0, -1.0]])  # Re = -1
    cert = pole_region([A], decay=decay)
    assert cert.certified is expected


def test_pole_region_polytope_is_necessary():
    # certified => every vertex eigenvalue in the region (independent eigen check)
    verts = [np.array([[-2.0, 1.0], [-1.0, -2.0]]), np.array([[-3.0, 1.5], [-1.5, -3.0]])]
    cert = pole_region(verts, decay=0.5, zeta_min=0.5)
    assert cert.certified
    for A in verts:
        ev = np.linalg.eigvals(A)
        assert np.all(ev.real < -0.5)
        assert np.all(-ev.real / np.abs(ev) > 0.5)


def test_balancing_makes_badly_scaled_lmi_solvable():
    # companion-like matrix with entries 1..1e8: after a diagonal similarity the
    # certificate stores the scaled matrix and T; T^-T P T^-1 certifies the original.
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1e6, -1e5, -300.0]])
    assert np.linalg.eigvals(A).real.max() < 0
    t = balancing_scaling(A)
    (As,) = scale_matrices([A], t)
    cert = quadratic_stability([As], scaling=t)
    assert cert.certified
    (Pphys,) = cert.physical_P()
    assert np.allclose(np.diag(t) @ As @ np.diag(1 / t), A)
    assert np.linalg.eigvalsh(Pphys).min() > 0
    assert np.linalg.eigvalsh(A.T @ Pphys + Pphys @ A).max() < 0


def test_inputs_validated_with_parameter_names():
    with pytest.raises(CertificateError, match="`vertices"):
        quadratic_stability([np.zeros((2, 3))])
    with pytest.raises(CertificateError, match="`eps`"):
        quadratic_stability([np.eye(2) * -1], eps=0.0)
    with pytest.raises(CertificateError, match="`solver`"):
        quadratic_stability([np.eye(2) * -1], solver="MOSEK")  # type: ignore[arg-type]
    with pytest.raises(CertificateError, match="`param_box"):
        pdlf_stability(OSC_A0, [OSC_A1], [(1.0, 2.0), (0.0, 1.0)])
    with pytest.raises(CertificateError, match="`zeta_min`"):
        pole_region([np.eye(2) * -1], zeta_min=1.5)


def test_cached_templates_carry_no_state_between_calls():
    # The parameterised problems are reused per shape: a certified solve, then an
    # uncertifiable one of the same shape, then the first again must give the first
    # answer (and the failed one must not inherit the earlier P).
    good = [OSC_A0 + OSC_A1, OSC_A0 + 1.2 * OSC_A1]
    bad = [OSC_A0 + OSC_A1, OSC_A0 + 10.0 * OSC_A1]
    first = quadratic_stability(good)
    second = quadratic_stability(bad)
    third = quadratic_stability(good)
    assert first.certified and third.certified and not second.certified
    # no CQLF exists for the bad pair [SN03], so whatever P it stores must fail verify()
    assert second.P and not second.verify().passed
    assert np.allclose(first.P[0], third.P[0], atol=1e-6)


# --- tests added from mutation testing (tools/mutation.sh analyses, docs/mutation.md) ---

import math  # noqa: E402

import cvxpy as cp  # noqa: E402

import robustyaw.analyses.lmi as LMI  # noqa: E402  (the private solve step, driven directly)


class _Var:
    def __init__(self, value):
        self.value = value


class _Problem:
    """Stands in for a cvxpy problem: scripted statuses, records the solve() keywords."""

    def __init__(self, statuses, raise_exc=None):
        self.statuses = list(statuses)
        self.calls = []
        self.status = None
        self.raise_exc = raise_exc

    def solve(self, **kw):
        self.calls.append(kw)
        if self.raise_exc is not None:
            raise self.raise_exc
        self.status = self.statuses.pop(0)


@pytest.mark.parametrize("bad", [0.0, -1e-9, math.inf, math.nan])
def test_eps_must_be_positive_and_finite(bad):
    with pytest.raises(CertificateError, match="eps"):
        quadratic_stability([-np.eye(2)], eps=bad)


class _Clock:
    """A scripted ``time`` module: ``perf_counter`` advances 0.25 s per reading, so the
    solve step's elapsed time is exact (no wall clock in the assertions)."""

    def __init__(self):
        self.now = 100.0

    def perf_counter(self):
        self.now += 0.25
        return self.now


def test_solve_step_status_mapping_and_clarabel_retry(monkeypatch):
    """The outcome mapping of the solve step, on scripted solver outcomes; the elapsed
    time it reports is the difference of its two clock readings."""
    monkeypatch.setattr(LMI, "time", _Clock())
    # Clarabel inaccurate -> one retry with stronger static regularisation
    p = _Problem(["optimal_inaccurate", "optimal"])
    status, msg, elapsed = LMI._solve(p, _Var(1.0), 1e-6, "CLARABEL")
    assert status is SolverStatus.OPTIMAL and elapsed == 0.25
    assert p.calls == [{"solver": "CLARABEL"},
                       {"solver": "CLARABEL", "static_regularization_constant": 1e-7}]
    assert msg == "optimal (retried, static_regularization_constant=1e-7), margin 1"
    # SCS inaccurate: no retry, reported inaccurate
    p = _Problem(["optimal_inaccurate"])
    status, msg, _ = LMI._solve(p, _Var(1.0), 1e-6, "SCS")
    assert status is SolverStatus.INACCURATE and p.calls == [{"solver": "SCS"}]
    assert msg == "optimal_inaccurate, margin 1"
    # optimal margin exactly eps: the eps-LMIs hold (feasible), below eps they do not
    assert LMI._solve(_Problem(["optimal"]), _Var(1e-6), 1e-6, "SCS")[0] is SolverStatus.OPTIMAL
    status, msg, _ = LMI._solve(_Problem(["optimal"]), _Var(5e-7), 1e-6, "SCS")
    assert status is SolverStatus.INFEASIBLE and msg == "optimal, margin 5e-07 < eps = 1e-06"
    # a non-optimal status keeps its own name, whatever value the margin holds
    status, msg, elapsed = LMI._solve(_Problem(["infeasible"]), _Var(1.0), 1e-6, "SCS")
    assert status is SolverStatus.INFEASIBLE and msg == "infeasible" and elapsed == 0.25
    # a solver exception is an ERROR naming the exception
    p = _Problem([], raise_exc=cp.error.SolverError("boom"))
    status, msg, elapsed = LMI._solve(p, _Var(None), 1e-6, "SCS")
    assert status is SolverStatus.ERROR and msg == "SolverError: boom" and elapsed == 0.25
