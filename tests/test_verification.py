"""One verification protocol, and rigorous (ball-arithmetic) re-verification of certificates.

Reference cases: exact LMIs whose answer is known in closed form (diagonal systems,
a singular P), the LMI certificates listed in the README (paper box, gains
(0.2975, 0.825) and (2, 1), time-varying burn), and a concave counterexample to
dropping the curvature allowance of the multi-convex PDLF test (Gahinet, Apkarian,
Chilali, IEEE TAC 41(3), 1996: vertex conditions need multi-convexity).
"""

from __future__ import annotations

import dataclasses
import json
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustyaw.analyses.certificate import LyapunovCertificate, SolverStatus
from robustyaw.analyses.lmi import pole_region, quadratic_stability
from robustyaw.analyses.results import Verdict
from robustyaw.analyses.verification import Check, VerificationReport, partition_check
from robustyaw.errors import CertificateError


def quad(A, P, eps=1e-6, decay=0.0, status=SolverStatus.OPTIMAL):
    return LyapunovCertificate(method="quadratic", status=status, matrices=tuple(A),
                               P=(np.asarray(P, dtype=float),), eps=eps, decay=decay)


# ------------------------------------------------------------------ the protocol
def test_report_truth_value_is_passed():
    ok = VerificationReport.from_checks([Check.at_most("a", -1.0, 0.0)])
    bad = VerificationReport.from_checks([Check.at_most("a", -1.0, 0.0),
                                          Check.at_most("b", 1.0, 0.0)])
    assert ok and not bad
    assert bad.reason == "check 'b' failed" and bad.failed[0].name == "b"
    assert not VerificationReport.from_checks([])  # nothing checked is not a pass
    assert not VerificationReport.failure("why")
    assert not Check.at_most("nan", math.nan, 0.0).passed


def test_report_refuses_contradictions():
    with pytest.raises(ValueError):
        VerificationReport(True, (Check.at_most("b", 1.0, 0.0),))
    with pytest.raises(ValueError):
        VerificationReport(True, ())
    with pytest.raises(ValueError):
        Check("c", 1.0, 0.0, True)
    with pytest.raises(TypeError):
        VerificationReport(np.bool_(True), (Check.at_most("a", 0.0, 0.0),))


def test_combine_and_dict():
    ok = VerificationReport.from_checks([Check.at_most("a", -1.0, 0.0)], rigorous=True)
    bad = VerificationReport.failure("broken", checks=[Check("x", math.inf, 0.0, False)])
    both = VerificationReport.combine([("first", ok), ("second", bad)])
    assert not both and both.reason == "second: broken" and not both.rigorous
    assert [c.name for c in both.checks] == ["first: a", "second: x"]
    assert VerificationReport.combine([("first", ok)]).rigorous
    assert not VerificationReport.combine([])
    data = json.loads(json.dumps(both.to_dict()))
    assert data["passed"] is False and data["checks"][1]["value"] is None
    assert "FAILED" in both.summary() and "second: broken" in both.summary()


# ------------------------------------------------------------------ exact partitions
def test_partition_check_exact_cases():
    full = [(0.0, 1.0), (2.0, 4.0), (0.5, 0.5)]
    halves = [[(0.0, 0.5), (2.0, 4.0), (0.5, 0.5)], [(0.5, 1.0), (2.0, 4.0), (0.5, 0.5)]]
    assert partition_check(full, halves).passed
    assert not partition_check(full, halves[:1]).passed  # a dropped part leaves a gap
    assert partition_check(full, halves[:1]).value == 0.5
    assert not partition_check(full, [*halves, halves[0]]).passed  # overlap
    off = [[(0.0, 1.0), (2.0, 4.0), (0.6, 0.6)]]
    assert not partition_check(full, off).passed  # a constant axis must match
    outside = [[(0.0, 1.1), (2.0, 4.0), (0.5, 0.5)]]
    assert not partition_check(full, outside).passed
    assert partition_check([(1.0, 1.0)], [[(1.0, 1.0)]]).passed
    assert not partition_check([(1.0, 1.0)], [[(1.0, 1.0)], [(1.0, 1.0)]]).passed


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 2), st.floats(0.05, 0.95)), min_size=1, max_size=8),
       st.integers(0, 100))
def test_partition_of_random_splits_and_a_removed_part(splits, drop):
    boxes = [[(0.0, 1.0), (0.0, 3.0), (-1.0, 1.0)]]
    for axis, frac in splits:  # split the first box along `axis` at `frac` of its width
        b = boxes.pop(0)
        lo, hi = b[axis]
        mid = lo + frac * (hi - lo)
        if not lo < mid < hi:
            boxes.append(b)
            continue
        left, right = list(b), list(b)
        left[axis], right[axis] = (lo, mid), (mid, hi)
        boxes += [left, right]
    full = [(0.0, 1.0), (0.0, 3.0), (-1.0, 1.0)]
    assert partition_check(full, boxes).passed
    if len(boxes) > 1:
        assert not partition_check(full, boxes[:drop % len(boxes)]
                                   + boxes[drop % len(boxes) + 1:]).passed


# ------------------------------------------------------------------ rigorous LMI checks
def test_rigorous_resolves_an_exact_boundary():
    # A = diag(-1/8, -1/4), P = s I: lambda_max(A'P + PA) = -s/4 exactly; the margin is
    # eps/2, so the LMI holds iff s/4 >= eps/2, i.e. s >= 2 eps (all numbers exact).
    A = np.diag([-0.125, -0.25])
    eps = 1e-6
    above = quad([A], 2 * eps * (1 + 1e-12) * np.eye(2), eps)
    below = quad([A], 2 * eps * (1 - 1e-12) * np.eye(2), eps)
    rep = above.verify()
    assert rep and rep.rigorous
    vertex = rep.checks[1]
    # the reported value is a proven upper bound between the exact -s/4 and the bound
    assert -0.5 * eps * (1 + 1e-12) <= vertex.value <= -0.5 * eps
    assert not below.verify() and not below.verify(rigorous=False)


def test_rigorous_refuses_a_singular_P_that_float_accepts():
    # P = [[1, x], [x, x^2]] with x = 3e7 (x^2 exact) is singular: lambda_min(P) = 0.
    # numpy's eigvalsh returns about +1.1e-16, so the float pre-check passes with a
    # tiny margin; ball arithmetic finds the pivot 0 and refuses.
    x = 3e7
    cert = quad([-np.eye(2)], [[1.0, x], [x, x * x]], eps=1e-300)
    if np.linalg.eigvalsh(cert.P[0])[0] > 0:
        assert cert.verify(rigorous=False)
    rep = cert.verify()
    assert not rep and rep.rigorous
    assert "not proven in ball arithmetic" in rep.reason and "P > 0" in rep.reason
    assert rep.failed[0].name == "P > 0"  # the failed report keeps its checks
    assert not cert.certified


def test_rigorous_d_stability_with_cone_matches_float():
    A = np.array([[-1.0, 2.0], [-2.0, -1.0]])  # poles -1 +- 2j, damping 0.447
    good = pole_region([A], decay=0.5, zeta_min=0.4)
    assert good.certified and good.verify().rigorous
    bad = dataclasses.replace(good, zeta_min=0.5)  # the cone no longer contains the poles
    assert not bad.verify()


def test_negated_and_missing_P_are_falsy():
    cert = quadratic_stability([np.array([[-1.0, 1.0], [0.0, -1.0]])])
    assert cert.verify()
    neg = dataclasses.replace(cert, P=(-cert.P[0],))
    assert not neg.verify() and not neg.verify(rigorous=False) and not neg.certified
    empty = dataclasses.replace(cert, P=())
    assert not empty.verify() and "no decision variables" in empty.verify().reason


@pytest.mark.parametrize("status", [SolverStatus.INACCURATE, SolverStatus.INFEASIBLE,
                                    SolverStatus.ERROR])
def test_non_optimal_status_never_certified(status):
    cert = quad([np.diag([-1.0, -2.0])], np.eye(2), status=status)
    assert cert.verify()  # the numbers prove it ...
    assert not cert.certified  # ... but only an OPTIMAL solve is reported as certified


@pytest.mark.parametrize("eps", [-1e-6, 0.0, math.nan, math.inf])
def test_non_positive_guard_refused(eps):
    with pytest.raises(CertificateError, match="`eps`"):
        quad([np.diag([-1.0, -2.0])], np.eye(2), eps=eps)
    data = quad([np.diag([-1.0, -2.0])], np.eye(2)).to_dict() | {"eps": eps}
    with pytest.raises(CertificateError, match="`eps`"):
        LyapunovCertificate.from_dict(data)


def test_margin_is_half_eps_not_zero():
    # lambda_max = -eps/4 is negative (the LMI holds without margin) but inside the
    # margin eps/2: a verify that dropped the margin or flipped its sign would pass
    eps = 1e-6
    cert = quad([np.diag([-0.125, -0.25])], eps * np.eye(2), eps)  # lambda_max = -eps/4
    assert not cert.verify() and not cert.verify(rigorous=False)
    tight_p = quad([np.diag([-1.0, -1.0])], 0.4 * eps * np.eye(2), eps)  # lambda_min P < eps/2
    assert not tight_p.verify()
    assert tight_p.verify().failed[0].name == "P > 0"


# ------------------------------------------------------------------ PDLF curvature
def concave_counterexample():
    """A(theta) = A0 + theta A1, P(theta) = I + theta P1 on theta in [-R, R].

    In the unit variable d = theta / R: D(d) = A'P + PA = diag(0.03, -1) + d^2 S with
    S = diag(-0.27875, 0.52125) (the linear term cancels), so D(+-1) =
    diag(-0.24875, -0.47875) < 0 at both vertices while D(0) has the eigenvalue +0.03
    (A0 itself is unstable). The curvature violation in theta is 0.27875 / R^2 =
    2.8e-7 < eps/2 for R = 1000: the multi-convexity check alone accepts it, only the
    curvature allowance 0.27875 (= c w^2 / 4) rejects it.
    """
    R = 1000.0
    A0 = np.diag([0.015, -0.5])
    A1 = np.array([[0.0, 0.52125], [-0.27875, 0.0]]) / R
    P1 = 0.5 * np.array([[0.0, 1.0], [1.0, 0.0]]) / R
    return LyapunovCertificate(method="pdlf-multiconvex", status=SolverStatus.OPTIMAL,
                               matrices=(A0, A1), P=(np.eye(2), P1), eps=1e-6,
                               param_box=((-R, R),), rate_box=((0.0, 0.0),))


def test_concave_pdlf_counterexample_rejected():
    cert = concave_counterexample()
    (A0, A1), (P0, P1) = cert.matrices, cert.P

    def lmax_D(theta):
        A, P = A0 + theta * A1, P0 + theta * P1
        return np.linalg.eigvalsh(A.T @ P + P @ A).max()

    tol = cert.eps / 2
    assert lmax_D(-1000.0) < -tol and lmax_D(1000.0) < -tol  # vertices alone pass
    assert lmax_D(0.0) == pytest.approx(0.03, abs=1e-12)  # interior: V increases
    curv = np.linalg.eigvalsh(A1.T @ P1 + P1 @ A1).min()
    assert -tol < curv < 0  # within the multi-convexity check's own tolerance
    for rigorous in (False, True):
        rep = cert.verify(rigorous=rigorous)
        assert not rep
        names = [c.name for c in rep.failed]
        assert names and all(n.startswith("Lyapunov derivative") for n in names)
        assert all(c.value == pytest.approx(0.03, abs=1e-9) for c in rep.failed)


# ------------------------------------------------------------------ README certificates
def breaking_direction(cert, step):
    """The derivative LMI and direction in (P0, ..., Pk) that a step of norm ``step`` breaks
    by the most, with the amount (> 0: broken).

    D(v, nu) is linear in the P_j: with x its top eigenvector and y = A(v) x,
    d(x'Dx)/dP_j = v_j (2 sym(y x') + 2 alpha x x') + nu_j x x' (v_0 = 1, nu_0 = 0),
    so a step along the normalised gradient raises lambda_max by >= step * ||grad||.
    """
    import itertools

    best = None
    tol = cert.eps / 2
    for v in itertools.product(*[sorted({lo, hi}) for lo, hi in cert.param_box]):
        Av = cert.matrices[0] + sum(t * m for t, m in zip(v, cert.matrices[1:], strict=True))
        Pv = cert.P[0] + sum(t * p for t, p in zip(v, cert.P[1:], strict=True))
        for nu in itertools.product(*[sorted({lo, hi}) for lo, hi in cert.rate_box]):
            D = Av.T @ Pv + Pv @ Av + 2 * cert.decay * Pv
            D = D + sum(r * p for r, p in zip(nu, cert.P[1:], strict=True))
            w, vecs = np.linalg.eigh(0.5 * (D + D.T))
            x = vecs[:, -1]
            y = Av @ x
            core = np.outer(y, x) + np.outer(x, y) + 2 * cert.decay * np.outer(x, x)
            grads = [core] + [t * core + r * np.outer(x, x) for t, r in zip(v, nu, strict=True)]
            gnorm = math.sqrt(sum(float(np.sum(g * g)) for g in grads))
            excess = step * gnorm - (-tol - w[-1])
            if best is None or excess > best[0]:
                best = (excess, [g / gnorm for g in grads])
    return best


@pytest.mark.parametrize("name", ["tv_kp2_kd1", "tv_recommended"])
def test_readme_lmi_certificates_verify_rigorously(name, request):
    res = request.getfixturevalue(name)
    assert res.verdict is Verdict.CERTIFIED_STABLE
    rep = res.verify()
    assert rep and rep.rigorous
    for sub in res.sub_boxes:
        assert sub.verify() and sub.verify().rigorous
        assert sub.certificate.certified


@pytest.mark.parametrize("name", ["tv_kp2_kd1", "tv_recommended"])
def test_readme_certificates_perturbed_by_1e7_relative_fail(name, request):
    res = request.getfixturevalue(name)
    sub = res.sub_boxes[0]
    cert = sub.certificate
    pnorm = math.sqrt(sum(float(np.sum(p * p)) for p in cert.P))
    step = 1e-7 * pnorm  # a perturbation of P of norm 1e-7 ||P|| (Frobenius, stacked)
    excess, grads = breaking_direction(cert, step)
    # it breaks the LMI by more than the curvature allowance could shrink (< 1e-7 here)
    assert excess > 1e-7
    bad_P = tuple(p + step * g for p, g in zip(cert.P, grads, strict=True))
    bad = dataclasses.replace(cert, P=bad_P)
    assert not bad.verify() and not bad.verify(rigorous=False) and not bad.certified
    tampered = dataclasses.replace(res, sub_boxes=(dataclasses.replace(sub, certificate=bad),))
    assert not tampered.verify()
    neg = dataclasses.replace(cert, P=tuple(-p for p in cert.P))
    assert not bool(neg.verify())


def test_tampered_time_varying_results_are_falsy(tv_kp2_kd1):
    res = tv_kp2_kd1
    assert res.verify()
    sub = res.sub_boxes[0]
    (t1, t2, z) = sub.box
    wider = dataclasses.replace(sub, box=(t1, (t2[0] * 0.9, t2[1]), z))
    cases = {
        "other gains": dataclasses.replace(res, kd=1.2),
        "wider a range": dataclasses.replace(res, a_range=(res.a_range[0] * 1.01,
                                                            res.a_range[1])),
        "faster a": dataclasses.replace(res, a_rate=res.a_rate * 2),
        "sub-box dropped": dataclasses.replace(res, sub_boxes=()),
        "sub-box claims more": dataclasses.replace(res, box=((t1[0], t1[1]), (t2[0] * 0.9,
                                                                               t2[1]), z),
                                                   sub_boxes=(wider,)),
        "not optimal": dataclasses.replace(res, sub_boxes=(dataclasses.replace(
            sub, certificate=dataclasses.replace(sub.certificate,
                                                 status=SolverStatus.INACCURATE)),)),
        "no test": dataclasses.replace(res, sub_boxes=(dataclasses.replace(sub, test=None),)),
        "verdict": dataclasses.replace(res, verdict=Verdict.NOT_CERTIFIED),
    }
    for why, bad in cases.items():
        assert not bad.verify(), why


def test_other_scenario_box_time_varying_verify():
    # not the paper's: a narrower, slower actuator box and a later burn window
    from robustyaw.timevarying.certify import time_varying_certificate

    res = time_varying_certificate(2.0, 1.0, (0.002, 0.004), (0.015, 0.02), (0.3, 0.5),
                                   t=(0.4, 0.6))
    assert res.certified == bool(res.verify())
    if res.certified:
        assert res.verify().rigorous


# ------------------------------------------------------------------ mutation-test kills
def test_report_fields_are_typed_and_reasons_consistent():
    ok = [Check.at_most("a", -1.0, 0.0)]
    with pytest.raises(TypeError):
        VerificationReport(True, ok, "", None)
    with pytest.raises(TypeError):
        VerificationReport(False, (), None)
    with pytest.raises(ValueError):
        VerificationReport(True, ok, "why")
    with pytest.raises(ValueError):
        VerificationReport(False, ok, "")
    assert VerificationReport.combine([]).reason == "nothing to check"
    for bad in ((None, 0.0, 0.0), ("n", None, 0.0), ("n", 0.0, None), ("n", True, 0.0)):
        with pytest.raises(TypeError):
            Check(*bad, False)
    outside = partition_check([(0.0, 1.0)], [[(0.0, 2.0)]])
    assert outside.value == math.inf and outside.bound == 0.0 and "inside the box" in outside.name
    rig_bad = VerificationReport.failure("broken", rigorous=True)
    rig_ok = VerificationReport.from_checks(ok, rigorous=True)
    both = VerificationReport.combine([("a", rig_ok), ("b", rig_bad)])
    assert both.rigorous and not both and both.reason == "b: broken"
    fine = VerificationReport.combine([("a", rig_ok)])
    assert fine and fine.reason == "" and fine.rigorous


def test_partition_part_outside_cannot_fill_a_gap():
    # volumes sum to 1, but the first part sticks out of the box and [0.5, 0.6] is a gap
    full = [(0.0, 1.0)]
    assert not partition_check(full, [[(-0.1, 0.5)], [(0.6, 1.0)]]).passed
    assert partition_check(full, [[(0.0, 1.0)]]).name == "partition"


@pytest.mark.parametrize(("zeta_min", "passes"), [(0.44, True), (0.45, False)])
def test_cone_lmi_exact_value(zeta_min, passes):
    # A = [[-s, w], [-w, -s]] (poles -s +- jw, damping 1/sqrt(5) = 0.4472 for s=1, w=2),
    # X = I: the cone LMI of Chilali-Gahinet has lambda_max = 2 (w z - s sqrt(1 - z^2))
    A = np.array([[-1.0, 2.0], [-2.0, -1.0]])
    cert = LyapunovCertificate(method="d-stability", status=SolverStatus.OPTIMAL,
                               matrices=(A,), P=(np.eye(2),), eps=1e-6, zeta_min=zeta_min)
    exact = 2 * (2 * zeta_min - math.sqrt(1 - zeta_min**2))
    fl = cert.verify(rigorous=False)
    sector = [c for c in fl.checks if "sector" in c.name][0]
    assert sector.value == pytest.approx(exact, abs=1e-12)
    rep = cert.verify()
    assert bool(rep) is passes
    if passes:  # the ball check ran: its value is a proven bound just above the exact one
        sector = [c for c in rep.checks if "sector" in c.name][0]
        assert rep.rigorous and exact <= sector.value <= exact + 1e-9
    # the ball arithmetic on its own (no float pre-check) reaches the same decision
    from robustyaw.analyses.balls import precision
    from robustyaw.analyses.lmi_checks import BallOps, lmi_checks

    with precision():
        balls = lmi_checks(cert, BallOps([c.value for c in fl.checks]))
    assert [c for c in balls if "sector" in c.name][0].passed is passes


def test_partition_overlap_hiding_a_gap_and_empty_cover():
    full = [(0.0, 1.0), (0.0, 1.0)]
    # the two parts overlap on [0.3, 0.5] x [0, 1] and leave [0.8, 1] x [0, 1] uncovered,
    # yet their volumes sum to the box's
    hidden = [[(0.0, 0.5), (0.0, 1.0)], [(0.3, 0.8), (0.0, 1.0)]]
    bad = partition_check(full, hidden)
    assert not bad.passed and bad.value == math.inf and bad.bound == 0.0
    empty = partition_check(full, [])
    assert not empty.passed and empty.value == 1.0 and empty.bound == 0.0
    good = partition_check(full, [[(0.0, 1.0), (0.0, 1.0)]])
    assert good.passed and good.value == 0.0 and good.bound == 0.0
    gap = partition_check(full, hidden[:1])
    assert gap.bound == 0.0 and gap.value == 0.5


def test_concave_counterexample_behind_a_narrow_parameter():
    # the same counterexample as the second of two parameters, the first one narrow:
    # the allowance must use each parameter's own width
    one = concave_counterexample()
    zero = np.zeros((2, 2))
    two = LyapunovCertificate(
        method="pdlf-multiconvex", status=SolverStatus.OPTIMAL,
        matrices=(one.matrices[0], zero, one.matrices[1]), P=(one.P[0], zero, one.P[1]),
        eps=one.eps, param_box=((0.0, 1e-3), one.param_box[0]),
        rate_box=((0.0, 0.0), (0.0, 0.0)))
    for rigorous in (False, True):
        assert not two.verify(rigorous=rigorous)
    assert "Lyapunov derivative < 0 at theta=(0, -1000), rate=(0, 0)" in [
        c.name for c in two.verify().checks]
    names = [c.name for c in one.verify().checks]
    assert names == ["multi-convexity 1: A1'P1 + P1A1 >= 0", "P(theta) > 0 at theta=(-1000)",
                     "Lyapunov derivative < 0 at theta=(-1000), rate=(0)",
                     "P(theta) > 0 at theta=(1000)",
                     "Lyapunov derivative < 0 at theta=(1000), rate=(0)"]


@pytest.mark.parametrize("rigorous", [False, True])
def test_pdlf_decay_term_exact(rigorous):
    # A(theta) = diag(-1, -2) (A1 = 0), P = I: D = 2 A0 + 2 alpha I, lambda_max = -2 + 2 alpha
    zero = np.zeros((2, 2))
    cert = LyapunovCertificate(
        method="pdlf-multiconvex", status=SolverStatus.OPTIMAL,
        matrices=(np.diag([-1.0, -2.0]), zero), P=(np.eye(2), zero), eps=1e-6, decay=0.25,
        param_box=((0.0, 1.0),), rate_box=((-1.0, 1.0),))
    rep = cert.verify(rigorous=rigorous)
    assert rep
    derivs = [c.value for c in rep.checks if c.name.startswith("Lyapunov")]
    assert len(derivs) == 4
    assert all(-1.5 <= v <= -1.5 + 1e-9 for v in derivs)


# exact-value cases: every LMI's value is known in closed form, with and without the margin
DIAG = np.diag([-1.0, -2.0])


@pytest.mark.parametrize("rigorous", [False, True])
def test_quadratic_and_d_stability_decay_term_exact(rigorous):
    # A'P + PA + 2 alpha P with P = I: diag(-2, -4) + 0.5 -> lambda_max = -1.5
    q = quad([DIAG], np.eye(2), decay=0.25)
    d = LyapunovCertificate(method="d-stability", status=SolverStatus.OPTIMAL,
                            matrices=(DIAG,), P=(np.eye(2),), eps=1e-6, decay=0.25)
    for cert, name in ((q, "P > 0"), (d, "X > 0")):
        rep = cert.verify(rigorous=rigorous)
        assert rep and rep.checks[0].name == name
        assert -1.5 <= rep.checks[1].value <= -1.5 + 1e-9


def test_every_vertex_is_checked():
    # the second vertex A = [[-1, 10], [0, -1]] breaks P = I (A + A' has eigenvalue 8)
    cert = quad([DIAG, np.array([[-1.0, 10.0], [0.0, -1.0]])], np.eye(2))
    rep = cert.verify(rigorous=False)
    assert not rep and [c.name for c in rep.failed] == ["vertex 1: A'P + PA + 2 alpha P < 0"]
    assert rep.failed[0].value == pytest.approx(8.0)


def test_margin_sign_for_every_method():
    eps = 1e-6
    # d-stability: AX + XA' = -eps/4 I with A = -I/8, X = eps I
    a = -0.125 * np.eye(2)
    d = LyapunovCertificate(method="d-stability", status=SolverStatus.OPTIMAL,
                            matrices=(a,), P=(eps * np.eye(2),), eps=eps, zeta_min=0.5)
    rep = d.verify(rigorous=False)
    assert not rep and {c.name for c in rep.failed} == {
        "vertex 0: AX + XA' + 2 alpha X < 0", "vertex 0: sector zeta >= 0.5"}
    # PDLF: P(theta) = eps/4 I at both vertices, derivative -eps/4 I
    zero = np.zeros((2, 2))
    p = LyapunovCertificate(method="pdlf-multiconvex", status=SolverStatus.OPTIMAL,
                            matrices=(-0.5 * np.eye(2), zero), P=(0.25 * eps * np.eye(2), zero),
                            eps=eps, param_box=((0.0, 1.0),), rate_box=((0.0, 0.0),))
    rep = p.verify(rigorous=False)
    assert not rep and len(rep.failed) == 4  # two P(theta) > 0 and two derivative checks


@pytest.mark.parametrize("rigorous", [False, True])
def test_asymmetric_rate_box_exact(rigorous):
    # P(theta) = (1 + theta/2) I, A = diag(-1, -2): D = (1 + theta/2) diag(-2, -4) + nu/2 I
    zero = np.zeros((2, 2))
    cert = LyapunovCertificate(method="pdlf-multiconvex", status=SolverStatus.OPTIMAL,
                               matrices=(DIAG, zero), P=(np.eye(2), 0.5 * np.eye(2)), eps=1e-6,
                               param_box=((0.0, 1.0),), rate_box=((0.0, 1.0),))
    rep = cert.verify(rigorous=rigorous)
    assert rep
    values = {c.name: c.value for c in rep.checks}
    expected = {(0, 0): -2.0, (0, 1): -1.5, (1, 0): -3.0, (1, 1): -2.5}
    for (t, nu), v in expected.items():
        got = values[f"Lyapunov derivative < 0 at theta=({t}), rate=({nu})"]
        assert v <= got <= v + 1e-9


def test_unproven_curvature_fails_every_derivative_check():
    from robustyaw.analyses.lmi_checks import FloatOps, lmi_checks

    class NoCurvature(FloatOps):  # as if no bound on the curvature could be proven
        def check(self, name, m, bound):
            if name.startswith("multi-convexity"):
                return Check(name, math.inf, bound, False)
            return super().check(name, m, bound)

    zero = np.zeros((2, 2))
    cert = LyapunovCertificate(method="pdlf-multiconvex", status=SolverStatus.OPTIMAL,
                               matrices=(DIAG, zero, zero), P=(np.eye(2), zero, zero), eps=1e-6,
                               param_box=((0.0, 1.0), (0.0, 2.0)),
                               rate_box=((0.0, 0.0), (-1.0, 1.0)))
    checks = lmi_checks(cert, NoCurvature())
    derivs = [c for c in checks if c.name.startswith("Lyapunov")]
    assert len(derivs) == 8
    assert all(not c.passed and c.value == math.inf and c.bound == -0.5e-6 for c in derivs)
    assert len([c for c in checks if c.name.startswith("P(theta)")]) == 4


def test_overrides_are_the_matrices_checked():
    # the exact-box re-check of robustyaw.timevarying.verify passes its own vertices /
    # parameter values: they, not the stored ones, must be checked
    from robustyaw.analyses.balls import ball_matrix, precision
    from robustyaw.analyses.lmi_checks import BallOps, lmi_checks

    cert = quad([DIAG], np.eye(2))
    with precision():
        bad = [ball_matrix(np.array([[-1.0, 10.0], [0.0, -1.0]]))]
        assert not all(c.passed for c in lmi_checks(cert, BallOps([]), vertices=bad))
        assert all(c.passed for c in lmi_checks(cert, BallOps([]), vertices=[ball_matrix(DIAG)]))
    zero = np.zeros((2, 2))
    ok = LyapunovCertificate(method="pdlf-multiconvex", status=SolverStatus.OPTIMAL,
                             matrices=(DIAG, zero), P=(np.eye(2), 0.5 * np.eye(2)), eps=1e-6,
                             param_box=((0.0, 1.0),), rate_box=((0.0, 0.0),))
    assert ok.verify()
    with precision():
        import flint

        wide = [[flint.arb(-3.0), flint.arb(1.0)]]  # P(-3) = -I/2
        assert not all(c.passed for c in lmi_checks(ok, BallOps([]), param_values=wide))


def test_stored_arrays_are_float_and_read_only():
    cert = quad([np.array([[-1, 0], [0, -2]])], np.eye(2, dtype=int))
    for arr in (*cert.matrices, *cert.P):
        assert arr.dtype == np.float64 and not arr.flags.writeable


def _pdlf_kwargs(**over):
    zero = np.zeros((2, 2))
    kw = dict(method="pdlf-multiconvex", status=SolverStatus.OPTIMAL, matrices=(DIAG, zero),
              P=(np.eye(2), zero), eps=1e-6, param_box=((0.0, 1.0),), rate_box=((0.0, 0.0),))
    return kw | over


@pytest.mark.parametrize(
    ("over", "field"),
    [
        ({"status": "optimal"}, "status"),
        ({"matrices": ()}, "matrices"),
        ({"matrices": (DIAG, np.full((2, 2), np.nan))}, "matrices[1]"),
        ({"matrices": (DIAG, np.zeros((3, 3)))}, "matrices[1]"),
        ({"matrices": (DIAG, np.zeros(2))}, "matrices[1]"),
        ({"P": (np.eye(2),)}, "P"),
        ({"P": (np.eye(2), np.full((2, 2), np.inf))}, "P[1]"),
        ({"decay": math.nan}, "decay"),
        ({"scaling": np.array([1.0, 0.0])}, "scaling"),
        ({"scaling": np.array([1.0, 1.0, 1.0])}, "scaling"),
        ({"param_box": ((1.0, 0.0),)}, "param_box"),
        ({"param_box": ((0.0, math.nan),)}, "param_box"),
        ({"param_box": ((math.nan, 0.0),)}, "param_box"),
        ({"rate_box": ((0.0, math.inf),)}, "rate_box"),
        ({"param_box": ()}, "param_box"),
        ({"zeta_min": 1.0}, "zeta_min"),
    ],
)
def test_construction_errors_name_the_field(over, field):
    with pytest.raises(CertificateError, match=rf"`{re.escape(field)}`"):
        LyapunovCertificate(**_pdlf_kwargs(**over))


def test_scaling_is_float_and_read_only():
    cert = LyapunovCertificate(**_pdlf_kwargs(scaling=[1, 2]))
    assert cert.scaling.dtype == np.float64 and not cert.scaling.flags.writeable
    assert cert.scaling.tolist() == [1.0, 2.0]


# ------------------------------------------------------------------ ball arithmetic kernel
def test_proven_definite_exact_cases():
    import flint

    from robustyaw.analyses.balls import ball_matrix, precision, proven_definite

    with precision():
        assert proven_definite(ball_matrix(np.eye(3)))
        assert proven_definite(ball_matrix([[4.0, 2.0], [2.0, 2.0]]))  # pivots 4, 1
        assert not proven_definite(ball_matrix([[1.0, 0.0], [0.0, 0.0]]))  # PSD, singular
        assert not proven_definite(ball_matrix([[1.0, 1.0], [1.0, 1.0]]))  # pivot exactly 0
        # leading 2x2 block definite, third pivot 1 - 1 - 1 = -1
        assert not proven_definite(ball_matrix([[1.0, 0, 1], [0, 1, 1], [1, 1, 1.0]]))
        assert not proven_definite(ball_matrix([[-1.0]]))
        assert proven_definite(ball_matrix([[2.0]]))
        assert not proven_definite(flint.arb_mat(2, 3))
        assert not proven_definite(flint.arb_mat(0, 0))
        # a ball that contains an indefinite matrix is not proven
        m = ball_matrix(np.eye(2))
        m[1, 1] = flint.arb(0, 1e-3)
        assert not proven_definite(m)
    with pytest.raises(ValueError, match="`a` must be a finite 2-D array"):
        ball_matrix(np.array([1.0, np.nan]))
    with pytest.raises(ValueError, match="`a` must be a finite 2-D array"):
        ball_matrix(np.array([[1.0, np.nan]]))
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        ball_matrix(np.array([1.0, 2.0]))
    with precision():
        assert ball_matrix(np.array([[1, 2], [3, 4]]))[1, 0] == 3


def test_max_eig_check_values():
    from robustyaw.analyses.balls import ball_matrix, max_eig_check, precision

    with precision():
        m = ball_matrix(np.diag([1.0, 3.0]))
        c = max_eig_check("m", m, 4.0, 3.0)
        assert c.passed and 3.0 < c.value < 3.0 + 1e-9
        c = max_eig_check("m", m, 4.0, math.nan)  # no usable estimate: only the bound
        assert c.passed and c.value == 4.0
        c = max_eig_check("m", m, 2.0, 3.0)  # false: proven above the bound
        assert not c.passed and 3.0 < c.value < 3.0 + 1e-9
        c = max_eig_check("m", m, 3.0, 3.0)  # equality is not a strict proof
        assert not c.passed
        c = max_eig_check("z", ball_matrix(np.zeros((2, 2))), 0.0, 0.0)
        assert c.passed and c.value == 0.0
        assert not max_eig_check("z", ball_matrix(np.zeros((2, 2))), -1e-300, 0.0).passed
        # a bad estimate (far below the truth) still cannot make the check pass
        c = max_eig_check("m", m, 2.0, -10.0)
        assert not c.passed and (c.value == math.inf or c.value > 3.0)


def test_boxes_and_zeta_normalised_and_bounded():
    cert = LyapunovCertificate(**_pdlf_kwargs(param_box=[[0, 1]], rate_box=[[-1, 1]]))
    assert cert.param_box == ((0.0, 1.0),) and cert.rate_box == ((-1.0, 1.0),)
    assert all(type(x) is float for x in cert.param_box[0] + cert.rate_box[0])
    assert LyapunovCertificate(**_pdlf_kwargs(zeta_min=0.0)).zeta_min == 0.0
    for z in (1.0, 1.5, -0.1):
        with pytest.raises(CertificateError, match="`zeta_min` must be in"):
            LyapunovCertificate(**_pdlf_kwargs(zeta_min=z))


def test_ball_numbers_stay_balls():
    import flint

    from robustyaw.analyses.balls import precision
    from robustyaw.analyses.lmi_checks import BallOps

    with precision():
        third = flint.arb(1) / 3  # not a float: a ball of positive radius
        ops = BallOps([])
        assert ops.num(third) is third and third.rad() > 0
        assert isinstance(ops.num(0.1), flint.arb) and ops.num(0.1) == flint.arb(0.1)


def test_report_defaults_and_messages():
    ok = [Check.at_most("a", -1.0, 0.0)]
    assert VerificationReport.from_checks(ok).rigorous is False  # float unless said
    assert VerificationReport.from_checks(ok, reason="unused").reason == ""
    assert VerificationReport.from_checks([]).reason == "nothing to check"
    with pytest.raises(TypeError, match="`passed` must be a bool"):
        VerificationReport(1, ok)
    with pytest.raises(TypeError, match="`passed` must be a bool"):
        Check("a", 0.0, 0.0, 1)
    point = partition_check([(1.0, 1.0)], [[(1.0, 1.0)]])
    assert point.passed and point.value == 0.0 and point.bound == 0.0


def test_report_and_check_error_messages_and_storage():
    ok = [Check.at_most("a", -1.0, 0.0)]
    assert Check.at_most("tie", 0.0, 0.0).passed  # float check: value <= bound
    rep = VerificationReport.from_checks(list(ok))
    assert isinstance(rep.checks, tuple)
    assert isinstance(VerificationReport(False, list(ok), "r").checks, tuple)
    cases = [
        (lambda: Check(None, 0.0, 0.0, False), TypeError, "`name` must be a string, got NoneType"),
        (lambda: Check("a", "0", 0.0, False), TypeError, "`value` must be a real number, got str"),
        (lambda: Check("a", 0.0, None, False), TypeError, "`bound` must be a real number, got "
                                                          "NoneType"),
        (lambda: VerificationReport(1, ok), TypeError, "`passed` must be a bool, got int"),
        (lambda: VerificationReport(False, [1], "r"), TypeError,
         "`checks` must hold Check objects"),
        (lambda: VerificationReport(True, ok, "", 1), TypeError,
         "`rigorous` must be a bool, got int"),
        (lambda: VerificationReport(False, ok, 1), TypeError, "`reason` must be a string, got int"),
        (lambda: VerificationReport(True, ()), ValueError,
         "a report cannot pass with no checks or with a failing check"),
        (lambda: VerificationReport(False, ok, ""), ValueError,
         "a failed report needs a reason and a passed one has none"),
    ]
    for make, exc, message in cases:
        with pytest.raises(exc) as info:
            make()
        assert str(info.value) == message


def test_check_type_errors_name_the_received_type():
    """The message names the type received (a None case cannot tell type(x) from type(None))."""
    with pytest.raises(TypeError, match="`name` must be a string, got int"):
        Check(3, 0.0, 0.0, False)
    with pytest.raises(TypeError, match="`passed` must be a bool, got int"):
        Check("x", 0.0, 0.0, 1)
