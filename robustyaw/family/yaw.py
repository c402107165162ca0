"""The yaw PD loop as a parametric family: the one place where eq. 18 is written.

Freezing t in the yaw/steering-machine model and closing ``u_c = Kp psi + Kd psi'``
gives (source paper eq. 18, with ``b = -a_psidelta(t) > 0`` the control
effectiveness)::

    p(s) = s^2 D(s) + b (Kp + Kd s),
    D(s) = tau1 tau2^2 s^3 + (tau2^2 + 2 zeta tau1 tau2) s^2 + (tau1 + 2 zeta tau2) s + 1.

Uncertain parameters: ``tau1`` and ``tau2`` (s), ``zeta`` (-) over the actuator box
and ``b`` (1/s^2) over the exact range of ``-a_psidelta`` on the burn window (so
every instant of the window is covered, not a sample of it); gains ``Kp`` (-) and
``Kd`` (s). Every stage that needs a member of the yaw family takes it from here.

Examples
--------
>>> from robustyaw.model.scenario import Scenario
>>> fam = YawFamily.from_scenario(Scenario.paper())
>>> fam.names, fam.gain_names, fam.degree
(('tau1', 'tau2', 'zeta', 'b'), ('Kp', 'Kd'), 5)
>>> fam.coefficients({"tau1": 0.001, "tau2": 0.02, "zeta": 0.4, "b": 1.0},
...                  [1.33, 0.2]).round(8).tolist()
[[4e-07, 0.000416, 0.017, 1.0, 0.2, 1.33]]
"""

from __future__ import annotations

import numpy as np

from robustyaw.errors import ModelError
from robustyaw.family.expr import parse
from robustyaw.family.parametric import ParametricFamily

__all__ = ["YawFamily", "yaw_delay_family", "yaw_family_for", "YAW_P0", "YAW_P1", "YAW_P2",
           "YAW_PARAMS", "YAW_GAINS", "yaw_polynomials", "OVERBOUND_PARAMS", "OVERBOUND_POLYS"]

#: Names of the uncertain parameters, in the order of every yaw-family array.
YAW_PARAMS = ("tau1", "tau2", "zeta", "b")
#: Gain names (Kp dimensionless, Kd in s).
YAW_GAINS = ("Kp", "Kd")
#: ``s^2 D(s)``, highest power first (eq. 18).
YAW_P0 = ("tau1*tau2**2", "tau2**2 + 2*zeta*tau1*tau2", "tau1 + 2*zeta*tau2", "1", "0", "0")
#: Coefficients multiplying Kp and Kd: ``b`` and ``b s``.
YAW_P1 = ("0", "0", "0", "0", "0", "b")
YAW_P2 = ("0", "0", "0", "0", "b", "0")


_POLYS = [[parse(c, YAW_PARAMS) for c in p] for p in (YAW_P0, YAW_P1, YAW_P2)]


def yaw_polynomials(tau1, tau2, zeta, b):
    """Coefficients (highest power first) of ``p0, p1, p2`` with ``p = p0 + Kp p1 + Kd p2``.

    Arrays broadcast; each result has shape ``broadcast(...) + (6,)``. This evaluates
    the strings above: every array form of the yaw family is derived from them.
    """
    vals = dict(zip(YAW_PARAMS, np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                                      for x in (tau1, tau2, zeta, b))),
                    strict=True))
    shape = vals["tau1"].shape
    return tuple(np.stack([np.broadcast_to(c.evaluate(vals), shape) for c in p], axis=-1)
                 for p in _POLYS)


#: Variables of the multilinear over-bound: ``tau2**2`` replaced by an independent ``u``.
OVERBOUND_PARAMS = ("tau1", "tau2", "u", "zeta", "b")


def _overbound(poly):
    """``poly`` over YAW_PARAMS with ``tau2**2 -> u`` (exponents of tau2 are 0 or 2 or 1)."""
    from robustyaw.family.expr import Polynomial

    terms = {}
    for (e1, e2, e3, e4), c in poly.terms.items():
        if e2 > 2:
            raise ModelError("tau2 enters above the second power; no u over-bound")
        key = (e1, e2 if e2 < 2 else 0, 1 if e2 == 2 else 0, e3, e4)
        terms[key] = terms.get(key, 0) + c
    return Polynomial(OVERBOUND_PARAMS, terms)


#: ``p0, p1, p2`` of the over-bound, highest power first (multilinear in its variables).
OVERBOUND_POLYS = tuple(tuple(_overbound(c) for c in p) for p in _POLYS)


class YawFamily(ParametricFamily):
    """The yaw PD loop's family over an actuator box and a range of ``b``."""

    __slots__ = ()

    def __init__(self, tau1, tau2, zeta, b, *, name: str = "yaw PD loop"):
        for key, iv in (("tau1", tau1), ("tau2", tau2), ("zeta", zeta), ("b", b)):
            lo = float(iv[0])
            if not lo > 0:
                raise ModelError(f"`{key}` must be > 0 over its interval, got lower bound {lo!r}")
        super().__init__(YAW_P0, YAW_P1, YAW_P2,
                         params={"tau1": tau1, "tau2": tau2, "zeta": zeta, "b": b},
                         gains=YAW_GAINS, name=name)

    def __reduce__(self):
        return (_rebuild_yaw, (tuple(self.box), self.name))

    @classmethod
    def from_scenario(cls, scenario) -> YawFamily:
        """The scenario's actuator box and the exact range of ``b = -a_psidelta``."""
        return cls(scenario.tau1, scenario.tau2, scenario.zeta, scenario.b_range,
                   name=scenario.name)

    def with_box(self, params) -> YawFamily:
        """The same loop over another box (``params`` may give a subset)."""
        unknown = [n for n in params if n not in self.names]
        if unknown:
            raise ModelError(f"unknown parameter {unknown[0]!r} (family parameters: "
                             f"{', '.join(self.names)})")
        new = {n: params.get(n, b) for n, b in zip(self.names, self.box, strict=True)}
        return YawFamily(new["tau1"], new["tau2"], new["zeta"], new["b"], name=self.name)

    def to_dict(self) -> dict:
        """Plain data (readable by :meth:`from_dict` and :meth:`ParametricFamily.from_dict`)."""
        return super().to_dict()

    @classmethod
    def from_dict(cls, data) -> YawFamily:
        """Read :meth:`to_dict` data of a yaw family: its box and name; the coefficients
        must be the yaw loop's (any other family is read by
        :meth:`ParametricFamily.from_dict`)."""
        generic = ParametricFamily.from_dict(data)
        if sorted(generic.names) != sorted(YAW_PARAMS):
            raise ModelError(f"a yaw family has the parameters {', '.join(YAW_PARAMS)}, got "
                             f"{', '.join(generic.names) or 'none'}")
        box = dict(zip(generic.names, generic.box, strict=True))
        fam = cls(*(box[n] for n in YAW_PARAMS), name=generic.name)
        mine, theirs = fam.to_dict(), generic.to_dict()
        if any(mine[k] != theirs[k] for k in ("p0", "p1", "p2", "gains")):
            raise ModelError("these coefficients are not the yaw loop's; read the family "
                             "with ParametricFamily.from_dict")
        return fam


def _rebuild_yaw(box, name):
    """Unpickling helper."""
    return YawFamily(*box, name=name)


def yaw_delay_family(tau1, tau2, zeta, b, loop_delay, *, name: str = "yaw PD loop, delayed"):
    """The yaw loop with the flight computer's latency ``T`` in ``loop_delay`` (s):

        p(s) = s^2 D(s) + b exp(-s T) (Kp + Kd s)        (eq. 18, the PD terms delayed)

    a :class:`~robustyaw.family.delay.DelayFamily` with parameters ``tau1, tau2, zeta, b, T``.

    Examples
    --------
    >>> fam = yaw_delay_family((0.001, 0.01), (0.01, 0.03), (0.1, 0.4), (1.0, 2.8), (0, 0.02))
    >>> fam.names, fam.delay_names
    (('tau1', 'tau2', 'zeta', 'b', 'T'), ('T',))
    """
    from robustyaw.family.delay import DelayFamily

    for key, iv in (("tau1", tau1), ("tau2", tau2), ("zeta", zeta), ("b", b)):
        if not float(iv[0]) > 0:
            raise ModelError(f"`{key}` must be > 0 over its interval, got lower bound "
                             f"{float(iv[0])!r}")
    zero = ["0"] * len(YAW_P0)
    return DelayFamily(YAW_P0, zero, zero, delayed=[{"delay": "T", "p1": YAW_P1,
                                                     "p2": YAW_P2}],
                       params={"tau1": tau1, "tau2": tau2, "zeta": zeta, "b": b,
                               "T": loop_delay}, gains=YAW_GAINS, name=name)


def yaw_family_for(scenario):
    """The scenario's yaw family: :class:`YawFamily`, or :func:`yaw_delay_family` when
    the scenario has a loop delay."""
    if getattr(scenario, "loop_delay", None) is None:
        return YawFamily.from_scenario(scenario)
    return yaw_delay_family(scenario.tau1, scenario.tau2, scenario.zeta, scenario.b_range,
                            scenario.loop_delay, name=f"{scenario.name} (loop delay)")
