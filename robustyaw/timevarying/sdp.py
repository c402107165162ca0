"""A small LMI assembler that hands semidefinite programs straight to Clarabel.

The time-varying cell certificates solve hundreds of small LMI problems of one shape.
cvxpy spends seconds compiling each new shape (tens of seconds for the gain-cell
problems with a few hundred 5x5 LMIs); here the conic data are assembled with numpy
(milliseconds) and passed to :class:`clarabel.DefaultSolver`. Nothing in this module
is a proof: callers re-check the returned matrices with numpy eigenvalues.

Variables are symmetric matrices (``X = sum_p x_p E_p`` over the symmetric basis) and
scalars. An LMI is ``C0 + sum_terms >= 0`` (or ``<= 0``) where a term is either
``coef (L'XR + R'XL)`` for a matrix variable X (``L``, ``R`` of shape (n, N)) or
``s C`` for a scalar variable s. Clarabel's PSD cone uses the upper triangle in
column order with off-diagonal entries scaled by sqrt(2).

References
----------
P. J. Goulart, Y. Chen, "Clarabel: an interior-point solver for conic programs with
quadratic objectives", 2024 (PSD triangle cone convention of the Python interface).
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass, field

import clarabel
import numpy as np
import scipy.sparse as sp

from robustyaw.analyses.certificate import SolverStatus

__all__ = ["SDP", "MatrixVar", "ScalarVar"]


@functools.lru_cache(maxsize=8)
def _basis(n: int) -> np.ndarray:
    """Symmetric basis ``E_p`` (ones at (i, j) and (j, i)), upper triangle column order."""
    out = []
    for j in range(n):
        for i in range(j + 1):
            e = np.zeros((n, n))
            e[i, j] = e[j, i] = 1.0
            out.append(e)
    out = np.array(out)
    out.setflags(write=False)
    return out


@functools.lru_cache(maxsize=8)
def _svec_index(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rows, cols = [], []
    for j in range(n):
        for i in range(j + 1):
            rows.append(i)
            cols.append(j)
    r, c = np.array(rows), np.array(cols)
    return r, c, np.where(r == c, 1.0, np.sqrt(2.0))


@dataclass(frozen=True)
class MatrixVar:
    """A symmetric (n, n) matrix variable at columns ``offset .. offset + n(n+1)/2``."""

    offset: int
    n: int


@dataclass(frozen=True)
class ScalarVar:
    """A scalar variable at column ``offset``."""

    offset: int


@dataclass
class SDP:
    """Semidefinite program under construction (minimise ``q'x``)."""

    n_vars: int = 0
    blocks: list = field(default_factory=list)   # (A rows as dense, b, cone)
    objective: dict = field(default_factory=dict)

    def matrix(self, n: int) -> MatrixVar:
        """New symmetric (n, n) matrix variable."""
        v = MatrixVar(self.n_vars, n)
        self.n_vars += n * (n + 1) // 2
        return v

    def scalar(self) -> ScalarVar:
        """New scalar variable."""
        v = ScalarVar(self.n_vars)
        self.n_vars += 1
        return v

    def minimise(self, var: ScalarVar, coef: float = 1.0) -> None:
        """Add ``coef * var`` to the objective."""
        self.objective[var.offset] = self.objective.get(var.offset, 0.0) + coef

    def lmi(self, terms, C0=None, *, N: int | None = None, sign: float = 1.0,
            zero: bool = False) -> None:
        """Constraint ``sign * (C0 + sum(terms)) >= 0`` (``sign = -1`` for ``<= 0``).

        ``terms``: tuples ``(MatrixVar, coef, L, R)`` for ``coef (L'XR + R'XL)`` and
        ``(ScalarVar, C)`` for ``s C``. With ``zero=True`` the matrix is set equal to 0.
        """
        if N is None:
            N = np.shape(C0)[0] if C0 is not None else terms[0][2].shape[1]
        r, c, w = _svec_index(N)
        blocks: dict[int, np.ndarray] = {}
        for term in terms:
            if isinstance(term[0], ScalarVar):
                var, C = term
                vec = (np.asarray(C, dtype=float)[r, c] * w)[None, :]
            else:
                var, coef, L, R = term
                out = coef * (np.swapaxes(L, 0, 1)[None] @ _basis(var.n) @ R[None])
                vec = (out + np.swapaxes(out, 1, 2))[:, r, c] * w
            if var.offset in blocks:
                blocks[var.offset] = blocks[var.offset] + vec
            else:
                blocks[var.offset] = vec
        keys = np.concatenate([k + np.arange(v.shape[0]) for k, v in blocks.items()])
        G = sign * np.vstack(list(blocks.values())).T
        b = np.zeros(len(r)) if C0 is None else sign * np.asarray(C0, dtype=float)[r, c] * w
        cone = clarabel.ZeroConeT(len(r)) if zero else clarabel.PSDTriangleConeT(N)
        self.blocks.append((keys, -G, b, cone))

    def equal(self, coefs: dict[int, float], rhs: float) -> None:
        """Linear equality ``sum coefs[k] x_k = rhs``."""
        keys = np.array(sorted(coefs), dtype=int)
        self.blocks.append((keys, np.array([[coefs[k] for k in keys]]), np.array([rhs]),
                            clarabel.ZeroConeT(1)))

    def trace_coefs(self, var: MatrixVar) -> dict[int, float]:
        """Coefficients of ``trace X`` in terms of the variable columns."""
        E = _basis(var.n)
        return {var.offset + p: float(np.trace(E[p])) for p in range(E.shape[0])
                if np.trace(E[p]) != 0.0}

    def solve(self, options: dict | None = None) -> tuple[SolverStatus, np.ndarray | None]:
        """Solve with Clarabel; the status mapped onto SolverStatus and ``x`` (or None)."""
        rows, cols, vals, bs, cones = [], [], [], [], []
        r0 = 0
        for keys, G, b, cone in self.blocks:
            ii, jj = np.nonzero(G)
            rows.append(ii + r0)
            cols.append(keys[jj])
            vals.append(G[ii, jj])
            bs.append(b)
            cones.append(cone)
            r0 += len(b)
        A = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(r0, self.n_vars))
        q = np.zeros(self.n_vars)
        for k, v in self.objective.items():
            q[k] = v
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        for key, value in (options or {}).items():
            setattr(settings, key, value)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            solver = clarabel.DefaultSolver(sp.csc_matrix((self.n_vars, self.n_vars)), q, A,
                                            np.concatenate(bs), cones, settings)
            sol = solver.solve()
        status = str(sol.status)
        mapped = {"Solved": SolverStatus.OPTIMAL, "AlmostSolved": SolverStatus.INACCURATE,
                  "PrimalInfeasible": SolverStatus.INFEASIBLE,
                  "AlmostPrimalInfeasible": SolverStatus.INFEASIBLE}.get(status,
                                                                        SolverStatus.ERROR)
        x = np.array(sol.x, dtype=float)
        return mapped, (x if np.all(np.isfinite(x)) and x.size else None)

    @staticmethod
    def value(x: np.ndarray, var: MatrixVar | ScalarVar):
        """Value of a variable in the solution vector ``x``."""
        if isinstance(var, ScalarVar):
            return float(x[var.offset])
        E = _basis(var.n)
        return np.einsum("p,pij->ij", x[var.offset:var.offset + E.shape[0]], E)
