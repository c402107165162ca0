"""Polynomials in named parameters, and a whitelisting parser for coefficient text.

A coefficient of a parametric family is a polynomial in its uncertain parameters.
It can be written as

- a number (``2``, ``0.5``, ``1e-3``);
- a string using only numbers, parameter names, ``+ - * **``, division by a
  constant, and parentheses, e.g. ``"tau1*tau2**2 + 2*zeta*tau2"``;
- a callable taking the parameters by name and combining them with the same
  operations, e.g. ``lambda tau1, tau2: tau1 * tau2**2``: it is called once with
  symbolic :class:`Polynomial` arguments, so anything that is not a polynomial
  operation (``math.sin``, ``abs``, comparisons) fails with a clear error.

The text is tokenised and parsed here; nothing is passed to ``eval`` or to a
computer-algebra parser. Numbers are kept as exact rationals (``0.1`` is 1/10), so
the rigorous re-verification can enclose them in balls exactly.

Examples
--------
>>> p = parse("tau1*tau2**2 + 2*zeta*tau2", ("tau1", "tau2", "zeta"))
>>> p.evaluate({"tau1": 0.01, "tau2": 0.01, "zeta": 0.1})
0.002001
>>> parse("tau1 + sin(tau2)", ("tau1", "tau2"))  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
robustyaw.errors.ModelError: coefficient 'tau1 + sin(tau2)': unknown name 'sin' at position 7 ...
"""

from __future__ import annotations

import inspect
import math
import re
from collections.abc import Callable, Sequence
from fractions import Fraction
from numbers import Real

import numpy as np

from robustyaw.errors import ModelError
from robustyaw.validation import brief

__all__ = ["Polynomial", "parse", "as_polynomial", "MAX_TEXT", "MAX_POWER", "MAX_DIGITS",
           "MAX_EXPONENT", "MAX_DEPTH", "MAX_TERMS", "MAX_BITS"]

#: Longest coefficient text accepted (characters).
MAX_TEXT = 2000
#: Largest exponent accepted after ``**`` and largest total degree per parameter.
MAX_POWER = 32
#: Most digits in one number literal (mantissa, before and after the point).
MAX_DIGITS = 40
#: Largest decimal exponent (in absolute value) of a number literal (``1e300``).
MAX_EXPONENT = 300
#: Deepest nesting of parentheses, signs and powers in coefficient text.
MAX_DEPTH = 64
#: Most terms of a polynomial, checked before a product or power is expanded.
MAX_TERMS = 20_000
#: Largest size (bits of numerator or denominator) of an exact coefficient.
MAX_BITS = 16_384

_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[A-Za-z_]\w*)"
    r"|(?P<op>\*\*|[-+*/()]))")


class Polynomial:
    """A polynomial in named variables with exact rational coefficients (immutable).

    ``terms`` maps exponent tuples (one entry per name of ``names``) to
    :class:`fractions.Fraction` coefficients; zero terms are dropped.
    """

    __slots__ = ("names", "terms")

    def __init__(self, names: Sequence[str], terms: dict[tuple[int, ...], Fraction]):
        object.__setattr__(self, "names", tuple(names))
        object.__setattr__(self, "terms",
                           {e: Fraction(c) for e, c in terms.items() if c != 0})

    def __setattr__(self, name, value):
        raise AttributeError("Polynomial is immutable")

    @classmethod
    def constant(cls, names: Sequence[str], value) -> Polynomial:
        """The constant ``value``."""
        return cls(names, {(0,) * len(names): Fraction(value)})

    @classmethod
    def variable(cls, names: Sequence[str], name: str) -> Polynomial:
        """The variable ``name``."""
        e = tuple(int(n == name) for n in names)
        return cls(names, {e: Fraction(1)})

    # arithmetic -----------------------------------------------------------
    def _coerce(self, other) -> Polynomial:
        if isinstance(other, Polynomial):
            if other.names != self.names:
                raise ModelError(f"polynomials over different parameters: {self.names} "
                                 f"and {other.names}")
            return other
        if isinstance(other, bool) or not isinstance(other, (Real, Fraction)):
            raise ModelError(f"a coefficient must be a polynomial in the parameters; got an "
                             f"operation with {type(other).__name__} {other!r}")
        try:
            finite = bool(np.isfinite(float(other)))
        except (OverflowError, ValueError):
            finite = False
        if not finite:
            raise ModelError(f"a coefficient must be finite, got {brief(other)}")
        return Polynomial.constant(self.names, Fraction(other))

    def __add__(self, other):
        o = self._coerce(other)
        t = dict(self.terms)
        for e, c in o.terms.items():
            t[e] = t.get(e, Fraction(0)) + c
        return Polynomial(self.names, t)

    __radd__ = __add__

    def __neg__(self):
        return Polynomial(self.names, {e: -c for e, c in self.terms.items()})

    def __pos__(self):
        return self

    def __sub__(self, other):
        return self + (-self._coerce(other))

    def __rsub__(self, other):
        return self._coerce(other) - self

    def __mul__(self, other):
        o = self._coerce(other)
        if len(self.terms) * len(o.terms) > 50 * MAX_TERMS:
            raise ModelError(f"a product of polynomials with {len(self.terms)} and "
                             f"{len(o.terms)} terms expands past the limit of {MAX_TERMS} "
                             "terms")
        if any(a + b > MAX_POWER for a, b in zip(self.degrees(), o.degrees(), strict=True)):
            raise ModelError(f"a coefficient's degree in one parameter exceeds {MAX_POWER}")
        t: dict[tuple[int, ...], Fraction] = {}
        for e1, c1 in self.terms.items():
            for e2, c2 in o.terms.items():
                e = tuple(a + b for a, b in zip(e1, e2, strict=True))
                t[e] = t.get(e, Fraction(0)) + c1 * c2
        out = Polynomial(self.names, t)
        if out.terms and max(max(e, default=0) for e in out.terms) > MAX_POWER:
            raise ModelError(f"a coefficient's degree in one parameter exceeds {MAX_POWER}")
        if len(out.terms) > MAX_TERMS:
            raise ModelError(f"a coefficient expands to {len(out.terms)} terms; the limit is "
                             f"{MAX_TERMS}")
        if _bits(out) > MAX_BITS:
            raise ModelError(f"an exact coefficient needs more than {MAX_BITS} bits")
        return out

    __rmul__ = __mul__

    def __truediv__(self, other):
        o = self._coerce(other)
        if not o.is_constant() or o.constant_value() == 0:
            raise ModelError("division is allowed only by a non-zero constant "
                             "(a quotient of parameters is not a polynomial)")
        return self * (1 / o.constant_value())

    def __rtruediv__(self, other):
        raise ModelError("division by a parameter is not a polynomial operation")

    def __pow__(self, k):
        if isinstance(k, Polynomial) and k.is_constant():
            k = k.constant_value()
        if isinstance(k, bool) or not isinstance(k, (int, Fraction)) or int(k) != k \
                or not 0 <= int(k) <= MAX_POWER:
            raise ModelError(f"exponent must be an integer in [0, {MAX_POWER}], got {k!r}")
        k = int(k)
        if k > 1 and any(d * k > MAX_POWER for d in self.degrees()):
            raise ModelError(f"a coefficient's degree in one parameter exceeds {MAX_POWER} "
                             f"(a power {k} of a polynomial of degrees {self.degrees()})")
        if k > 1 and _bits(self) * k > 2 * MAX_BITS:
            raise ModelError(f"a power {k} of coefficients of {_bits(self)} bits needs more "
                             f"than {MAX_BITS} bits")
        bound = _power_terms(self, k)
        if bound > MAX_TERMS:
            raise ModelError(f"a power {k} of a polynomial with {len(self.terms)} terms can "
                             f"expand to {bound} terms; the limit is {MAX_TERMS}")
        out = Polynomial.constant(self.names, 1)
        for _ in range(int(k)):
            out = out * self
        return out

    def __bool__(self):
        raise ModelError("a coefficient cannot be used in a comparison or condition")

    def __float__(self):
        if self.is_constant():
            return float(self.constant_value())
        raise ModelError("a coefficient that depends on the parameters has no single value "
                         "(functions such as math.sin are not polynomial operations)")

    def __eq__(self, other):
        return isinstance(other, Polynomial) and self.names == other.names \
            and self.terms == other.terms

    def __hash__(self):
        return hash((self.names, tuple(sorted(self.terms.items()))))

    # queries --------------------------------------------------------------
    def is_constant(self) -> bool:
        """True when no parameter appears."""
        return all(not any(e) for e in self.terms)

    def constant_value(self) -> Fraction:
        """The constant term."""
        return self.terms.get((0,) * len(self.names), Fraction(0))

    def is_zero(self) -> bool:
        """True for the zero polynomial."""
        return not self.terms

    def degrees(self) -> tuple[int, ...]:
        """Highest power of each variable."""
        if not self.terms:
            return (0,) * len(self.names)
        return tuple(int(max(e[i] for e in self.terms)) for i in range(len(self.names)))

    def is_multilinear(self) -> bool:
        """True when every variable appears at most to the first power."""
        return max(self.degrees(), default=0) <= 1

    def dense(self, degrees: Sequence[int]) -> np.ndarray:
        """Coefficient tensor ``T[e1, ..., em]`` (float) for the given degree bounds."""
        out = np.zeros(tuple(int(d) + 1 for d in degrees))
        for e, c in self.terms.items():
            out[e] += float(c)
        return out

    def evaluate(self, values) -> float | np.ndarray:
        """Value at ``values`` (a mapping name -> number or array; broadcast)."""
        vals = [np.asarray(values[n], dtype=float) for n in self.names]
        total: float | np.ndarray = 0.0
        for e, c in self.terms.items():
            term: float | np.ndarray = float(c)
            for v, k in zip(vals, e, strict=True):
                if k:
                    term = term * v**k
            total = total + term
        return total if isinstance(total, np.ndarray) else float(total)

    def __repr__(self) -> str:
        if not self.terms:
            return "0"
        parts = []
        for e, c in sorted(self.terms.items(), reverse=True):
            mono = "*".join(n if k == 1 else f"{n}**{k}"
                            for n, k in zip(self.names, e, strict=True) if k)
            parts.append(f"{c}" if not mono else mono if c == 1 else f"{c}*{mono}")
        return " + ".join(parts)


def _bits(p: Polynomial) -> int:
    """Largest bit length of a numerator or denominator of ``p``'s coefficients."""
    return max((max(c.numerator.bit_length(), c.denominator.bit_length())
                for c in p.terms.values()), default=0)


def _power_terms(p: Polynomial, k: int) -> int:
    """An upper bound of the number of terms of ``p**k`` (before expanding it): the
    multisets of ``k`` terms, and the exponent tuples the degrees allow."""
    n = len(p.terms)
    if k == 0 or n == 0:
        return 1
    by_terms = math.comb(n + k - 1, k)
    by_degrees = math.prod(d * k + 1 for d in p.degrees())
    return min(by_terms, by_degrees)


def _number(text: str) -> Fraction:
    """A number literal as an exact rational, its size checked before it is converted."""
    mant, _, exp = text.lower().partition("e")
    digits = sum(ch.isdigit() for ch in mant)
    if digits > MAX_DIGITS:
        raise ModelError(f"a number has {digits} digits; the limit is {MAX_DIGITS}")
    if exp:
        e_digits = exp.lstrip("+-").lstrip("0")
        if len(e_digits) > 4 or int(exp) < -MAX_EXPONENT or int(exp) > MAX_EXPONENT:
            raise ModelError(f"a number's exponent must be in [-{MAX_EXPONENT}, "
                             f"{MAX_EXPONENT}], got e{exp[:12]}{'...' if len(exp) > 12 else ''}")
    value = Fraction(text)              # at most 10**340: cheap once the sizes are checked
    if value and not Fraction(1, 10**MAX_EXPONENT) <= value <= 10**MAX_EXPONENT:
        raise ModelError(f"a number's magnitude must be within 1e-{MAX_EXPONENT} to "
                         f"1e{MAX_EXPONENT}, got {text[:40]}")
    return value


class _Parser:
    def __init__(self, text: str, names: Sequence[str]):
        self.text, self.names = text, tuple(names)
        self.tokens = self._tokenise(text)
        self.i = 0
        self.depth = 0

    def nest(self, pos: int) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self.fail(f"nesting deeper than {MAX_DEPTH} levels", pos)

    def fail(self, msg: str, pos: int | None = None) -> ModelError:
        where = f" at position {pos}" if pos is not None else ""
        return ModelError(f"coefficient {brief(self.text)}: {msg}{where}")

    def _tokenise(self, text: str):
        out, pos = [], 0
        while pos < len(text):
            if text[pos:].strip() == "":
                break
            m = _TOKEN.match(text, pos)
            if not m or m.end() == pos:
                start = pos + len(text[pos:]) - len(text[pos:].lstrip())
                raise self.fail(f"token {text[start]!r} is not allowed (numbers, parameter "
                                "names, + - * / ** and parentheses only)", start)
            kind = m.lastgroup
            start = m.start(kind)
            out.append((kind, m.group(kind), start))
            pos = m.end()
        return out

    def peek(self):
        return self.tokens[self.i] if self.i < len(self.tokens) else (None, None, len(self.text))

    def take(self):
        tok = self.peek()
        self.i += 1
        return tok

    def parse(self) -> Polynomial:
        if not self.tokens:
            raise self.fail("empty expression")
        p = self.expr()
        kind, val, pos = self.peek()
        if kind is not None:
            raise self.fail(f"unexpected {val!r}", pos)
        return p

    def expr(self):
        p = self.term()
        while self.peek()[1] in ("+", "-"):
            op = self.take()[1]
            q = self.term()
            p = p + q if op == "+" else p - q
        return p

    def term(self):
        p = self.unary()
        while self.peek()[1] in ("*", "/"):
            op = self.take()[1]
            q = self.unary()
            p = p * q if op == "*" else p / q
        return p

    def unary(self):
        if self.peek()[1] in ("+", "-"):
            _, op, pos = self.take()
            self.nest(pos)
            p = self.unary()
            self.depth -= 1
            return -p if op == "-" else p
        return self.power()

    def power(self):
        base = self.atom()
        if self.peek()[1] == "**":
            _, _, pos = self.take()
            self.nest(pos)
            k = self.unary()
            self.depth -= 1
            if not k.is_constant():
                raise self.fail("an exponent must be a constant integer", pos)
            return base ** k.constant_value()
        return base

    def atom(self):
        kind, val, pos = self.take()
        if kind == "num":
            try:
                return Polynomial.constant(self.names, _number(val))
            except ModelError as exc:
                raise self.fail(str(exc), pos) from None
        if kind == "name":
            if val not in self.names:
                allowed = ", ".join(self.names) if self.names else "none"
                raise self.fail(f"unknown name {val!r} at position {pos} (allowed: {allowed})")
            return Polynomial.variable(self.names, val)
        if val == "(":
            self.nest(pos)
            p = self.expr()
            self.depth -= 1
            k2, v2, p2 = self.take()
            if v2 != ")":
                raise self.fail("missing ')'", p2)
            return p
        if kind is None:
            raise self.fail("unexpected end of expression")
        raise self.fail(f"unexpected {val!r}", pos)


def parse(text: str, names: Sequence[str]) -> Polynomial:
    """Parse coefficient ``text`` into a :class:`Polynomial` over ``names``."""
    if not isinstance(text, str):
        raise ModelError(f"coefficient text must be a string, got {type(text).__name__}")
    if len(text) > MAX_TEXT:
        raise ModelError(f"coefficient text must be at most {MAX_TEXT} characters, "
                         f"got {len(text)}")
    try:
        return _Parser(text, names).parse()
    except ModelError as exc:
        msg = str(exc)
        if msg.startswith("coefficient "):
            raise
        raise ModelError(f"coefficient {brief(text)}: {msg}") from None


def as_polynomial(value, names: Sequence[str], what: str = "coefficient") -> Polynomial:
    """A number, string, :class:`Polynomial` or callable as a :class:`Polynomial`."""
    names = tuple(names)
    if isinstance(value, Polynomial):
        if value.names != names:
            raise ModelError(f"{what}: polynomial over {value.names}, expected {names}")
        return value
    if isinstance(value, str):
        return parse(value, names)
    if isinstance(value, bool):
        raise ModelError(f"{what} must be a number, string or callable, got a bool")
    if isinstance(value, (Real, Fraction)):
        try:
            finite = bool(np.isfinite(float(value)))
        except (OverflowError, ValueError):
            finite = False
        if not finite or (value != 0 and not 10.0**-MAX_EXPONENT <= abs(float(value))
                          <= 10.0**MAX_EXPONENT):
            raise ModelError(f"{what} must be finite, within 1e-{MAX_EXPONENT} to "
                             f"1e{MAX_EXPONENT} in magnitude, got {brief(value)}")
        return Polynomial.constant(names, Fraction(value))
    if callable(value):
        return _from_callable(value, names, what)
    raise ModelError(f"{what} must be a number, string or callable, got "
                     f"{type(value).__name__}")


def _from_callable(fn: Callable, names: tuple[str, ...], what: str) -> Polynomial:
    try:
        sig = inspect.signature(fn)
        wanted = [p.name for p in sig.parameters.values()
                  if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{what}: cannot read the callable's parameters ({exc})") from None
    unknown = [n for n in wanted if n not in names]
    if unknown:
        raise ModelError(f"{what}: callable parameter {unknown[0]!r} is not a family "
                         f"parameter (allowed: {', '.join(names) or 'none'})")
    args = {n: Polynomial.variable(names, n) for n in wanted}
    try:
        out = fn(**args)
    except ModelError as exc:
        raise ModelError(f"{what}: {exc}") from None
    except Exception as exc:  # noqa: BLE001 - any failure means "not a polynomial"
        raise ModelError(f"{what}: the callable is not a polynomial in the parameters "
                         f"({type(exc).__name__}: {exc})") from None
    return as_polynomial(out, names, what)
