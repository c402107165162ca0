"""Vertex and edge tests for polytopes of polynomials.

A polytope of polynomials is the convex hull of vertex polynomials P_1 ... P_N (of one
degree n, highest power first); an affine family

    p(s, q) = p_nominal(s) + sum_i q_i P_i(s),   q in a box,

is such a polytope, with the images of the box corners as vertices
(:func:`polytope_from_affine`).

* Edge theorem (Bartlett, Hollot & Lin 1988): if the degree is invariant, the polytope
  is Hurwitz stable if and only if every exposed edge is. Testing every pair of vertices
  (``edges=None``) is exact too: each such segment lies inside the polytope and the
  exposed edges are among them.
* Each edge is tested exactly, without gridding, by Bialas' eigenvalue criterion
  (Bialas 1985): with both endpoints Hurwitz, the segment (1 - lam) P_a + lam P_b is
  Hurwitz for all lam in [0, 1] iff ``H(P_a)^{-1} H(P_b)`` has no real non-positive
  eigenvalue, ``H`` the n x n Hurwitz matrix. An eigenvalue mu <= 0 gives
  ``lam = 1 / (1 - mu)`` in (0, 1) with ``det H(p_lam) = 0``; since every Hurwitz
  polynomial has positive Hurwitz determinants, that member is not Hurwitz: a witness.
* Vertices alone do not prove a polytope stable. :func:`vertex_test` certifies only
  when a theorem makes vertices sufficient: a single member, or a segment whose
  direction P_b - P_a has the form s^t (a s + b) P(s) with P even or odd (vertex lemma,
  Bhattacharyya, Chapellat & Keel 1995, ch. 2; convex directions, Rantzer 1992).

References
----------
A. C. Bartlett, C. V. Hollot, H. Lin, "Root locations of an entire polytope of
polynomials: it suffices to check the edges", Math. Control Signals Systems 1, 61-71, 1988.
S. Bialas, "A necessary and sufficient condition for the stability of convex combinations
of stable polynomials or matrices", Bull. Polish Acad. Sci. Tech. Sci. 33, 473-480, 1985.
A. Rantzer, "Stability conditions for polytopes of polynomials", IEEE Trans. Automat.
Control 37(1), 79-89, 1992.
S. P. Bhattacharyya, H. Chapellat, L. H. Keel, *Robust Control: The Parametric
Approach*, Prentice Hall, 1995, ch. 2 and 6.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from robustyaw.analyses.kharitonov import coefficient_dict, trimmed_roots
from robustyaw.analyses.polynomials import hurwitz_stable, roots
from robustyaw.analyses.results import RobustnessResult, Verdict
from robustyaw.errors import PolynomialError
from robustyaw.validation import coefficients as _coefficients

__all__ = [
    "AffinePolytope",
    "polytope_from_affine",
    "hurwitz_matrix",
    "segment_crossings",
    "vertex_lemma_applies",
    "vertex_test",
    "edge_test",
]

VERTEX_THEOREM = "vertex test"
EDGE_THEOREM = "Edge theorem (Bartlett, Hollot & Lin 1988) with Bialas' segment test (1985)"


@dataclass(frozen=True)
class AffinePolytope:
    """Vertices and box edges of an affine polynomial family over a parameter box.

    Attributes
    ----------
    vertices : numpy.ndarray, shape (2**m, n + 1)
        Vertex polynomials (highest power first), one per box corner.
    edges : numpy.ndarray of int, shape (m * 2**(m - 1), 2)
        Pairs of vertex indices whose corners differ in one parameter.
    corners : numpy.ndarray, shape (2**m, m)
        The parameter vector q of each vertex.
    """

    vertices: np.ndarray
    edges: np.ndarray
    corners: np.ndarray


def polytope_from_affine(p_nominal, directions, box) -> AffinePolytope:
    """Vertices and edges of ``p(s, q) = p_nominal + sum_i q_i directions[i]``, q in ``box``.

    Parameters
    ----------
    p_nominal : array_like, shape (n + 1,)
        Highest power first.
    directions : array_like, shape (m, n + 1)
        One polynomial per parameter (same length as ``p_nominal``).
    box : array_like, shape (m, 2)
        ``(lo, hi)`` for each parameter, ``lo <= hi``.

    Examples
    --------
    >>> P = polytope_from_affine([1, 2, 1], [[0, 1, 0], [0, 0, 1]], [(0, 1), (0, 2)])
    >>> P.vertices.tolist()
    [[1.0, 2.0, 1.0], [1.0, 2.0, 3.0], [1.0, 3.0, 1.0], [1.0, 3.0, 3.0]]
    >>> P.edges.tolist()
    [[0, 2], [1, 3], [0, 1], [2, 3]]
    """
    p0 = _coefficients(p_nominal, "p_nominal")
    d = np.atleast_2d(_coefficients(directions, "directions", allow_batch=True))
    if d.ndim != 2 or d.shape[1] != p0.size:
        raise PolynomialError(
            f"`directions` must have shape (m, {p0.size}) to match `p_nominal`, got {d.shape}"
        )
    b = np.asarray(box, dtype=float)
    if b.shape != (d.shape[0], 2):
        raise PolynomialError(f"`box` must have shape ({d.shape[0]}, 2), got {b.shape}")
    if not np.all(np.isfinite(b)):
        raise PolynomialError("`box` must be finite")
    bad = np.flatnonzero(b[:, 0] > b[:, 1])
    if bad.size:
        i = int(bad[0])
        raise PolynomialError(f"`box[{i}]` is inverted: {b[i, 0]!r} > {b[i, 1]!r}")
    m = d.shape[0]
    bits = np.array(list(itertools.product((0, 1), repeat=m)), dtype=int)  # (2^m, m)
    corners = np.where(bits == 1, b[:, 1], b[:, 0])
    vertices = p0 + corners @ d
    edges = []
    for axis in range(m):
        for i in np.flatnonzero(bits[:, axis] == 0):
            j = i + (1 << (m - 1 - axis))
            edges.append((int(i), int(j)))
    out = [vertices, np.array(edges, dtype=int).reshape(-1, 2), corners]
    for x in out:
        x.setflags(write=False)
    return AffinePolytope(*out)


def hurwitz_matrix(coeffs) -> np.ndarray:
    """The n x n Hurwitz matrix of polynomials of degree n, batched.

    Row 0 holds a_{n-1}, a_{n-3}, ...; row 1 holds a_n, a_{n-2}, ...; and so on
    (``H[i, j] = c[2 j - i + 1]`` with ``c`` highest power first, 0 outside).

    Examples
    --------
    >>> hurwitz_matrix([1.0, 2.0, 3.0, 4.0])     # s^3 + 2 s^2 + 3 s + 4
    array([[2., 4., 0.],
           [1., 3., 0.],
           [0., 2., 4.]])
    """
    c = np.asarray(coeffs, dtype=float)
    n = c.shape[-1] - 1
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    k = 2 * j - i + 1
    valid = (k >= 0) & (k <= n)
    padded = np.concatenate([c, np.zeros(c.shape[:-1] + (1,))], axis=-1)
    H = padded[..., np.where(valid, k, n + 1)]
    return np.where(valid, H, 0.0)


def _balance(pa: np.ndarray, pb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rescale s -> w s (and overall magnitude) per segment; segments map to segments.

    ``det H`` of the rescaled member is a positive multiple of the original one, so the
    critical ``lam`` are unchanged while the Hurwitz matrices are far better conditioned.
    """
    n = pa.shape[-1] - 1
    if n == 0:
        return pa, pb
    mag = np.abs(pa) + np.abs(pb)
    lead, const = mag[..., 0], mag[..., -1]
    with np.errstate(divide="ignore"):
        ratio = const / np.where(lead > 0, lead, 1.0)
        w = np.where((lead > 0) & (const > 0), ratio ** (1.0 / n), 1.0)
    powers = n - np.arange(n + 1)
    scale = w[..., None] ** powers
    qa, qb = pa * scale, pb * scale
    norm = np.max(np.abs(qa) + np.abs(qb), axis=-1, keepdims=True)
    return qa / norm, qb / norm


def segment_crossings(pa, pb, *, imag_tol: float = 1e-7) -> list[np.ndarray]:
    """Values lam in (0, 1) where ``det H((1 - lam) pa + lam pb) = 0`` (Bialas 1985), batched.

    Parameters
    ----------
    pa, pb : array_like, shape (m, n + 1)
        Segment endpoints (each Hurwitz; Bialas' criterion assumes it).
    imag_tol : float
        An eigenvalue ``mu`` of ``H(pa)^{-1} H(pb)`` counts as real when
        ``|Im mu| <= imag_tol * max(1, |mu|)``.

    Returns
    -------
    list of numpy.ndarray
        For each segment, the sorted critical ``lam`` (empty: the segment is Hurwitz).

    Examples
    --------
    >>> # (s+1)^3 to s^3 + 3s^2 + 3s + 9: a2 a1 = a0 at a0 = 9 (the endpoint); none inside
    >>> [c.size for c in segment_crossings([[1, 3, 3, 1]], [[1, 3, 3, 8]])]
    [0]
    """
    pa = np.atleast_2d(np.asarray(pa, dtype=float))
    pb = np.atleast_2d(np.asarray(pb, dtype=float))
    n = pa.shape[-1] - 1
    if n == 0:
        return [np.zeros(0) for _ in range(pa.shape[0])]
    qa, qb = _balance(pa, pb)
    Ha, Hb = hurwitz_matrix(qa), hurwitz_matrix(qb)
    M = np.linalg.solve(Ha, Hb)
    mu = np.linalg.eigvals(M)
    real = np.abs(mu.imag) <= imag_tol * np.maximum(1.0, np.abs(mu))
    cand = real & (mu.real <= 0.0)
    out = [np.zeros(0)] * mu.shape[0]
    for k in np.flatnonzero(cand.any(axis=-1)):
        lam = 1.0 / (1.0 - mu[k].real[cand[k]])
        out[k] = np.unique(lam[(lam > 0.0) & (lam < 1.0)])
    return out


def _is_multiple(x: np.ndarray, y: np.ndarray, tol: float) -> bool:
    """True if x = c * y for some real c (x, y 1-D, y non-zero)."""
    ny = np.linalg.norm(y)
    if ny == 0:
        return np.linalg.norm(x) == 0
    c = np.dot(x, y) / ny**2
    return bool(np.linalg.norm(x - c * y) <= tol * max(np.linalg.norm(x), ny))


def vertex_lemma_applies(direction, *, tol: float = 1e-12) -> bool:
    """Whether a segment direction d = P_b - P_a has the vertex-lemma form.

    The form is ``d(s) = s^t (a s + b) P(s)`` with P even or odd; for it, a segment is
    Hurwitz iff its two endpoints are (vertex lemma, Bhattacharyya, Chapellat & Keel 1995, ch. 2).
    Writing d = E + O (even and odd parts) after removing s^t, the form holds iff
    E = 0, O = 0, O = c s E or E = c s O.

    Examples
    --------
    >>> vertex_lemma_applies([0, 0, 0, 0, 2.0, 3.0])   # 2 s + 3: first order
    True
    >>> vertex_lemma_applies([0, 1.0, 1.0, 1.0])       # s^2 + s + 1
    False
    """
    d = np.trim_zeros(np.asarray(direction, dtype=float), "b")  # divide by s^t
    d = np.trim_zeros(d, "f")
    if d.size == 0:
        return True
    asc = d[::-1]
    even = np.where(np.arange(asc.size) % 2 == 0, asc, 0.0)
    odd = asc - even
    if not even.any() or not odd.any():
        return True
    s_even = np.concatenate([[0.0], even])  # s * E, ascending
    s_odd = np.concatenate([[0.0], odd])
    odd_p = np.concatenate([odd, [0.0]])
    even_p = np.concatenate([even, [0.0]])
    return _is_multiple(odd_p, s_even, tol) or _is_multiple(even_p, s_odd, tol)


def _validate_vertices(vertices) -> np.ndarray:
    v = np.atleast_2d(_coefficients(vertices, "vertices", allow_batch=True))
    if v.ndim != 2:
        raise PolynomialError(f"`vertices` must have shape (n_vert, n + 1), got {v.shape}")
    return v


def _degree_invariant(v: np.ndarray) -> bool:
    lead = v[:, 0]
    return bool(np.all(lead > 0) or np.all(lead < 0))


def _params_at(parameters, i: int, j: int | None = None, lam: float = 0.0) -> dict[str, float]:
    if parameters is None:
        return {}
    q = parameters[i] if j is None else (1 - lam) * parameters[i] + lam * parameters[j]
    return {f"q{k + 1}": float(x) for k, x in enumerate(q)}


def _check_parameters(parameters, n_vert: int):
    if parameters is None:
        return None
    p = np.atleast_2d(np.asarray(parameters, dtype=float))
    if p.shape[0] != n_vert or not np.all(np.isfinite(p)):
        raise PolynomialError(f"`parameters` must be finite with {n_vert} rows, got {p.shape}")
    return p


def _abscissae(polys: np.ndarray) -> np.ndarray:
    """Spectral abscissa per row; batched where the leading coefficient is non-zero."""
    polys = np.asarray(polys, dtype=float)
    out = np.full(polys.shape[0], -np.inf)
    full = polys[:, 0] != 0
    if polys.shape[1] > 1 and full.any():
        out[full] = roots(polys[full]).real.max(axis=-1)
    for i in np.flatnonzero(~full):
        r = trimmed_roots(polys[i])
        out[i] = np.max(r.real) if r.size else -np.inf
    return out


def vertex_test(vertices, *, parameters=None) -> RobustnessResult:
    """Hurwitz test of the vertices of a polytope of polynomials.

    Necessary, not sufficient: ``CERTIFIED_STABLE`` only when a named theorem makes the
    vertices sufficient (one vertex; or two vertices whose difference has the
    vertex-lemma form, see :func:`vertex_lemma_applies`). Otherwise all-stable vertices
    give ``NOT_CERTIFIED`` with ``details["reason"] = "all vertices stable; vertices
    alone do not prove polytope stability"``. An unstable vertex gives
    ``UNSTABLE_MEMBER`` with that vertex as witness.

    Parameters
    ----------
    vertices : array_like, shape (n_vert, n + 1)
        Vertex polynomials, highest power first.
    parameters : array_like, shape (n_vert, m), optional
        Parameter vector of each vertex, reported in the witness as ``q1..qm``.

    Examples
    --------
    >>> vertex_test([[1, 3, 3, 1], [1, 3, 4, 1]]).verdict   # direction s: vertex lemma
    <Verdict.CERTIFIED_STABLE: 'certified stable'>
    >>> vertex_test([[1, 3, 3, 1], [1, 4, 4, 1], [1, 3, 4, 2]]).details["reason"]
    'all vertices stable; vertices alone do not prove polytope stability'
    """
    v = _validate_vertices(vertices)
    params = _check_parameters(parameters, v.shape[0])
    degree_ok = _degree_invariant(v)
    stable = hurwitz_stable(v)
    absc = _abscissae(v)
    i_worst = int(np.argmax(absc))
    lemma = v.shape[0] == 2 and vertex_lemma_applies(v[1] - v[0])
    sufficient = v.shape[0] == 1 or lemma
    assumptions = {"degree invariance": degree_ok}
    details = {"n_vertices": int(v.shape[0]), "stable": stable, "spectral_abscissae": absc}
    witness = None
    full = v[:, 0] != 0
    if np.any(~stable & full):
        i = int(np.argmax(np.where(~stable & full, absc, -np.inf)))
        verdict = Verdict.UNSTABLE_MEMBER
        witness = {"vertex": float(i), **_params_at(params, i), **coefficient_dict(v[i])}
        details["reason"] = f"vertex {i} is not Hurwitz"
        theorem = VERTEX_THEOREM
    elif not degree_ok:
        verdict = Verdict.NOT_CERTIFIED
        details["reason"] = "degree invariance failed: leading coefficients change sign or vanish"
        theorem = VERTEX_THEOREM
    elif sufficient:
        verdict = Verdict.CERTIFIED_STABLE
        if lemma:
            theorem = "vertex lemma for segments (Bhattacharyya, Chapellat & Keel 1995)"
            assumptions["direction s^t (a s + b) P(s), P even or odd"] = True
            details["reason"] = "both endpoints Hurwitz; the direction has the vertex-lemma form"
        else:
            theorem = VERTEX_THEOREM + " (single member)"
            details["reason"] = "the family has a single member, which is Hurwitz"
    else:
        verdict = Verdict.NOT_CERTIFIED
        theorem = VERTEX_THEOREM
        details["reason"] = "all vertices stable; vertices alone do not prove polytope stability"
    return RobustnessResult(
        theorem=theorem,
        assumptions=assumptions,
        verdict=verdict,
        worst_member={"vertex": float(i_worst), **_params_at(params, i_worst)},
        worst_roots=trimmed_roots(v[i_worst]),
        witness=witness,
        details=details,
    )


def _validate_edges(edges, n_vert: int) -> np.ndarray:
    if edges is None:
        pairs = list(itertools.combinations(range(n_vert), 2))
        return np.array(pairs, dtype=int).reshape(-1, 2)
    e = np.asarray(edges)
    if e.ndim != 2 or e.shape[1] != 2 or not np.issubdtype(e.dtype, np.integer):
        raise PolynomialError(f"`edges` must be integer pairs of shape (n_edges, 2), got {e!r}")
    if e.size and (e.min() < 0 or e.max() >= n_vert):
        raise PolynomialError(f"`edges` must index vertices 0..{n_vert - 1}")
    return e.astype(int)


def edge_test(
    vertices,
    edges=None,
    *,
    n_grid: int = 17,
    parameters=None,
    imag_tol: float = 1e-7,
    verify_tol: float = 1e-6,
) -> RobustnessResult:
    """Edge theorem test of a polytope of polynomials, each edge tested exactly.

    Parameters
    ----------
    vertices : array_like, shape (n_vert, n + 1)
        Vertex polynomials (highest power first).
    edges : array_like of int, shape (n_edges, 2), optional
        Vertex index pairs to test (e.g. ``AffinePolytope.edges``). Default: every pair,
        which is exact for the convex hull of the vertices.
    n_grid : int
        Points per edge used only to locate the *worst member* (largest spectral
        abscissa) that is reported; the verdict does not depend on it. ``0``: report the
        worst vertex only (fast for many edges).
    parameters : array_like, shape (n_vert, m), optional
        Parameter vector of each vertex; witnesses then report ``q1..qm``.
    imag_tol : float
        Tolerance for a Bialas eigenvalue to count as real (see :func:`segment_crossings`).
    verify_tol : float
        A critical member is accepted as a witness when its spectral abscissa is
        >= ``-verify_tol * max|root|`` (a root on the imaginary axis up to rounding).

    Returns
    -------
    RobustnessResult
        ``CERTIFIED_STABLE`` if the degree is invariant, all vertices are Hurwitz and no
        edge has a critical ``lam``; ``UNSTABLE_MEMBER`` with a witness (vertex, or edge
        ``(vertex_a, vertex_b, lambda)`` and coefficients); ``NOT_CERTIFIED`` if the
        degree is not invariant or a candidate crossing could not be confirmed.

    Examples
    --------
    >>> # both quartic endpoints are Hurwitz, their midpoint is not (Hurwitz minor < 0)
    >>> res = edge_test([[1, 4, 28, 6, 21], [1, 29, 21, 12, 8]])
    >>> res.verdict, 0 < res.witness["lambda"] < 1
    (<Verdict.UNSTABLE_MEMBER: 'unstable member found'>, True)
    >>> edge_test([[1, 3, 3, 1], [1, 4, 4, 2]]).verdict
    <Verdict.CERTIFIED_STABLE: 'certified stable'>
    """
    v = _validate_vertices(vertices)
    params = _check_parameters(parameters, v.shape[0])
    e = _validate_edges(edges, v.shape[0])
    if int(n_grid) < 2 and int(n_grid) != 0:
        raise PolynomialError(f"`n_grid` must be 0 or >= 2, got {n_grid!r}")
    degree_ok = _degree_invariant(v)
    assumptions = {"degree invariance": degree_ok}
    stable = hurwitz_stable(v)
    details: dict = {"n_vertices": int(v.shape[0]), "n_edges": int(e.shape[0]),
                     "imag_tol": imag_tol, "verify_tol": verify_tol}
    # worst member along the edges (reporting only)
    lam_grid = np.linspace(0.0, 1.0, int(n_grid))
    if e.shape[0] and int(n_grid) >= 2:
        pa, pb = v[e[:, 0]], v[e[:, 1]]
        members = (1 - lam_grid[None, :, None]) * pa[:, None, :] + lam_grid[None, :, None] * pb[
            :, None, :
        ]
        absc = _abscissae(members.reshape(-1, v.shape[1])).reshape(e.shape[0], -1)
        k, g = np.unravel_index(int(np.argmax(absc)), absc.shape)
        worst_poly = members[k, g]
        worst = {"edge": float(k), "vertex_a": float(e[k, 0]), "vertex_b": float(e[k, 1]),
                 "lambda": float(lam_grid[g]),
                 **_params_at(params, e[k, 0], e[k, 1], lam_grid[g])}
    else:
        i = int(np.argmax(_abscissae(v)))
        worst_poly, worst = v[i], {"vertex": float(i), **_params_at(params, i)}

    def result(verdict, witness=None, reason=""):
        details["reason"] = reason
        return RobustnessResult(EDGE_THEOREM, assumptions, verdict, worst,
                                trimmed_roots(worst_poly), witness, details)

    full = v[:, 0] != 0
    if np.any(~stable & full):
        va = _abscissae(v)
        i = int(np.argmax(np.where(~stable & full, va, -np.inf)))
        return result(Verdict.UNSTABLE_MEMBER,
                      {"vertex": float(i), **_params_at(params, i), **coefficient_dict(v[i])},
                      f"vertex {i} is not Hurwitz")
    if not degree_ok:
        return result(Verdict.NOT_CERTIFIED, None,
                      "degree invariance failed: leading coefficients change sign or vanish")
    crossings = segment_crossings(v[e[:, 0]], v[e[:, 1]], imag_tol=imag_tol) if e.size else []
    details["critical_lambdas"] = {int(k): c for k, c in enumerate(crossings) if c.size}
    best = None
    for k, lams in enumerate(crossings):
        for lam in lams:
            p = (1 - lam) * v[e[k, 0]] + lam * v[e[k, 1]]
            r = trimmed_roots(p)
            margin = float(np.max(r.real)) / max(1.0, float(np.max(np.abs(r))))
            if margin >= -verify_tol and (best is None or margin > best[0]):
                best = (margin, k, float(lam), p, r)
    if best is not None:
        _, k, lam, p, r = best
        witness = {"edge": float(k), "vertex_a": float(e[k, 0]), "vertex_b": float(e[k, 1]),
                   "lambda": lam, **_params_at(params, e[k, 0], e[k, 1], lam),
                   **coefficient_dict(p)}
        details["witness_roots"] = r
        return result(Verdict.UNSTABLE_MEMBER, witness,
                      f"edge {k} has a member with a root on the imaginary axis (lambda={lam:.6g})")
    if details["critical_lambdas"]:
        return result(Verdict.NOT_CERTIFIED, None,
                      "near-real Bialas eigenvalues could not be confirmed as crossings")
    return result(Verdict.CERTIFIED_STABLE, None,
                  "degree invariant, vertices Hurwitz, no edge crosses the imaginary axis")
