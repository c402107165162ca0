"""Quasi-polynomial families: polynomial terms that carry time delays.

The characteristic function of a linear loop with delays is a quasi-polynomial

    p(s) = P_0(s; q, k) + sum_{i>=1} P_i(s; q, k) exp(-s D_i(T)),

each ``P_i = p0_i + k1 p1_i + k2 p2_i`` a polynomial in ``s`` whose coefficients are
polynomials in the parameters ``q`` (as in :class:`~robustyaw.family.parametric.
ParametricFamily`), and each delay ``D_i(T) = sum_l m_il T_l`` a combination with
non-negative rational weights of *delay parameters* ``T_l``: named interval parameters
``>= 0`` that enter nowhere else (``"T"``, ``"2*T"`` for ``exp(-2 s T)``, ``"T1 + T2"``).

The family must be of **retarded type**: every delayed term's degree in ``s`` is strictly
below the degree ``n`` of the undelayed principal term ``P_0`` (a neutral family, a
delayed term of degree ``n``, is refused: its root chains can approach the imaginary
axis at high frequency, and zero exclusion on a bounded frequency range proves nothing).

The family *is* a :class:`ParametricFamily` whose polynomial is the zero-delay member
``sum_i P_i`` (degree ``n``, the same leading coefficient as ``P_0``): the engine's
degree condition and its one-member test (Routh at the centre, all delays 0) apply to
it unchanged; the delays enter through the family's :meth:`DelayFamily.image` and the
delay oracle (:mod:`robustyaw.region.delay_oracle`).

Examples
--------
``s + 1 + k exp(-s T)`` (the textbook first-order loop with a delay; stable for every
``T`` when ``|k| < 1``):

>>> fam = DelayFamily(["1", "1"], delayed=[{"delay": "T", "p0": ["k"]}],
...                   params={"k": (0.0, 0.5), "T": (0.0, 2.0)})
>>> fam.delay_names, fam.degree, [d for d, _ in fam.term_summary()]
(('T',), 1, ['0', 'T'])

References
----------
J. K. Hale, S. M. Verduyn Lunel, *Introduction to Functional Differential Equations*,
Springer 1993, ch. 12 (characteristic equations of retarded and neutral type).
W. Michiels, S.-I. Niculescu, *Stability and Stabilization of Time-Delay Systems*,
SIAM 2007, ch. 1-4.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from fractions import Fraction
from typing import Any

import numpy as np

from robustyaw.errors import ModelError
from robustyaw.family.expr import Polynomial, parse
from robustyaw.family.parametric import ParametricFamily, _polys

__all__ = ["DelayFamily", "MAX_DELAY"]

#: Largest delay accepted (in the family's time unit): beyond it the phase ``w T`` of
#: the delayed terms cannot be resolved in double precision over the frequency range.
MAX_DELAY = 1.0e4


def _term_degree(lists) -> int:
    """Highest power of s with a non-zero coefficient in any part (lists: highest first)."""
    deg = -1
    for x in lists:
        for i, p in enumerate(x):
            if not p.is_zero():
                deg = max(deg, len(x) - 1 - i)
                break
    return deg


def _parse_delay(text, names, delay_names, where) -> dict[str, Fraction]:
    if isinstance(text, (int, float)) and not isinstance(text, bool) and text == 0:
        return {}
    if not isinstance(text, str):
        raise ModelError(f"{where}: a delay must be a string such as 'T' or '2*T1 + T2', "
                         f"got {type(text).__name__}")
    p = parse(text, names)
    out: dict[str, Fraction] = {}
    for e, c in p.terms.items():
        if sum(e) != 1:
            raise ModelError(f"{where}: delay {text!r} must be a sum of delay parameters "
                             "with constant weights (no constant term, no products)")
        name = names[e.index(1)]
        if c <= 0:
            raise ModelError(f"{where}: delay {text!r} has the negative weight {c} on "
                             f"{name!r} (delays must be >= 0)")
        out[name] = c
    if not out:
        raise ModelError(f"{where}: delay {text!r} is zero; put undelayed terms in p0/p1/p2")
    return out


class DelayFamily(ParametricFamily):
    """``P_0(s) + sum_i P_i(s) exp(-s D_i(T))``: a retarded quasi-polynomial family.

    Parameters
    ----------
    p0, p1, p2 : coefficient lists, highest power first
        The undelayed principal term (as in :class:`ParametricFamily`).
    delayed : sequence of mappings
        One per delayed term: ``{"delay": "T", "p0": [...], "p1": [...], "p2": [...]}``
        (``p1``/``p2`` only for the family's gain terms; omitted parts are zero).
    params : mapping name -> (lo, hi)
        Every parameter, delay parameters included (a delay parameter's interval must
        lie in ``[0, MAX_DELAY]``).
    gains, name : as in :class:`ParametricFamily`.

    Raises
    ------
    ModelError
        A neutral or advanced family, a negative or huge delay, a delay parameter
        inside a coefficient, a malformed term.
    """

    __slots__ = ("delay_names", "_terms", "_principal_degree", "_term_degs", "_term_fams")

    def __init__(self, p0, p1=None, p2=None, *, delayed: Sequence[Mapping[str, Any]],
                 params: Mapping[str, Any], gains: Sequence[str] | None = None,
                 name: str = ""):
        if not isinstance(params, Mapping):
            raise ModelError(f"`params` must be a mapping name -> (lo, hi), got "
                             f"{type(params).__name__}")
        names = tuple(str(n) for n in params)
        if isinstance(delayed, (str, bytes, Mapping)) or not isinstance(delayed, Sequence) \
                or len(delayed) == 0:
            raise ModelError("`delayed` must be a non-empty list of terms "
                             "{'delay': 'T', 'p0': [...], ...}")
        n_gain_terms = (p1 is not None) + (p2 is not None)
        principal = [_polys(p0, names, "p0")] + [_polys(t, names, f"p{i + 1}") for i, t
                                                  in enumerate((p1, p2)[:n_gain_terms])]
        terms = [(None, principal)]
        for i, t in enumerate(delayed):
            where = f"`delayed[{i}]`"
            if not isinstance(t, Mapping):
                raise ModelError(f"{where} must be a mapping with 'delay' and 'p0', got "
                                 f"{type(t).__name__}")
            unknown = sorted(set(t) - {"delay", "p0", "p1", "p2"})
            if unknown:
                raise ModelError(f"{where}: unknown key {unknown[0]!r} (allowed: delay, p0, "
                                 "p1, p2)")
            if "delay" not in t:
                raise ModelError(f"{where} needs a 'delay'")
            for g in ("p1", "p2")[n_gain_terms:]:
                if t.get(g) is not None:
                    raise ModelError(f"{where}: {g!r} given but the family has only "
                                     f"{n_gain_terms} gain term(s)")
            parts = [_polys(t.get("p0", [0]), names, f"delayed[{i}].p0")]
            parts += [_polys(t.get(g, [0]), names, f"delayed[{i}].{g}")
                      for g in ("p1", "p2")[:n_gain_terms]]
            terms.append((_parse_delay(t["delay"], names, None, where), parts))
        delay_names = tuple(n for n in names if any(d and n in d for d, _ in terms))
        for n in delay_names:
            iv = params[n]
            try:
                lo, hi = float(iv[0]), float(iv[1])
            except (TypeError, ValueError, IndexError):
                raise ModelError(f"`params[{n!r}]` must be an interval (lo, hi)") from None
            if not lo >= 0:
                raise ModelError(f"delay `{n}` must be >= 0 over its interval, got lower "
                                 f"bound {lo!r}")
            if not hi <= MAX_DELAY:
                raise ModelError(f"delay `{n}` must be at most {MAX_DELAY:g}, got upper bound "
                                 f"{hi!r} (its phase w*{n} cannot be resolved in floats)")
        for _d, parts in terms:
            for x in parts:
                for p in x:
                    e = p.degrees()
                    bad = [n for n, k in zip(names, e, strict=True) if k and n in delay_names]
                    if bad:
                        raise ModelError(f"delay parameter {bad[0]!r} appears in a coefficient "
                                         "(a delay may enter only through exp(-s*delay))")
        n0 = _term_degree(principal)
        if n0 < 1:
            raise ModelError("the undelayed term p0 (+ gains) must have degree >= 1 in s")
        for i, (_d, parts) in enumerate(terms[1:]):
            dk = _term_degree(parts)
            if dk >= n0:
                kind = "neutral" if dk == n0 else "advanced"
                raise ModelError(
                    f"`delayed[{i}]` has degree {dk} in s, not below the undelayed term's "
                    f"{n0}: the family is of {kind} type (only retarded families are "
                    "supported)")
        # pad every part to degree n0 (lists highest first) and sum: the zero-delay member
        zero = Polynomial.constant(names, 0)
        width = n0 + 1

        def pad(x):
            x = list(x)[-width:] if len(x) > width else list(x)
            return [zero] * (width - len(x)) + x

        terms = [(d, [pad(x) for x in parts]) for d, parts in terms]
        sums = []
        for g in range(1 + n_gain_terms):
            col = [zero] * width
            for _, parts in terms:
                col = [a + b for a, b in zip(col, parts[g], strict=True)]
            sums.append(col)
        super().__init__(*sums, params=params, gains=gains, name=name)
        object.__setattr__(self, "delay_names", delay_names)
        object.__setattr__(self, "_principal_degree", n0)
        object.__setattr__(self, "_terms", tuple(
            (d or {}, tuple(tuple(x) for x in parts)) for d, parts in terms))
        object.__setattr__(self, "_term_degs", tuple(
            max(p.degrees()[i] for _, parts in terms for x in parts for p in x)
            for i in range(len(names))))
        object.__setattr__(self, "_term_fams", tuple(_TermFamily(parts, self)
                                                     for _, parts in self._terms))

    def __reduce__(self):
        return (_rebuild, (self.to_dict(),))

    # ----------------------------------------------------------------- data
    @property
    def n_terms(self) -> int:
        """Number of terms, the undelayed one included."""
        return len(self._terms)

    def delay_weights(self) -> np.ndarray:
        """``(n_terms, n_params)`` weights: term ``i``'s delay is ``weights[i] @ q``."""
        W = np.zeros((self.n_terms, self.n_params))
        for i, (d, _) in enumerate(self._terms):
            for n, c in d.items():
                W[i, self.names.index(n)] = float(c)
        return W

    def exact_delay_weights(self) -> list[dict[int, Fraction]]:
        """Per term: parameter index -> exact weight."""
        return [{self.names.index(n): Fraction(c) for n, c in d.items()}
                for d, _ in self._terms]

    def term_families(self) -> tuple[ParametricFamily, ...]:
        """Each term's polynomial ``P_i`` as a :class:`ParametricFamily` (same parameters,
        gains and degree ``n``); the delay weights are :meth:`delay_weights`."""
        return self._term_fams

    def term_summary(self) -> list[tuple[str, int]]:
        """``(delay text, degree in s)`` per term."""
        out = []
        for d, parts in self._terms:
            text = " + ".join(n if c == 1 else f"{c}*{n}" for n, c in d.items()) or "0"
            out.append((text, _term_degree(parts)))
        return out

    @property
    def delay_box(self) -> tuple[tuple[float, float], ...]:
        """The delay parameters' intervals."""
        return tuple(self.box[self.names.index(n)] for n in self.delay_names)

    @property
    def max_delay(self) -> float:
        """Largest delay of any term over the box."""
        W = self.delay_weights()
        return float(np.max(W @ self.upper)) if W.size else 0.0

    # ----------------------------------------------------------- evaluation
    def coefficients(self, values, gains=None) -> np.ndarray:
        """Refused: a member is a quasi-polynomial (see :meth:`term_coefficients`)."""
        raise ModelError("a delay family's members are quasi-polynomials, not polynomials: "
                         "use term_coefficients(), image() or zero_delay()")

    def term_coefficients(self, values, gains=None):
        """``(coeffs (K, n_terms, n+1) highest first, delays (K, n_terms))`` of members."""
        fams = self.term_families()
        cs = [ParametricFamily.coefficients(f, values, gains) for f in fams]
        q = _values_array(self, values)
        K = max(c.shape[0] for c in cs)
        coeffs = np.stack([np.broadcast_to(c, (K, c.shape[1])) for c in cs], axis=1)
        delays = np.broadcast_to(q @ self.delay_weights().T, (K, self.n_terms))
        return coeffs, np.array(delays)

    def image(self, w: np.ndarray, z: np.ndarray) -> np.ndarray:
        """``p(jw)`` of the quasi-polynomial at points ``z = (k1, k2, q)`` (K, 2+m)."""
        z = np.asarray(z, dtype=float)
        w = np.asarray(w, dtype=float)
        W = self.delay_weights()
        out = np.zeros(z.shape[0], complex)
        for i, f in enumerate(self.term_families()):
            tau = z[:, 2:] @ W[i]
            out = out + ParametricFamily.image(f, w, z) * np.exp(-1j * w * tau)
        return out

    def zero_delay(self) -> ParametricFamily:
        """The zero-delay member ``sum_i P_i`` over the non-delay parameters."""
        keep = [n for n in self.names if n not in self.delay_names]
        idx = [self.names.index(n) for n in keep]
        polys = []
        for x in self.polynomials():
            polys.append([Polynomial(keep, {tuple(e[i] for i in idx): c
                                            for e, c in p.terms.items()}) for p in x])
        return ParametricFamily(*polys, params={n: self.box[self.names.index(n)]
                                                for n in keep},
                                gains=self.gain_names, name=f"{self.name} (zero delay)")

    # -------------------------------------------------------------- variants
    def with_box(self, params: Mapping[str, Any]) -> DelayFamily:
        """The same quasi-polynomial over another box (``params`` may give a subset)."""
        unknown = [n for n in params if n not in self.names]
        if unknown:
            raise ModelError(f"unknown parameter {unknown[0]!r} (family parameters: "
                             f"{', '.join(self.names)})")
        data = self.to_dict()
        data["params"] = {n: list(params.get(n, b)) for n, b in
                          zip(self.names, self.box, strict=True)}
        return DelayFamily.from_dict(data)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (exact coefficient strings) that :meth:`from_dict` reads back."""
        out = self._coefficient_strings(self._terms[0][1])
        out["delayed"] = []
        for (_d, parts), (text, _) in zip(self._terms[1:], self.term_summary()[1:],
                                         strict=True):
            out["delayed"].append({"delay": text, **self._coefficient_strings(parts)})
        return self._data(out)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> DelayFamily:
        """Read :meth:`to_dict` data (e.g. a TOML ``[family]`` table with ``delayed``)."""
        cls._check_table(data, {"p0", "p1", "p2", "params", "gains", "name", "delayed"})
        if "p0" not in data or "delayed" not in data:
            raise ModelError("a delay family needs `p0` and `delayed`")
        return cls(data["p0"], data.get("p1"), data.get("p2"), delayed=data["delayed"],
                   params=data.get("params", {}), gains=data.get("gains"),
                   name=data.get("name", ""))

    def summary(self) -> str:
        """One line."""
        gains = f", gains {', '.join(self.gain_names)}" if self.gain_names else ""
        delays = ", ".join(f"{n} in [{lo:.4g}, {hi:.4g}]" for n, (lo, hi)
                           in zip(self.delay_names, self.delay_box, strict=True))
        return (f"delay family {self.name!r}: retarded quasi-polynomial of degree "
                f"{self.degree} in s, {self.n_terms} terms, delays {delays}, "
                f"{self.n_params - len(self.delay_names)} other parameters{gains}")

    def __repr__(self) -> str:
        return f"DelayFamily({self.summary()})"


class _TermFamily(ParametricFamily):
    """One term ``P_i`` of a delay family (internal): the family's parameters, gains and
    degree ``n`` (leading zeros kept), on the tensor shape common to all terms."""

    __slots__ = ()

    def __init__(self, parts, parent: DelayFamily):
        names = parent.names
        n = parent.degree
        lists = [list(x) for x in parts]
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "box", parent.box)
        object.__setattr__(self, "gain_names", parent.gain_names)
        object.__setattr__(self, "name", "term")
        object.__setattr__(self, "degree", n)
        object.__setattr__(self, "_polys", tuple(tuple(x) for x in lists))
        degs = parent._term_degs
        object.__setattr__(self, "_degrees", degs)
        t = np.zeros((n + 1, 2, 2, *(d + 1 for d in degs)))
        for g, x in enumerate(lists):
            a, b = (0, 0) if g == 0 else (1, 0) if g == 1 else (0, 1)
            for i, p in enumerate(x):
                t[n - i, a, b] = p.dense(degs)
        t.setflags(write=False)
        object.__setattr__(self, "_tensor", t)
        nz = np.argwhere(t != 0)
        object.__setattr__(self, "_nz", (nz, t[tuple(nz.T)]))

    def __reduce__(self):
        raise TypeError("a term family is internal to its DelayFamily")


def _values_array(fam, values) -> np.ndarray:
    if isinstance(values, Mapping):
        missing = [n for n in fam.names if n not in values]
        if missing:
            raise ModelError(f"value of parameter {missing[0]!r} missing")
        return np.stack(np.broadcast_arrays(*[np.asarray(values[n], float).ravel()
                                              for n in fam.names]), 1)
    return np.asarray(values, dtype=float).reshape(-1, fam.n_params)


def _rebuild(data):
    """Unpickling helper: a delay family from its plain data (no code is stored)."""
    return DelayFamily.from_dict(data)
