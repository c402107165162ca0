"""A parametric polynomial family with affine gains, defined once for every stage.

The characteristic polynomial of a loop with two gains ``k1, k2`` entering
affinely and uncertain parameters ``q`` in a box is

    p(s) = p0(s; q) + k1 p1(s; q) + k2 p2(s; q),

each ``pk`` a list of coefficients, highest power of ``s`` first (as
:func:`robustyaw.analyses.dpartition.stability_region` takes them), each
coefficient a polynomial in ``q`` (see :mod:`robustyaw.family.expr` for the
accepted forms). Without ``p1`` and ``p2`` it is a single uncertain family.

Internally the family is one coefficient tensor
``T[j, a, b, e_1, ..., e_m]``: the coefficient of ``s^j k1^a k2^b q_1^e_1 ...``
(``a, b`` in {0, 1}). Every stage evaluates members, bounds and certificates from
it; nothing else re-derives the polynomial.

Examples
--------
An interval-plant loop ``s^3 + a2 s^2 + a1 s + (1 + k1)`` with ``a2 in [2, 3]``,
``a1 in [3, 4]``:

>>> fam = ParametricFamily(["1", "a2", "a1", "1"], [0, 0, 0, 1],
...                        params={"a2": (2.0, 3.0), "a1": (3.0, 4.0)}, gains=("k1",))
>>> fam.degree, fam.names, fam.gain_names
(3, ('a2', 'a1'), ('k1',))
>>> fam.coefficients([[2.5, 3.5]], [[2.0]]).tolist()
[[1.0, 2.5, 3.5, 3.0]]
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence, Sized
from fractions import Fraction
from typing import Any

import numpy as np

from robustyaw.errors import ModelError
from robustyaw.family.expr import Polynomial, as_polynomial
from robustyaw.validation import interval

__all__ = ["ParametricFamily", "MAX_PARAMETERS", "MAX_TERMS", "MAX_TENSOR", "MAX_DENSE",
           "MAX_DEGREE_S"]

#: Largest number of uncertain parameters.
MAX_PARAMETERS = 32
#: Largest number of non-zero terms ``s^j k^a q^e`` of a family (its sparse size).
MAX_TERMS = 200_000
#: Largest dense coefficient tensor (entries, 8 bytes each: 32 MB) built for the
#: Bernstein bounds, checked before it is allocated; a family with more is still
#: accepted, evaluated from its terms, and refused by the stages that need the dense
#: tensor with this limit named.
MAX_TENSOR = 4_000_000
MAX_DENSE = MAX_TENSOR
#: Highest degree in s of a family.
MAX_DEGREE_S = 64


#: Gain-term slots ``(a, b)`` of ``p0``, ``k1 p1``, ``k2 p2`` in the tensor.
_GAIN_SLOT = ((0, 0), (1, 0), (0, 1))


def _polys(coeffs, names, what) -> list[Polynomial]:
    if isinstance(coeffs, (str, bytes)) or not isinstance(coeffs, Sequence | np.ndarray):
        raise ModelError(f"`{what}` must be a list of coefficients (highest power first), "
                         f"got {type(coeffs).__name__}")
    if len(coeffs) == 0:
        raise ModelError(f"`{what}` must have at least one coefficient")
    return [as_polynomial(c, names, f"`{what}[{i}]`") for i, c in enumerate(coeffs)]


class ParametricFamily:
    """``p(s) = p0(s; q) + k1 p1(s; q) + k2 p2(s; q)``, ``q`` in a box (immutable).

    Parameters
    ----------
    p0, p1, p2 : sequences of coefficients, highest power first
        Numbers, coefficient strings, :class:`~robustyaw.family.expr.Polynomial` or
        callables of the parameters. ``p1``/``p2`` may be omitted (no gains).
    params : mapping name -> (lo, hi)
        The uncertain parameters and their intervals (units are the user's).
    gains : sequence of str, optional
        Names of the gains, e.g. ``("Kp", "Kd")``. Defaults to ``("k1", "k2")``
        for the given gain terms.
    name : str
        A label for summaries and reports.
    """

    __slots__ = ("names", "box", "gain_names", "name", "_polys", "_tensor", "_degrees",
                 "degree", "_nz")

    def __init__(self, p0, p1=None, p2=None, *, params: Mapping[str, Any] | None = None,
                 gains: Sequence[str] | None = None, name: str = ""):
        params = {} if params is None else params
        if not isinstance(params, Mapping):
            raise ModelError(f"`params` must be a mapping name -> (lo, hi), got "
                             f"{type(params).__name__}")
        if len(params) > MAX_PARAMETERS:
            raise ModelError(f"`params` must have at most {MAX_PARAMETERS} parameters, "
                             f"got {len(params)}")
        names = tuple(str(n) for n in params)
        for n in names:
            if not n.isidentifier():
                raise ModelError(f"parameter name {n!r} must be an identifier")
        box = tuple(interval(params[n], f"params[{n!r}]") for n in names)
        terms = [t for t in (p1, p2) if t is not None]
        if p2 is not None and p1 is None:
            raise ModelError("`p2` given without `p1`")
        gain_names = tuple(gains) if gains is not None else ("k1", "k2")[:len(terms)]
        if len(gain_names) != len(terms):
            raise ModelError(f"`gains` must name {len(terms)} gain(s) (one per gain term), "
                             f"got {list(gain_names)}")
        clash = set(gain_names) & set(names)
        if clash:
            raise ModelError(f"gain name {sorted(clash)[0]!r} is also a parameter name")
        for i, t in enumerate((p0, *terms)):
            if isinstance(t, Sized) and not isinstance(t, str) and len(t) > MAX_DEGREE_S + 1:
                raise ModelError(f"`p{i}` must have at most {MAX_DEGREE_S + 1} coefficients "
                                 f"(degree {MAX_DEGREE_S} in s), got {len(t)}")
        lists = [_polys(p0, names, "p0")] + [_polys(t, names, f"p{i + 1}")
                                              for i, t in enumerate(terms)]
        n = max(len(x) for x in lists) - 1
        lists = [[Polynomial.constant(names, 0)] * (n + 1 - len(x)) + x for x in lists]
        while n > 0 and all(x[0].is_zero() for x in lists):  # drop leading zeros
            lists = [x[1:] for x in lists]
            n -= 1
        if all(p.is_zero() for x in lists for p in x):
            raise ModelError("the family is identically zero")
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "box", box)
        object.__setattr__(self, "gain_names", gain_names)
        object.__setattr__(self, "name", str(name))
        object.__setattr__(self, "degree", n)
        object.__setattr__(self, "_polys", tuple(tuple(x) for x in lists))
        degs = tuple(max(p.degrees()[i] for x in lists for p in x) for i in range(len(names)))
        object.__setattr__(self, "_degrees", degs)
        entries = [((n - i, *_GAIN_SLOT[g], *e), float(c)) for g, x in enumerate(lists)
                   for i, p in enumerate(x) for e, c in p.terms.items()]
        if len(entries) > MAX_TERMS:
            raise ModelError(f"the family has {len(entries)} non-zero terms; the limit is "
                             f"{MAX_TERMS}")
        entries.sort()
        idx = np.array([e for e, _ in entries], dtype=np.int64).reshape(-1, 3 + len(names))
        val = np.array([v for _, v in entries], dtype=float)
        object.__setattr__(self, "_nz", (idx, val))
        object.__setattr__(self, "_tensor", None)
        self._check_leading()

    def __setattr__(self, name, value):
        raise AttributeError("ParametricFamily is immutable")

    def __reduce__(self):
        return (_rebuild, (self.to_dict(),))

    # ------------------------------------------------------------------ data
    @property
    def n_params(self) -> int:
        """Number of uncertain parameters."""
        return len(self.names)

    @property
    def n_gains(self) -> int:
        """Number of gains (0, 1 or 2)."""
        return len(self.gain_names)

    @property
    def degrees(self) -> tuple[int, ...]:
        """Highest power of each parameter in any coefficient."""
        return self._degrees

    @property
    def tensor_shape(self) -> tuple[int, ...]:
        """Shape of :attr:`tensor` (known without building it)."""
        return (self.degree + 1, 2, 2, *(d + 1 for d in self._degrees))

    @property
    def tensor(self) -> np.ndarray:
        """Read-only coefficient tensor ``T[j, a, b, e_1..e_m]`` (ascending powers of s).

        Built from the terms on first use; a tensor of more than :data:`MAX_DENSE`
        entries is refused (the family itself works from its terms).
        """
        if self._tensor is None:
            shape = self.tensor_shape
            size = math.prod(shape)
            if size > MAX_TENSOR:
                shown = dict(zip(self.names, self._degrees, strict=True))
                raise ModelError(f"the family's dense coefficient tensor would hold {size:.3g} "
                                 f"entries (degree {self.degree} in s, parameter degrees "
                                 f"{shown}); the limit is {MAX_TENSOR}: lower the degrees or "
                                 "the number of parameters")
            t = np.zeros(shape)
            idx, val = self._nz
            np.add.at(t, tuple(idx.T), val)
            t.setflags(write=False)
            object.__setattr__(self, "_tensor", t)
        return self._tensor

    def polynomials(self) -> tuple[tuple[Polynomial, ...], ...]:
        """``(p0, p1, p2)`` (those given), each highest power first, exact coefficients."""
        return self._polys

    def exact_tensor_entries(self):
        """Non-zero tensor entries with exact rational values: ``[(index, Fraction)]``."""
        out = []
        n = self.degree
        for g, x in enumerate(self._polys):
            a, b = (0, 0) if g == 0 else (1, 0) if g == 1 else (0, 1)
            for i, p in enumerate(x):
                for e, c in p.terms.items():
                    out.append(((n - i, a, b, *e), Fraction(c)))
        return out

    @property
    def is_multilinear(self) -> bool:
        """True when every parameter enters every coefficient at most linearly."""
        return max(self._degrees, default=0) <= 1

    @property
    def lower(self) -> np.ndarray:
        """Lower bounds of the parameter box."""
        return np.array([b[0] for b in self.box], dtype=float)

    @property
    def upper(self) -> np.ndarray:
        """Upper bounds of the parameter box."""
        return np.array([b[1] for b in self.box], dtype=float)

    def _check_leading(self) -> None:
        idx = self._nz[0]
        top = idx[:, 0] == self.degree
        if self.n_gains == 0 or not np.any(idx[top, 1:3]):
            lo, hi = self.coefficient_bounds(self.lower[None], self.upper[None],
                                             np.zeros((1, 2)), np.zeros((1, 2)),
                                             powers=[self.degree])
            if lo[0, 0] <= 0 <= hi[0, 0]:
                raise ModelError(
                    f"the leading coefficient (s^{self.degree}) can vanish on the parameter "
                    f"box: its range includes [{lo[0, 0]:.6g}, {hi[0, 0]:.6g}] "
                    "(degree invariance fails; narrow the box)")

    # ------------------------------------------------------------- evaluation
    def _gain_array(self, gains, k: int) -> np.ndarray:
        if gains is None:
            if self.n_gains:
                raise ModelError("`gains` are needed for this family "
                                 f"({', '.join(self.gain_names)})")
            return np.zeros((k, 2))
        g = np.asarray(gains, dtype=float).reshape(-1, self.n_gains) if self.n_gains \
            else np.zeros((k, 0))
        if not np.all(np.isfinite(g)):
            raise ModelError("`gains` must be finite")
        out = np.zeros((g.shape[0], 2))
        out[:, :self.n_gains] = g
        return out

    def coefficients(self, values, gains=None) -> np.ndarray:
        """Coefficients (highest power first) of members; ``values`` (K, m) or mapping.

        ``gains`` (K, n_gains) or one pair; broadcast against the members.
        """
        if isinstance(values, Mapping):
            missing = [n for n in self.names if n not in values]
            if missing:
                raise ModelError(f"value of parameter {missing[0]!r} missing")
            q = np.stack(np.broadcast_arrays(*[np.asarray(values[n], float).ravel()
                                               for n in self.names]), 1) if self.names \
                else np.zeros((1, 0))
        else:
            q = np.asarray(values, dtype=float).reshape(-1, self.n_params) \
                if self.n_params else np.zeros((np.asarray(values).reshape(-1, 1).shape[0]
                                                if np.size(values) else 1, 0))
        g = self._gain_array(gains, q.shape[0])
        k = max(q.shape[0], g.shape[0])
        q = np.broadcast_to(q, (k, q.shape[1]))
        g = np.broadcast_to(g, (k, 2))
        return self.evaluate_tensor(np.concatenate([g, q], axis=1))[:, ::-1]

    def evaluate_tensor(self, z: np.ndarray) -> np.ndarray:
        """Coefficients, ascending powers, at points ``z = (k1, k2, q_1..q_m)`` (K, 2+m)."""
        z = np.asarray(z, dtype=float)
        idx, val = self._nz
        mono = np.broadcast_to(val, (z.shape[0], val.size)).copy()
        for ax in range(1, idx.shape[1]):
            e = idx[:, ax]
            if np.any(e):
                mono *= z[:, ax - 1, None] ** e[None, :]
        out = np.zeros((z.shape[0], self.degree + 1))
        for j in range(self.degree + 1):
            sel = idx[:, 0] == j
            if sel.any():
                out[:, j] = mono[:, sel].sum(axis=1)
        return out

    def image(self, w: np.ndarray, z: np.ndarray) -> np.ndarray:
        """``p(jw)`` at points ``z`` (K, 2+m), frequencies ``w`` (K,)."""
        c = self.evaluate_tensor(z)
        jw = (1j * np.asarray(w, float))[:, None] ** np.arange(self.degree + 1)
        return np.sum(c * jw, axis=1)

    def coefficient_bounds(self, lo, hi, glo, ghi, powers=None):
        """Bernstein bounds of the coefficients over boxes; ``(lo, hi)`` arrays (K, P).

        ``lo``/``hi`` (K, m) parameter boxes, ``glo``/``ghi`` (K, 2) gain boxes;
        ``powers`` selects powers of s (default all, ascending).
        """
        from robustyaw.analyses.bernstein import bernstein_transform

        powers = list(range(self.degree + 1)) if powers is None else list(powers)
        zlo = np.concatenate([np.asarray(glo, float), np.asarray(lo, float)], axis=1)
        zhi = np.concatenate([np.asarray(ghi, float), np.asarray(hi, float)], axis=1)
        K = zlo.shape[0]
        out_lo = np.empty((K, len(powers)))
        out_hi = np.empty((K, len(powers)))
        idx, val = self._nz
        sub_shape = self.tensor_shape[1:]
        for i, j in enumerate(powers):
            sel = idx[:, 0] == j
            if not sel.any():
                out_lo[:, i] = out_hi[:, i] = 0.0
                continue
            # only the variables this coefficient depends on (a constant one is exact)
            e = idx[sel, 1:]
            used = [ax for ax in range(e.shape[1]) if np.any(e[:, ax])]
            if not used:
                out_lo[:, i] = out_hi[:, i] = float(val[sel].sum())
                continue
            shape = tuple(sub_shape[ax] for ax in used)
            if int(np.prod(shape, dtype=float)) * K > MAX_DENSE:
                # too many variables for a dense Bernstein tensor: the sum of the terms'
                # ranges (natural interval extension; exact for separate linear terms)
                out_lo[:, i], out_hi[:, i] = _term_ranges(e, val[sel], zlo, zhi)
                continue
            t = np.zeros(shape)
            np.add.at(t, tuple(e[:, used].T), val[sel])
            tk = np.broadcast_to(t, (K, *shape))
            b = bernstein_transform(tk, zlo[:, used], zhi[:, used]).reshape(K, -1)
            out_lo[:, i], out_hi[:, i] = b.min(axis=1), b.max(axis=1)
        return out_lo, out_hi

    # --------------------------------------------------------------- variants
    def with_box(self, params: Mapping[str, Any]) -> ParametricFamily:
        """The same polynomials over another box (``params`` may give a subset)."""
        unknown = [n for n in params if n not in self.names]
        if unknown:
            raise ModelError(f"unknown parameter {unknown[0]!r} (family parameters: "
                             f"{', '.join(self.names) or 'none'})")
        new = {n: params.get(n, b) for n, b in zip(self.names, self.box, strict=True)}
        return ParametricFamily(*self._polys, params=new,
                                gains=self.gain_names, name=self.name)

    def scaled(self, s: float) -> ParametricFamily:
        """The box scaled about its centre by ``s`` (``s = 1`` is the family itself)."""
        if not np.isfinite(s) or s < 0:
            raise ModelError(f"`s` must be a finite scale >= 0, got {s!r}")
        c = 0.5 * (self.lower + self.upper)
        r = 0.5 * (self.upper - self.lower) * s
        return self.with_box({n: (float(c[i] - r[i]), float(c[i] + r[i]))
                              for i, n in enumerate(self.names)})

    def centre(self) -> np.ndarray:
        """Centre of the parameter box."""
        return 0.5 * (self.lower + self.upper)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (coefficients as exact strings) that :meth:`from_dict` reads back."""
        return self._data(self._coefficient_strings(self._polys))

    @staticmethod
    def _coefficient_strings(polys) -> dict[str, Any]:
        """``{"p0": [...], "p1": ..., "p2": ...}`` of the given terms, exact strings."""
        return {k: [repr(p) for p in x] for k, x in zip(("p0", "p1", "p2"), polys,
                                                        strict=False)}

    def _data(self, out: dict[str, Any]) -> dict[str, Any]:
        """``out`` (the coefficients) followed by the box, the gains and the name."""
        out["params"] = {n: list(b) for n, b in zip(self.names, self.box, strict=True)}
        out["gains"] = list(self.gain_names)
        out["name"] = self.name
        return out

    @staticmethod
    def _check_table(data: Any, allowed: set[str]) -> None:
        """``data`` is a mapping whose keys are all in ``allowed``."""
        if not isinstance(data, Mapping):
            raise ModelError(f"a family must be a table, got {type(data).__name__}")
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise ModelError(f"unknown family key {unknown[0]!r} (allowed: "
                             f"{', '.join(sorted(allowed))})")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ParametricFamily:
        """Read :meth:`to_dict` data (e.g. a TOML ``[family]`` table)."""
        cls._check_table(data, {"p0", "p1", "p2", "params", "gains", "name"})
        if "p0" not in data:
            raise ModelError("a family needs `p0`")
        return cls(data["p0"], data.get("p1"), data.get("p2"),
                   params=data.get("params", {}), gains=data.get("gains"),
                   name=data.get("name", ""))

    @classmethod
    def from_toml(cls, path) -> ParametricFamily:
        """Read the ``[family]`` table of a TOML file (data only, nothing evaluated).

        Example file::

            [family]
            name = "interval plant, PID"
            gains = ["Kp", "Kd"]
            p0 = ["1", "a2", "a1", "a0", "2"]
            p1 = [0, 0, 0, 1, 0]
            p2 = [0, 0, 1, 0, 0]
            [family.params]
            a2 = [5.0, 6.0]
            a1 = [8.0, 10.0]
            a0 = [3.0, 4.0]
        """
        import sys
        from pathlib import Path

        if sys.version_info >= (3, 11):
            import tomllib
        else:  # pragma: no cover
            import tomli as tomllib
        p = Path(path)
        try:
            size = p.stat().st_size
            if size > 1_000_000:
                raise ModelError(f"family file {str(p)!r} is {size} bytes; the limit is "
                                 "1,000,000")
            data = tomllib.loads(p.read_text(encoding="utf-8"))
        except OSError as exc:
            raise ModelError(f"cannot read family file {str(p)!r}: {exc.strerror}") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise ModelError(f"family file {str(p)!r} is not valid TOML: {exc}") from None
        if "family" not in data:
            raise ModelError(f"family file {str(p)!r} has no [family] table")
        return cls.from_dict(data["family"])

    def summary(self) -> str:
        """One line."""
        kind = "multilinear" if self.is_multilinear else \
            f"polynomial (degrees {dict(zip(self.names, self._degrees, strict=True))})"
        gains = f", gains {', '.join(self.gain_names)}" if self.gain_names else ""
        return (f"family {self.name!r}: degree {self.degree} in s, {self.n_params} "
                f"parameters, {kind}{gains}")

    def __repr__(self) -> str:
        return f"ParametricFamily({self.summary()})"


def _term_ranges(e: np.ndarray, c: np.ndarray, zlo: np.ndarray, zhi: np.ndarray):
    """Lower and upper sums of the ranges of the terms ``c_t z^e_t`` over boxes."""
    lo = np.broadcast_to(c, (zlo.shape[0], c.size)).copy()
    hi = lo.copy()
    for ax in range(e.shape[1]):
        k = e[:, ax]
        if not np.any(k):
            continue
        a, b = zlo[:, ax, None] ** k, zhi[:, ax, None] ** k
        plo, phi = np.minimum(a, b), np.maximum(a, b)
        straddle = (zlo[:, ax, None] < 0) & (zhi[:, ax, None] > 0) & (k % 2 == 0) & (k > 0)
        plo = np.where(straddle, 0.0, plo)
        cand = np.stack([lo * plo, lo * phi, hi * plo, hi * phi])
        lo, hi = cand.min(axis=0), cand.max(axis=0)
    return lo.sum(axis=1), hi.sum(axis=1)


def _rebuild(data):
    """Unpickling helper: a family from its plain data (no code is stored)."""
    return ParametricFamily.from_dict(data)
