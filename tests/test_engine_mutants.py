"""Sharp tests of the certified engine's re-check, written to kill unsound mutants
(tools/mutation.sh engine; docs/mutation.md lists the survivors and why they are harmless).

Each expected value is derived independently of the code under test: Routh arrays and
Bernstein coefficients worked out by hand on small polynomials, explicit imaginary-axis
roots of chosen members, box volumes, brute-force minima over sampled members, and
cross-checks between the float and the ball-arithmetic implementations of one bound.
Families and cells are tiny so that every test runs in well under a second.
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import numpy as np
import pytest
from engine_cases import YBOX, brute_support_min, yaw_p

import robustyaw.region.engine as E
import robustyaw.region.yaw_kernel as YK
from robustyaw.analyses.bernstein import bernstein_transform
from robustyaw.family.parametric import ParametricFamily
from robustyaw.family.yaw import YawFamily
from robustyaw.region.exact import exact_bernstein_bounds, exact_centre_and_degree, exact_routh
from robustyaw.region.oracles import GUARD, BernsteinOracle, frequency_cutoff_from_bounds
from robustyaw.region.yaw_oracle import YawOracle

F = Fraction


# --------------------------------------------------------------------------- exact Routh
@pytest.mark.parametrize("coeffs, stable", [
    ([1, 1], True),                          # s + 1
    ([-1, -1], True),                        # -(s + 1): a negative leading sign is allowed
    ([1, -1], False),                        # s - 1
    ([0, 1, 1], False),                      # leading zero: degree drop
    ([1, 0, 1], False),                      # s^2 + 1: roots +-j
    ([1, 3, 2], True),                       # (s + 1)(s + 2)
    ([1, 1, 1, 1], False),                   # (s + 1)(s^2 + 1): Routh row s^1 is zero
    ([1, 2, 3, 1], True),                    # 2 * 3 > 1
    ([1, 1, 2, 3], False),                   # 1 * 2 < 3
    ([1, 1, 3, 3], False),                   # a2 a1 = a0: s^2 + 3 factor, roots +-j sqrt 3
    ([1, 2, 3, 2, 1], True),                 # (s^2 + s + 1)^2
    ([1, 1, 1, 1, 1], False),                # row s^2: [0, 1] -> not Hurwitz
    ([1, 4, 6, 4, 1], True),                 # (s + 1)^4
    ([1, 2, 3, 4, 5], False),                # row s^1 (2*3-4)/2=1, then (1*4 - 2*5)/1 < 0
    ([1, 5, 10, 10, 5, 1], True),            # (s + 1)^5
    ([1, 1, 4, 3, 3, 1], True),              # rows [1,4,3] [1,3,1] [1,2] [1,1] [1] [1]
    ([1, 1, 3, 2, 3, 2], False),             # rows [1,3,3] [1,2,2] [1,1] [1,2] [-1]
])
def test_exact_routh_on_hand_computed_polynomials(coeffs, stable):
    c = [F(x) for x in coeffs]
    assert exact_routh(c) == stable
    if c[0] != 0:   # cross-check with explicit roots (the marginal cases have Re s = 0)
        r = np.roots([float(x) for x in coeffs])
        assert stable == bool(np.all(r.real < -1e-9))


def test_exact_routh_agrees_with_roots_on_random_polynomials():
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(400):
        n = int(rng.integers(1, 8))
        roots = []
        while len(roots) < n:
            if n - len(roots) >= 2 and rng.random() < 0.5:
                re, im = rng.uniform(-2, 0.6), rng.uniform(0.1, 3)
                roots += [complex(re, im), complex(re, -im)]
            else:
                roots.append(complex(rng.uniform(-2, 0.6), 0))
        if min(abs(r.real) for r in roots) < 0.05:
            continue
        c = np.real(np.poly(roots))
        exact = [F(float(x)).limit_denominator(10**9) for x in c * rng.choice([-1, 1])]
        want = all(r.real < 0 for r in roots)
        got_roots = np.roots([float(x) for x in exact])
        if np.min(np.abs(got_roots.real)) < 0.01:
            continue
        assert exact_routh(exact) == bool(np.all(got_roots.real < 0)) == want
        checked += 1
    assert checked > 300


# --------------------------------------------------------- exact Bernstein (degree check)
@pytest.mark.parametrize("terms, lo, hi, want", [
    ([((2,), 1)], [0.0], [1.0], (0, 1)),               # x^2 on [0, 1]: (0, 0, 1)
    ([((2,), 1)], [-1.0], [1.0], (-1, 1)),             # x^2 = 1 - 4u + 4u^2: (1, -1, 1)
    ([((2,), 1), ((1,), -1)], [0.0], [1.0], (F(-1, 2), 0)),   # x^2 - x: (0, -1/2, 0)
    ([((1, 0), 1), ((0, 1), 1)], [1.0, 1.0], [2.0, 2.0], (2, 4)),  # x + y: vertex values
    ([((1, 1), 1)], [0.0, 0.0], [1.0, 1.0], (0, 1)),   # x y on [0, 1]^2: (0, 0, 0, 1)
    ([((1, 1), -3)], [1.0, -2.0], [2.0, 0.5], (-3, 12)),      # -3 x y: vertices
    ([((0, 0), 5)], [0.0, 0.0], [1.0, 1.0], (5, 5)),   # a constant
    ([((0, 2), 1), ((0, 0), 2)], [9.0, 1.0], [9.5, 3.0], (3, 11)),  # y^2 + 2, y in [1, 3]
    ([((3,), 1)], [-1.0], [2.0], (-4, 8)),             # x^3, x = -1 + 3u: (-1, 2, -4, 8)
    ([((1, 1), 1)], [0.0, 1.0], [1.0, 2.0], (0, 2)),   # x y: (0, 0, 1, 2), zeros unstored
    ([((1,), F(1, 2))], [1.0], [2.0], (F(1, 2), 1)),   # x / 2
])
def test_exact_bernstein_bounds_by_hand(terms, lo, hi, want):
    got = exact_bernstein_bounds([(e, F(c)) for e, c in terms], lo, hi)
    assert (F(int(got[0].p), int(got[0].q)), F(int(got[1].p), int(got[1].q))) == \
        (F(want[0]), F(want[1]))


def test_exact_bernstein_bounds_of_the_zero_polynomial():
    lo, hi = exact_bernstein_bounds([], [0.0], [1.0])
    assert lo == 0 and hi == 0


# A leading coefficient that moves with the gain: p = (1 + k1) s^2 + k2 s + k2.
LEAD = ParametricFamily(["1", "0", "0"], ["1", "0", "0"], ["0", "1", "1"])
#            k1 cell       k2 cell     lead range   centre member           verdict
LEAD_CELLS = [((-0.5, 1.0), (1.0, 2.0)),     # [0.5, 2]  1.25 s^2+1.5 s+1.5  stable
              ((-3.0, -2.0), (-2.0, -1.0)),  # [-2, -1]  -(1.5 s^2+1.5 s+1.5) stable
              ((-1.0, 1.0), (1.0, 2.0)),     # [0, 2]    can vanish
              ((-2.0, -1.0), (-2.0, -1.0)),  # [-1, 0]   can vanish
              ((-1.5, 1.0), (1.0, 2.0)),     # [-0.5, 2] changes sign
              ((0.0, 1.0), (-2.0, 1.0)),     # [1, 2]    centre k2 = -0.5: unstable
              ((-0.5, 1.0), (1.0, 2.0))]     # the first cell again, after the failures
LEAD_DEGREE = [True, True, False, False, False, True, True]
LEAD_CENTRE = [True, True, True, True, True, False, True]


def _lead_boxes():
    cells = np.array([[*a, *b] for a, b in LEAD_CELLS])
    return E.full_boxes(LEAD, cells)


def test_degree_and_centre_conditions_by_hand():
    vlo, vhi = _lead_boxes()
    assert E._degree_ok(LEAD, vlo, vhi).tolist() == LEAD_DEGREE
    assert E._centre_ok(LEAD, vlo, vhi).tolist() == LEAD_CENTRE
    both = [a and b for a, b in zip(LEAD_DEGREE, LEAD_CENTRE, strict=True)]
    assert exact_centre_and_degree(LEAD, vlo, vhi).tolist() == both


# p = s^2 + k1 s + (1 - k1) + q s: Hurwitz iff 0 < k1 + q and k1 < 1 (so a bounded band)
BAND = ParametricFamily(["1", "q", "1"], ["0", "1", "-1"], params={"q": (0.0, 0.1)})


@pytest.mark.parametrize("cell, centre_stable", [
    ((0.4, 0.6), True),        # centre k1 = 0.5, q = 0.05
    ((-0.5, 1.3), True),       # centre 0.4: both corners unstable
    ((0.9, 1.5), False),       # centre 1.2 > 1
    ((-0.6, 0.2), False),      # centre -0.2: k1 + q < 0
    ((0.5, 1.45), True),       # centre 0.975, while 1.5 * (lo + hi) or the sum is not
])
def test_the_centre_member_is_the_cell_centre(cell, centre_stable):
    vlo, vhi = E.full_boxes(BAND, np.array([[*cell, 0.0, 0.0]]))
    assert vlo.tolist() == [[cell[0], 0.0, 0.0]] and vhi.tolist() == [[cell[1], 0.0, 0.1]]
    assert E._centre_ok(BAND, vlo, vhi)[0] == centre_stable
    assert exact_centre_and_degree(BAND, vlo, vhi)[0] == centre_stable


# --------------------------------------------------------------------- boxes and codes
def test_full_boxes_put_cells_then_the_parameter_box():
    fam = ParametricFamily(["1", "a", "b"], ["0", "0", "1"], ["0", "1", "0"],
                           params={"a": (1.0, 2.0), "b": (3.0, 5.0)})
    zlo, zhi = E.full_boxes(fam, [[0.1, 0.2, 0.3, 0.4], [-1.0, 1.0, -2.0, 2.0]])
    assert zlo.tolist() == [[0.1, 0.3, 1.0, 3.0], [-1.0, -2.0, 1.0, 3.0]]
    assert zhi.tolist() == [[0.2, 0.4, 2.0, 5.0], [1.0, 2.0, 2.0, 5.0]]


def test_replay_boxes_by_hand():
    """Byte 2 * dim + half: dim 0 = w in [0, W], then k1, k2, q; half 1 = upper half."""
    vlo = np.array([[0.0, 0.0, 0.0], [10.0, 20.0, 30.0]])
    vhi = np.array([[1.0, 2.0, 4.0], [11.0, 22.0, 34.0]])
    W = np.array([8.0, 16.0])
    code = np.zeros((4, E.MAX_CODE), np.uint8)
    code[0, :4] = [0, 3, 4, 7]        # w lower, k1 upper, k2 lower, q upper
    code[1, :3] = [1, 1, 6]           # w upper, upper again, q lower
    code[2, :2] = [5, 5]              # k2 upper twice
    length = np.array([4, 3, 2, 0], np.uint8)
    ids = np.array([0, 0, 1, 1])
    zlo, zhi = E.replay_boxes(vlo, vhi, W, ids, code, length)
    assert zlo.tolist() == [[0, 0.5, 0, 2], [6, 0, 0, 0], [0, 10, 21.5, 30], [0, 10, 20, 30]]
    assert zhi.tolist() == [[4, 1, 1, 4], [8, 1, 2, 2], [16, 11, 22, 34], [16, 11, 22, 34]]


def test_replay_boxes_of_a_complete_tree_tile_the_root_box():
    rng = np.random.default_rng(3)
    vlo, vhi = np.array([[-1.0, 0.5, 2.0]]), np.array([[3.0, 0.75, 2.5]])
    W = np.array([5.0])
    leaves = [()]
    for _ in range(40):
        leaf = leaves.pop(int(rng.integers(len(leaves))))
        d = int(rng.integers(0, 4))
        leaves += [leaf + (2 * d,), leaf + (2 * d + 1,)]
    code = np.zeros((len(leaves), E.MAX_CODE), np.uint8)
    for i, c in enumerate(leaves):
        code[i, :len(c)] = c
    length = np.array([len(c) for c in leaves], np.uint8)
    zlo, zhi = E.replay_boxes(vlo, vhi, W, np.zeros(len(leaves), int), code, length)
    vol = np.prod(zhi - zlo, axis=1)
    assert vol.sum() == pytest.approx(5.0 * 4.0 * 0.25 * 0.5, rel=1e-12)
    # every box lies inside the root box and random points fall in exactly one box
    assert np.all(zlo >= [0, -1, 0.5, 2]) and np.all(zhi <= [5, 3, 0.75, 2.5])
    pts = np.array([0, -1, 0.5, 2]) + rng.random((300, 4)) * np.array([5, 4, 0.25, 0.5])
    inside = np.all((pts[:, None] >= zlo[None]) & (pts[:, None] < zhi[None]), axis=2)
    assert np.all(inside.sum(axis=1) == 1)


def _cert(cells, codes, cutoff=1.0, direction=1.0):
    """Certificate of ``cells`` with boxes ``codes`` = [(cell, code tuple)]."""
    code = np.zeros((len(codes), E.MAX_CODE), np.uint8)
    for i, (_, c) in enumerate(codes):
        code[i, :len(c)] = c
    n = len(codes)
    d = np.broadcast_to(np.asarray(direction, complex), (n,)).copy()
    cut = np.broadcast_to(np.asarray(cutoff, float), (len(cells),)).copy()
    return E.CellCertificates(
        np.asarray(cells, float), cut, np.array([c for c, _ in codes], dtype=int), code,
        np.array([len(c) for _, c in codes], np.uint8), d, np.ones(n))


def test_cover_check_is_per_cell():
    cells = [[0, 1, 0, 1]] * 3
    good = [(0, (0,)), (0, (1,))]
    # cell 1 is complete but interleaved with cell 2's boxes; cell 2 lacks a quarter
    cert = _cert(cells, good + [(2, (0,)), (1, (1, 2)), (2, (1, 2)), (1, (0,)), (1, (1, 3))])
    assert E.cover_is_complete(cert).tolist() == [True, True, False]
    # a cell without boxes is never complete; the empty tree (length 0) covers the root
    cert = _cert(cells, good + [(2, ())])
    assert E.cover_is_complete(cert).tolist() == [True, False, True]
    empty = _cert(cells, [])
    assert E.cover_is_complete(empty).tolist() == [False, False, False]


@pytest.mark.parametrize("codes, complete", [
    (((),), True),                               # the root itself
    (((), ()), False),                           # the root twice (Kraft sum 2)
    (((), (0,)), False),                         # the root and one of its halves
    (((0,), (1,), (1,)), False),                 # Kraft sum 3/2
    (((0, 0), (0, 1), (1,), (0,)), False),       # a box and both its halves
    (((0, 2), (0, 3), (1, 2)), False),           # a quarter missing (Kraft 3/4)
    (((0, 2), (0, 3), (1, 2), (1, 3)), True),
    (((0, 2), (0, 3), (1, 2), (1, 5)), False),   # halves of dims 1 and 2
    (((1,), (0, 2), (0, 3)), True),              # order of rows does not matter
    (((0,) * 55 + (0,), (0,) * 55 + (1,)) + tuple((0,) * i + (1,) for i in range(55)),
     True),                                      # a branch at the longest code
])
def test_cover_check_more_trees(codes, complete):
    cert = _cert([[0, 1, 0, 1]], [(0, c) for c in codes])
    assert bool(E.cover_is_complete(cert)[0]) is complete


def test_cover_check_refuses_codes_longer_than_stored():
    cert = _cert([[0, 1, 0, 1]], [(0, (0,)), (0, (1,))])
    long = dataclasses.replace(cert, length=np.array([61, 1], np.uint8))
    assert not E.cover_is_complete(long)[0]


# ------------------------------------------------- verify_cells logic (a scripted oracle)
# p = s^2 + s + 1 + k1: every member of the cells below is Hurwitz (degree and centre pass)
SIMPLE = ParametricFamily(["1", "1", "1"], ["0", "0", "1"])
FOUR = [(0, 0), (0, 1), (1, 0), (1, 1)]   # w quarters of [0, 4]: [0,1], [1,2], [2,3], [3,4]


class Scripted:
    """An oracle whose answers are looked up from each box's position (cell, w quarter),
    so a box given to it that is not the one the code names gets another answer."""

    name = "scripted"

    def __init__(self, lb, mag=None, mod=None, rig=None, rig_mod=None, W=3.5, chunk=60_000):
        self.family = SIMPLE
        self.chunk = chunk
        self.lb = np.asarray(lb, float)
        self.mag = np.ones_like(self.lb) if mag is None else np.asarray(mag, float)
        self.mod = mod
        self.rig = self.lb > 0 if rig is None else np.asarray(rig, bool)
        self.rig_mod = rig_mod
        self.W = W

    @staticmethod
    def _key(zlo, zhi):
        assert np.all(zhi[:, 0] - zlo[:, 0] == 1.0)
        return (zlo[:, 1] // 10).astype(int), zlo[:, 0].astype(int)

    def prepare(self, zlo, zhi):
        return {"key": self._key(zlo, zhi)}

    def bound(self, d, ctx, idx):
        assert np.allclose(np.abs(d), 1.0)
        c, q = ctx["key"][0][idx], ctx["key"][1][idx]
        z = np.zeros(idx.size)
        return self.lb[c, q], self.mag[c, q], z, z

    def modulus(self, ctx):
        return None if self.mod is None else np.asarray(self.mod, float)[ctx["key"]]

    def cutoff(self, zlo, zhi):
        return np.full(zlo.shape[0], self.W)

    def rigorous_bound(self, d, zlo, zhi):
        return self.rig[self._key(zlo, zhi)]

    def rigorous_modulus(self, zlo, zhi):
        if self.rig_mod is None:
            return np.zeros(zlo.shape[0], bool)
        return np.asarray(self.rig_mod, bool)[self._key(zlo, zhi)]

    def rigorous_cutoff_ok(self, W, zlo, zhi):
        return np.asarray(W) > self.W


def _two_cells(direction=1j, cutoff=4.0):
    codes = [(c, q) for c in (0, 1) for q in FOUR]
    return _cert([[0, 1, 0, 0], [10, 11, 0, 0]], codes, cutoff, direction)


def _check(orc, cert):
    return E.verify_cells(orc, cert).tolist(), E.verify_cells(orc, cert, rigorous=True).tolist()


def test_verify_accepts_only_margins_above_the_guard_times_magnitude():
    ok = np.full((2, 4), 1.0)
    assert _check(Scripted(ok), _two_cells()) == ([True, True], [True, True])
    for bad, mag in ((GUARD, 1.0), (0.5 * GUARD, 1.0), (0.0, 1.0), (-1.0, 1.0),
                     (1e-6, 1e6), (2e-11, 1.0)):
        lb, m = ok.copy(), np.ones((2, 4))
        lb[1, 2], m[1, 2] = bad, mag
        rig = np.ones((2, 4), bool)
        assert E.verify_cells(Scripted(lb, m, rig=rig), _two_cells()).tolist() == \
            [True, bad > GUARD * mag], (bad, mag)
    lb = ok.copy()
    lb[0, 3] = -1.0
    assert _check(Scripted(lb), _two_cells()) == ([False, True], [False, True])


def test_verify_rouche_boxes_need_a_modulus_above_the_guard():
    lb = np.full((2, 4), -1.0)                      # no direction would do
    mod = np.full((2, 4), 1.0)
    cert = _two_cells(direction=0.0)
    rig_mod = np.ones((2, 4), bool)
    assert _check(Scripted(lb, mod=mod, rig_mod=rig_mod), cert) == ([True, True], [True, True])
    for bad in (GUARD, 0.0, -0.5):
        m, r = mod.copy(), rig_mod.copy()
        m[0, 1], r[0, 1] = bad, False
        assert _check(Scripted(lb, mod=m, rig_mod=r), cert) == ([False, True], [False, True])
    # an oracle without a Rouche test proves nothing with direction 0
    assert _check(Scripted(lb), cert) == ([False, False], [False, False])
    # a mixture: direction boxes use the bound, zero-direction boxes the modulus
    d = np.tile([1.0, 0.0, 1.0, 0.0], 2).astype(complex)
    mixed = dataclasses.replace(cert, direction=d)
    lb2 = np.tile([1.0, -1.0, 1.0, -1.0], (2, 1))
    mod2 = np.tile([-1.0, 1.0, -1.0, 1.0], (2, 1))
    assert _check(Scripted(lb2, mod=mod2, rig_mod=mod2 > 0), mixed) == \
        ([True, True], [True, True])
    lb2[1, 2] = -1.0
    assert _check(Scripted(lb2, mod=mod2, rig_mod=mod2 > 0), mixed) == \
        ([True, False], [True, False])


def test_verify_rigorous_bound_decides_in_rigorous_mode():
    lb = np.full((2, 4), 1.0)
    rig = np.ones((2, 4), bool)
    rig[1, 0] = False                          # the float bound passes, the balls do not
    assert _check(Scripted(lb, rig=rig), _two_cells()) == ([True, True], [True, False])
    lb[0, 0] = -1.0                           # and the other way round
    rig = np.ones((2, 4), bool)
    assert _check(Scripted(lb, rig=rig), _two_cells()) == ([False, True], [True, True])


def test_verify_checks_the_stored_cutoff():
    lb = np.full((2, 4), 1.0)
    assert _check(Scripted(lb, W=4.0), _two_cells()) == ([True, True], [False, False])
    assert _check(Scripted(lb, W=4.5), _two_cells()) == ([False, False], [False, False])


def test_verify_in_chunks_and_with_the_cover():
    lb = np.full((2, 4), 1.0)
    lb[1, 3] = -1.0
    for chunk in (1, 3, 5, 8):
        assert _check(Scripted(lb, chunk=chunk), _two_cells()) == ([True, False], [True, False])
    lb[1, 3] = 1.0
    codes = [(c, q) for c in (0, 1) for q in FOUR if (c, q) != (1, FOUR[1])]
    drop = _cert([[0, 1, 0, 0], [10, 11, 0, 0]], codes, 4.0, 1j)
    assert _check(Scripted(lb), drop) == ([True, False], [True, False])


def test_verify_in_two_processes_keeps_the_rigorous_mode():
    codes = [(c, q) for c in range(4) for q in FOUR]
    cert = _cert([[10 * c, 10 * c + 1, 0, 0] for c in range(4)], codes, 4.0, 1j)
    lb = np.full((4, 4), 1.0)
    rig = np.ones((4, 4), bool)
    rig[3, 1] = False
    orc = Scripted(lb, rig=rig)
    assert E.verify_cells(orc, cert, jobs=2).tolist() == [True] * 4
    assert E.verify_cells(orc, cert, rigorous=True, jobs=2).tolist() == [True] * 3 + [False]
    lb[0, 0] = 0.0
    assert E.verify_cells(Scripted(lb, rig=rig), cert, jobs=2).tolist() == [False] + [True] * 3


def test_verify_checks_degree_and_centre_of_every_cell():
    """p = s^2 + s + 1 + k1 is unstable for k1 < -1: a cell there fails (zero exclusion is
    scripted to hold), as does one whose leading coefficient could vanish."""
    lb = np.full((2, 4), 1.0)
    cert = dataclasses.replace(_two_cells(), cells=np.array([[-3.0, -2.0, 0, 0],
                                                             [10, 11, 0, 0]]))
    assert _check(Scripted(lb), cert) == ([False, True], [False, True])
    assert E.verify_cells(Scripted(lb), _two_cells().select([])).size == 0


# ------------------------------------------------------------------ Bernstein oracle
# p = -s^2 + s + q + k1 - k2; with d = (1 - j)/sqrt(2):
# Re(conj(d) p(jw)) = (w^2 - w + q + k1 - k2) / sqrt(2), whose smallest Bernstein
# coefficient on [0, 1] x box is (-1/2 + q_lo + k1_lo - k2_hi)/sqrt(2) (w^2 - w has
# Bernstein coefficients 0, -1/2, 0; the rest is affine).
SHIFT = ParametricFamily(["-1", "1", "q"], ["0", "0", "1"], ["0", "0", "-1"],
                         params={"q": (0.5, 1.0)})
D = np.array([(1 - 1j) / np.sqrt(2)])
DELTA = 2.0 ** -30


def _shift_box(k1_lo, w=(0.0, 1.0), q=(0.5, 1.0)):
    return (np.array([[w[0], k1_lo, 0.0, q[0]]]), np.array([[w[1], 1.0, 0.25, q[1]]]))


@pytest.mark.parametrize("delta", [DELTA, -DELTA, 0.0, 0.125, -0.125])
def test_bernstein_bound_is_the_hand_computed_coefficient(delta):
    orc = BernsteinOracle(SHIFT)
    zlo, zhi = _shift_box(0.25 + delta)
    lb, mag, _, _ = orc.bound(D, orc.prepare(zlo, zhi), np.array([0]))
    assert lb[0] == pytest.approx(delta / np.sqrt(2), abs=1e-15)
    # mag bounds the sum of the magnitudes of the terms (w^2, w, q, k1, k2), at the worst
    # vertex w = 1, q = 1, k1 = 1, k2 = 1/4
    assert mag[0] >= 4.25 / np.sqrt(2) * (1 - 1e-12)
    assert orc.rigorous_bound(D, zlo, zhi)[0] == (delta > 0)
    # with q_lo lowered by 1/4 + 2 DELTA the true minimum (at w = 1/2) is delta - 2 DELTA,
    # negative for delta <= DELTA, and the smallest coefficient is negative for all
    zlo2, zhi2 = _shift_box(0.25 + delta, q=(0.25 - 2 * DELTA, 1.0))
    assert not orc.rigorous_bound(D, zlo2, zhi2)[0]
    lb2, _, _, _ = orc.bound(D, orc.prepare(zlo2, zhi2), np.array([0]))
    assert lb2[0] == pytest.approx((delta - 0.25 - 2 * DELTA) / np.sqrt(2), abs=1e-15)


def test_bernstein_bound_on_half_the_frequency_range():
    """On w in [0, 1/2], w^2 - w = u^2/4 - u/2 has Bernstein coefficients 0, -1/4, -1/4."""
    orc = BernsteinOracle(SHIFT)
    for delta in (DELTA, -DELTA):
        zlo, zhi = _shift_box(0.0 + delta, w=(0.0, 0.5))
        lb, _, _, _ = orc.bound(D, orc.prepare(zlo, zhi), np.array([0]))
        assert lb[0] == pytest.approx(delta / np.sqrt(2), abs=1e-15)
        assert orc.rigorous_bound(D, zlo, zhi)[0] == (delta > 0)
    # in the direction d = 1: Re p(jw) = w^2 + q + k1 - k2 >= q_lo + k1_lo - 1/4
    one = np.array([1.0 + 0j])
    zlo, zhi = _shift_box(-0.25 + DELTA, w=(0.0, 0.5))
    lb, _, _, _ = orc.bound(one, orc.prepare(zlo, zhi), np.array([0]))
    assert lb[0] == pytest.approx(0.5 + DELTA - 0.25 - 0.25, abs=1e-15)
    assert orc.rigorous_bound(one, zlo, zhi)[0]
    zlo[0, 1] = -0.25 - DELTA
    assert not orc.rigorous_bound(one, zlo, zhi)[0]


def _bernstein_eval(b, u):
    """Evaluate a 1-d Bernstein form at u (independent of the code under test)."""
    from math import comb
    n = b.shape[-1] - 1
    return sum(b[..., i] * comb(n, i) * u**i * (1 - u) ** (n - i) for i in range(n + 1))


def test_bernstein_transform_reproduces_the_polynomial(monkeypatch):
    """The Bernstein form of p on a box evaluates to p (a complete check of every
    coefficient), and the |terms| transform bounds sum |c_e x^e| on the box."""
    import robustyaw.analyses.bernstein as bern

    monkeypatch.setattr(bern, "_BC", {})     # rebuild the cached conversion matrices
    rng = np.random.default_rng(11)
    for n0, n1 in ((0, 3), (2, 1), (4, 2), (1, 1)):
        K = 5
        c = rng.normal(size=(K, n0 + 1, n1 + 1))
        lo = rng.uniform(-2, 1, (K, 2))
        hi = lo + rng.uniform(0.1, 2, (K, 2))
        b = bernstein_transform(c, lo, hi)
        babs = bernstein_transform(c, lo, hi, absolute=True)
        for _ in range(20):
            u = rng.random((K, 2))
            x = lo + u * (hi - lo)
            p = sum(c[:, i, j] * x[:, 0] ** i * x[:, 1] ** j
                    for i in range(n0 + 1) for j in range(n1 + 1))
            pa = sum(np.abs(c[:, i, j] * x[:, 0] ** i * x[:, 1] ** j)
                     for i in range(n0 + 1) for j in range(n1 + 1))
            inner = np.stack([_bernstein_eval(b[:, i, :], u[:, 1]) for i in range(n0 + 1)],
                             axis=1) if n0 else b[:, 0, :]
            val = _bernstein_eval(inner, u[:, 0]) if n0 else _bernstein_eval(inner, u[:, 1])
            assert np.allclose(val, p, atol=1e-10)
            assert np.all(babs.reshape(K, -1).max(axis=1) >= pa * (1 - 1e-12))
            assert np.all(b.reshape(K, -1).min(axis=1) <= p + 1e-12)


# --------------------------------------------------------------------------- cut-offs
# p = s^2 + k1 s + 4, k1 in [-1, 1]: the member k1 = 0 has p(2j) = 0, and the even part
# 4 - w^2 bounds the cut-off at exactly 2 (m = 1, (4 / 1)^(1/2)).
CUT = ParametricFamily(["1", "0", "4"], ["0", "1", "0"])
NEG = ParametricFamily(["-1", "0", "-4"], ["0", "-1", "0"])   # the same roots, sign -1
# p = s^4 + 3 s^2 + k1 s + 2: even part 2 - 3 w^2 + w^4 = (w^2 - 1)(w^2 - 2), m = 2,
# bound max((2 * 3)^(1/2), (2 * 2)^(1/4)) = sqrt(6); odd part k1 w can vanish.
QUART = ParametricFamily(["1", "0", "3", "0", "2"], ["0", "0", "0", "1", "0"])
# p = s^4 + q s^2 + k1 s + 2, q in [0, 3]: the member q = 3, k1 = 0 is (s^2 + 1)(s^2 + 2),
# with axis roots at w = 1 and sqrt(2); the bound is sqrt(6) as for QUART
QZ = ParametricFamily(["1", "0", "q", "0", "2"], ["0", "0", "0", "1", "0"],
                      params={"q": (0.0, 3.0)})
QN = QZ.with_box({"q": (-3.0, 0.0)})
# p = s^3 + k1 s^2 + 2 s + 1: the even part's lead k1 can vanish, the odd part 2 - w^2 gives
# sqrt(2); p = s^3 + 2 s has no even part at all
ODD = ParametricFamily(["1", "0", "2", "1"], ["0", "1", "0", "0"])
NOEVEN = ParametricFamily(["1", "0", "2", "0"])
# p = a s^2 + k1 s + b, parameters listed b first: the member a = 1, b = 9, k1 = 0 has
# roots +-3j, and the bound is (9 / 1)^(1/2) = 3 (needs each parameter's own interval)
TWO = ParametricFamily(["a", "0", "b"], ["0", "1", "0"], params={"b": (4.0, 9.0),
                                                                 "a": (1.0, 2.0)})


def _z0(fam, cell):
    vlo, vhi = E.full_boxes(fam, np.array([cell], float))
    return (np.concatenate([np.zeros((1, 1)), vlo], 1),
            np.concatenate([np.zeros((1, 1)), vhi], 1))


@pytest.mark.parametrize("fam, cell, W", [
    (CUT, [-1, 1, 0, 0], 2.0), (NEG, [-1, 1, 0, 0], 2.0),
    (QUART, [-1, 1, 0, 0], np.sqrt(6.0)),
    (CUT, [1, 2, 0, 0], 0.0),          # odd part k1 w: no zero for w > 0
    (NEG, [1, 2, 0, 0], 0.0),
    (CUT, [-1, 0, 0, 0], 2.0),         # k1 in [-1, 0]: the odd part's lead can vanish
    (CUT, [-1, 0.5, 0, 0], 2.0),
    (QUART, [1, 2, 0, 0], 0.0),        # odd part k1 w (its s^3 term is identically 0)
    (QZ, [-1, 1, 0, 0], np.sqrt(6.0)), (QN, [-1, 1, 0, 0], np.sqrt(6.0)),
    (ODD, [-1, 1, 0, 0], np.sqrt(2.0)), (NOEVEN, [0, 0, 0, 0], np.sqrt(2.0)),
    (TWO, [-1, 1, 0, 0], 3.0),
])
def test_bernstein_cutoff_by_hand_and_in_balls(fam, cell, W):
    orc = BernsteinOracle(fam)
    z0lo, z0hi = _z0(fam, cell)
    assert orc.cutoff(z0lo, z0hi)[0] == pytest.approx(W, rel=1e-14, abs=0)
    up = W * (1 + 1e-9) if W else 0.0
    assert orc.rigorous_cutoff_ok(np.array([up]), z0lo, z0hi)[0]
    if W:
        assert not orc.rigorous_cutoff_ok(np.array([W * (1 - 1e-9)]), z0lo, z0hi)[0]
        assert not orc.rigorous_cutoff_ok(np.array([0.5 * W]), z0lo, z0hi)[0]


@pytest.mark.parametrize("fam, cell, member, root", [
    (CUT, [-1, 0, 0, 0], {}, 2.0), (CUT, [-1, 0.5, 0, 0], {}, 2.0),
    (QZ, [-1, 1, 0, 0], {"q": 3.0}, np.sqrt(2.0)),
    (TWO, [-1, 1, 0, 0], {"a": 1.0, "b": 9.0}, 3.0),
])
def test_no_cutoff_below_a_members_axis_root(fam, cell, member, root):
    """The member with gain k1 = 0 (and the given parameters) has p(j root) = 0."""
    c = fam.coefficients(np.array([[member[n] for n in fam.names]]) if fam.names
                         else np.zeros((1, 0)), [[0.0] * fam.n_gains])[0]
    assert abs(np.polyval(c, 1j * root)) < 1e-12
    orc = BernsteinOracle(fam)
    z0lo, z0hi = _z0(fam, cell)
    assert orc.cutoff(z0lo, z0hi)[0] >= root
    assert not orc.rigorous_cutoff_ok(np.array([root * (1 - 1e-6)]), z0lo, z0hi)[0]


def test_a_cutoff_below_an_axis_root_is_rejected():
    """The member k1 = 0 of CUT has p(2j) = 0: no certificate may stop short of w = 2."""
    assert np.roots([1, 0, 4]).imag.max() == pytest.approx(2.0)
    orc = BernsteinOracle(CUT)
    ok, cert = E.certify_cells(orc, [[0.5, 1.0, 0, 0]])
    assert ok[0] and E.verify_cells(orc, cert, rigorous=True)[0]
    assert cert.cutoff[0] > 0
    wide = dataclasses.replace(cert, cells=np.array([[-1.0, 1.0, 0, 0]]))
    assert not E.verify_cells(orc, wide)[0]
    assert not E.verify_cells(orc, wide, rigorous=True)[0]


def test_frequency_cutoff_from_bounds_by_hand():
    # ascending: c0 + c1 s + c2 s^2 + c3 s^3; even part c0 - c2 w^2, odd c1 - c3 w^2
    clo = np.array([[1.0, 2.0, 4.0, 1.0],       # even: (1/4)^(1/2); odd: (2/1)^(1/2)
                    [-9.0, 1.0, -1.0, 1.0],     # even lead [-1, 1] / odd (1/1)^(1/2)
                    [9.0, -1.0, 1.0, 0.0],      # odd: lead c3 = 0 identically -> c1
                    [0.0, 0.0, 0.0, 2.0]])      # only c3: no lower terms
    chi = np.array([[1.0, 2.0, 4.0, 1.0], [-9.0, 1.0, 1.0, 2.0], [9.0, 1.0, 1.0, 0.0],
                    [0.0, 0.0, 0.0, 2.0]])
    got = frequency_cutoff_from_bounds(clo, chi)
    assert got[0] == pytest.approx(0.5)
    assert got[1] == pytest.approx(1.0)
    assert got[2] == pytest.approx(3.0)          # even 9 - w^2 (c1 = k can vanish)
    assert got[3] == 0.0
    # an interval lead that contains 0 on both parts gives no cut-off
    assert np.isinf(frequency_cutoff_from_bounds(np.array([[1.0, -1.0, -1.0, -1.0]]),
                                                 np.array([[1.0, 1.0, 1.0, 1.0]]))[0])


# ------------------------------------------------------------------------ yaw oracle
def _yaw_members(fam, n, rng, corners=True):
    lo, hi = fam.lower, fam.upper
    pts = lo + rng.random((n, 4)) * (hi - lo)
    if corners:
        grid = np.array(np.meshgrid(*[[0, 1]] * 4)).reshape(4, -1).T
        pts = np.concatenate([pts, lo + grid * (hi - lo)])
    return pts


def test_yaw_support_is_the_exact_minimum_over_the_box():
    rng = np.random.default_rng(5)
    cell = (0.3, 1.1, 0.1, 0.6)
    for _ in range(25):
        w = rng.uniform(0.5, 60.0)
        d = np.exp(1j * rng.uniform(0, 2 * np.pi))
        q = YK.make_boxes(np.array([cell]), *YBOX.box)
        fmin, _ = YK.support(np.array([d]), np.array([w]), q)
        # brute force: a grid over every parameter (tau2 fine, the others at their ends,
        # where a linear-fractional minimum sits), then random members
        best = brute_support_min(d, w, cell, np.linspace(*YBOX.box[1], 801))
        scale = np.abs(yaw_p(w, 1.1, 0.6, 0.012, 0.04, 0.6, 3.0)) + w**2
        assert fmin[0] <= best + 1e-12 * scale
        assert best - fmin[0] <= 1e-5 * scale
        m = _yaw_members(YBOX, 200, rng, corners=False)
        kp = rng.uniform(*cell[:2], 200)
        kd = rng.uniform(*cell[2:], 200)
        f = (np.conj(d) * yaw_p(w, kp, kd, *m.T)).real
        assert fmin[0] <= f.min() + 1e-12 * scale


def test_yaw_lipschitz_and_modulus_hold_at_sampled_members():
    rng = np.random.default_rng(9)
    cell = np.array([[-0.5, 1.5, -0.2, 0.9]])
    q = YK.make_boxes(cell, *YBOX.box)
    for wl, wh in ((0.0, 1.0), (2.0, 2.5), (20.0, 40.0), (55.0, 56.0), (80.0, 300.0)):
        l_re, l_im = YK.lipschitz(np.array([wl]), np.array([wh]), q)
        marg = YK.modulus_margin(np.array([wl]), np.array([wh]), q)[0]
        m = _yaw_members(YBOX, 300, rng)
        kp = rng.choice(cell[0, :2], m.shape[0])
        kd = rng.choice(cell[0, 2:], m.shape[0])
        for w in np.concatenate([[wl, wh], rng.uniform(wl, wh, 8)]):
            h = 1e-6 * max(w, 1.0)
            dp = (yaw_p(w + h, kp, kd, *m.T) - yaw_p(w - h, kp, kd, *m.T)) / (2 * h)
            tol = 1e-5 * (np.abs(dp).max() + 1)
            assert np.abs(dp.real).max() <= l_re[0] + tol
            assert np.abs(dp.imag).max() <= l_im[0] + tol
            a = np.abs(yaw_p(w, 0, 0, *m.T))
            g = np.abs(m[:, 3] * (kp + 1j * w * kd))
            with np.errstate(invalid="ignore", divide="ignore"):
                ratio = np.where(a + g > 0, (a - g) / (a + g), 0)
            assert marg <= ratio.min() + 1e-12


def test_yaw_modulus_margin_at_the_resonance():
    """Fixed actuator (tau1 = 0.01, tau2 = 0.02, zeta = 0.1), one gain pair: at the
    resonance u = w tau2 = sqrt(1 - 2 zeta^2) |D| is smallest; the margin over an interval
    around it is exactly (|s^2 D| - |b G|)/(|s^2 D| + |b G|) at its worst corner."""
    t1, t2, z, b, kp, kd = 0.01, 0.02, 0.1, 2.0, 1.0, 0.5
    fam = YawFamily((t1, t1), (t2, t2), (z, z), (b, b))
    q = YK.make_boxes(np.array([[kp, kp, kd, kd]]), *fam.box)
    wr = np.sqrt(1 - 2 * z * z) / t2
    wl, wh = wr - 1.0, wr + 1.0
    marg = YK.modulus_margin(np.array([wl]), np.array([wh]), q)[0]
    # lower bound of |s^2 D| on the interval: wl^2 |1 + j wl t1| min_v |1 - v + 2 j z sqrt v|
    v = 1 - 2 * z * z
    a = wl**2 * np.sqrt(1 + (wl * t1) ** 2) * np.sqrt((1 - v) ** 2 + 4 * z * z * v)
    g = b * np.hypot(kp, wh * kd)
    assert marg == pytest.approx((a - g) / (a + g), rel=1e-12)
    assert marg > 0
    orc = YawOracle(fam)
    zlo = np.array([[wl, kp, kd, t1, t2, z, b]])
    zhi = np.array([[wh, kp, kd, t1, t2, z, b]])
    assert orc.rigorous_modulus(zlo, zhi)[0]
    # a gain with |b G| above that bound is refused by both
    big = b * np.hypot(kp, wh * kd) + 1.01 * (a - g)
    kd2 = np.sqrt((big / b) ** 2 - kp**2) / wh
    q2 = YK.make_boxes(np.array([[kp, kp, kd2, kd2]]), *fam.box)
    assert YK.modulus_margin(np.array([wl]), np.array([wh]), q2)[0] < 0
    zhi[0, 2] = zlo[0, 2] = kd2
    assert not orc.rigorous_modulus(zlo, zhi)[0]


def _axis_member(rng):
    """A yaw member with p(j w0) = 0 (gains solved for from eq. 18)."""
    t1, t2, z, b = YBOX.lower + rng.random(4) * (YBOX.upper - YBOX.lower)
    w0 = rng.uniform(3.0, 40.0)
    q5, q4, q3 = t1 * t2 * t2, t2 * t2 + 2 * z * t1 * t2, t1 + 2 * z * t2
    kp = -(q4 * w0**4 - w0**2) / b
    kd = -(q5 * w0**4 - q3 * w0**2) / b
    assert abs(yaw_p(w0, kp, kd, t1, t2, z, b)) < 1e-9 * w0**2
    return w0, np.array([kp, kd, t1, t2, z, b])


def test_yaw_boxes_around_an_axis_root_are_never_proven():
    rng = np.random.default_rng(2)
    orc = YawOracle(YBOX)
    for _ in range(30):
        w0, m = _axis_member(rng)
        r = rng.uniform(1e-6, 0.05, 7) * np.abs(np.concatenate([[w0], m]))
        zlo = np.concatenate([[w0], m]) - r * rng.random(7)
        zhi = zlo + r
        zlo = np.maximum(zlo, np.concatenate([[0.0], [-np.inf] * 2, YBOX.lower]))
        zhi = np.minimum(zhi, np.concatenate([[np.inf] * 3, YBOX.upper]))
        zlo, zhi = zlo[None], zhi[None]
        ctx = orc.prepare(zlo, zhi)
        assert not orc.rigorous_modulus(zlo, zhi)[0]
        assert not orc.modulus(ctx)[0] > 0
        for phase in np.linspace(0, 2 * np.pi, 9)[:-1]:
            d = np.array([np.exp(1j * phase)])
            lb, mag, _, _ = orc.bound(d, ctx, np.array([0]))
            assert not lb[0] > GUARD * mag[0]
            assert not orc.rigorous_bound(d, zlo, zhi)[0]


def test_yaw_float_and_ball_bounds_agree_away_from_zero():
    """The float kernel and the arb re-implementation decide alike wherever the float
    margin is not within rounding of 0; the float lower bound never exceeds sampled
    values of Re(conj(d) p) on the box."""
    rng = np.random.default_rng(4)
    orc = YawOracle(YBOX)
    n = 120
    w0 = rng.uniform(0, 80, n)
    zlo = np.concatenate([w0[:, None], rng.uniform(-0.5, 1.5, (n, 1)),
                          rng.uniform(-0.2, 0.8, (n, 1)),
                          YBOX.lower + rng.random((n, 4)) * (YBOX.upper - YBOX.lower) * 0.8],
                         axis=1)
    width = rng.uniform(0.001, 1.0, (n, 7)) * np.concatenate(
        [[6.0, 1.0, 0.5], (YBOX.upper - YBOX.lower) * 0.25])
    zhi = zlo + width
    ctx = orc.prepare(zlo, zhi)
    d = orc.image(0.5 * (zlo[:, 0] + zhi[:, 0]), 0.5 * (zlo[:, 1:] + zhi[:, 1:]))
    d = d / np.abs(d)
    idx = np.arange(n)
    lb, mag, _, _ = orc.bound(d, ctx, idx)
    rig = orc.rigorous_bound(d, zlo, zhi)
    clear = np.abs(lb) > 1e-9 * mag
    assert (rig[clear] == (lb[clear] > 0)).all()
    assert rig.any() and (~rig).any()
    mm = orc.modulus(ctx)
    rmod = orc.rigorous_modulus(zlo, zhi)
    assert (rmod[np.abs(mm) > 1e-9] == (mm[np.abs(mm) > 1e-9] > 0)).all()
    for r in range(n):
        u = rng.random((64, 7))
        u[:8] = np.round(u[:8])
        pts = zlo[r] + u * (zhi[r] - zlo[r])
        f = (np.conj(d[r]) * yaw_p(pts[:, 0], *pts[:, 1:].T)).real
        assert lb[r] <= f.min() + 1e-12 * mag[r]
        # the magnitude bound covers every term of Re(conj(d) p)
        assert mag[r] >= np.abs(f).max() * (1 - 1e-12)


def test_yaw_cutoff_by_hand_and_in_balls():
    """Fixed actuator and gains: even part q4 w^4 - w^2 + b Kp, odd part q5 w^4 - q3 w^2 +
    b Kd; the cut-off is min over parts of max over lower terms (2 |c_k| / c_4)^(1/(4-k))."""
    t1, t2, z, b, kp, kd = 0.01, 0.02, 0.3, 2.0, 1.5, 0.4
    fam = YawFamily((t1, t1), (t2, t2), (z, z), (b, b))
    q5, q4, q3 = t1 * t2 * t2, t2 * t2 + 2 * z * t1 * t2, t1 + 2 * z * t2
    w_even = max((2 / q4) ** 0.5, (2 * b * kp / q4) ** 0.25)
    w_odd = max((2 * q3 / q5) ** 0.5, (2 * b * kd / q5) ** 0.25)
    W = min(w_even, w_odd)
    orc = YawOracle(fam)
    zlo = np.array([[0.0, kp, kd, t1, t2, z, b]])
    zhi = zlo.copy()
    assert orc.cutoff(zlo, zhi)[0] == pytest.approx(W, rel=1e-13)
    assert orc.rigorous_cutoff_ok(np.array([W * (1 + 1e-9)]), zlo, zhi)[0]
    assert not orc.rigorous_cutoff_ok(np.array([W * (1 - 1e-9)]), zlo, zhi)[0]
    # negative gains: magnitudes count
    zlo[0, 1:3] = zhi[0, 1:3] = -kp, -kd
    assert orc.cutoff(zlo, zhi)[0] == pytest.approx(W, rel=1e-13)
    assert not orc.rigorous_cutoff_ok(np.array([W * (1 - 1e-9)]), zlo, zhi)[0]
    # the even and odd parts' largest real roots lie below the cut-off (explicit roots)
    re = np.roots([q4, 0, -1, 0, b * kp])
    ro = np.roots([q5, 0, -q3, 0, b * kd])
    top = min(np.abs(re[np.abs(re.imag) < 1e-9].real).max(initial=0),
              np.abs(ro[np.abs(ro.imag) < 1e-9].real).max(initial=0))
    assert top <= W


def test_yaw_cutoff_over_a_box_uses_the_worst_corner():
    """Over a box the bound is the degenerate-box bound at the worst corner: q4, q5 at
    their lower ends, q3 and |b Kp|, |b Kd| at their upper ends."""
    orc = YawOracle(YBOX)
    cell = [-2.0, 1.0, 0.2, 0.5]
    vlo, vhi = E.full_boxes(YBOX, np.array([cell]))
    z0lo = np.concatenate([[[0.0]], vlo], 1)
    z0hi = np.concatenate([[[0.0]], vhi], 1)
    W = orc.cutoff(z0lo, z0hi)[0]
    (t1l, t1h), (t2l, t2h), (zl, zh), (_, bh) = YBOX.box
    q5l, q4l = t1l * t2l**2, t2l**2 + 2 * zl * t1l * t2l
    q3h = t1h + 2 * zh * t2h
    w_even = max((2 / q4l) ** 0.5, (2 * bh * 2.0 / q4l) ** 0.25)
    w_odd = max((2 * q3h / q5l) ** 0.5, (2 * bh * 0.5 / q5l) ** 0.25)
    assert W == pytest.approx(min(w_even, w_odd), rel=1e-13)
    assert orc.rigorous_cutoff_ok(np.array([W * (1 + 1e-9)]), z0lo, z0hi)[0]
    assert not orc.rigorous_cutoff_ok(np.array([W * (1 - 1e-9)]), z0lo, z0hi)[0]


def test_yaw_engine_certificate_round_trip_and_tampering():
    """A small yaw cell: certified, re-verified, and rejected once its Kd range is moved
    onto the stability boundary of one member (explicit axis root)."""
    rng = np.random.default_rng(8)
    orc = YawOracle(YBOX)
    ok, cert = E.certify_cells(orc, [[0.5, 0.55, 0.3, 0.32]])
    assert ok[0]
    assert E.verify_cells(orc, cert)[0] and E.verify_cells(orc, cert, rigorous=True)[0]
    w0, m = _axis_member(rng)
    kp, kd = m[:2]
    fam = YBOX.with_box({n: (min(lo, v), max(hi, v)) for n, (lo, hi), v in
                         zip(YBOX.names, YBOX.box, m[2:], strict=True)})
    bad = dataclasses.replace(cert, cells=np.array([[kp - 0.01, kp + 0.01,
                                                     kd - 0.001, kd + 0.001]]))
    o2 = YawOracle(fam)
    assert not E.verify_cells(o2, bad)[0]
    assert not E.verify_cells(o2, bad, rigorous=True)[0]
