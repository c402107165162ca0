"""Classical and disk margins of the yaw loop over the actuator box and the burn.

The loop is broken at the actuator input (the command ``u_c``). With the steering
machine ``1 / D(s)`` (eq. 11), the frozen yaw plant ``psi = a / s^2 delta`` (a < 0) and
the PD law ``u_c = Kp psi + Kd psi'``, the characteristic equation
``s^2 D(s) - a (Kp + Kd s) = 0`` is ``1 + L(s) = 0`` with the loop transfer function

    L(s) = -a (Kp + Kd s) / (s^2 D(s)).

(The loop is scalar, so the same L is seen at the sensor; the break point fixes what a
gain margin multiplies: the command to the steering machine.) For every member of a
sample of the frozen-time family (box corners, an interior grid, instants across the
burn and the extremes of ``a``) and a gain pair:

- gain margins: at every phase crossover (``L(jw)`` real and negative), ``1 / |L|``;
  the *upper* margin is the smallest above 1, the *lower* (gain-reduction) margin the
  largest below 1 (0 when reducing the gain never destabilises);
- phase margin ``180 deg + arg L(jw_c)`` at every gain crossover ``|L(jw_c)| = 1`` (the
  smallest over the crossovers), and the delay margin ``PM / w_c`` (the smallest);
- disk margin ``alpha = 1 / max_w |S(jw) + (sigma - 1) / 2|`` with ``S = 1 / (1 + L)``
  and skew ``sigma`` (0: balanced, the symmetric disk ``(S - T) / 2``; 1: ``S``; -1:
  ``T``), and the disk-based gain and phase margins it guarantees.

Crossovers are located on a logarithmic frequency grid and refined by bisection; the
disk-margin peak by golden-section search around the grid maximum. The figures are
**sampled evidence** (finitely many members, a frequency grid), not a bound over the box.
Members whose frozen closed loop is unstable get every margin 0.

References
----------
Seiler, Packard and Gahinet, "An introduction to disk margins", IEEE Control Systems
Magazine 40(5), 2020 (skewed disk margin, eqs. for the disk-based gain and phase margins).
Walton and Marshall, "Direct method for TDS stability analysis", IEE Proceedings D 134(2),
1987 (roots of a single-delay loop cross the imaginary axis only at the gain crossovers).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from robustyaw.analyses.polynomials import roots
from robustyaw.errors import ModelError
from robustyaw.family.frozen import (
    actuator_coefficients,
    actuator_samples,
    characteristic_coefficients,
)
from robustyaw.sim.delayed import check_loop_delay, loop_delay_of

__all__ = ["loop_response", "loop_transfer_function", "disk_margin_figures", "BoxMargins",
           "box_margins", "screening_margins"]

_GOLD = (np.sqrt(5.0) - 1.0) / 2.0


def loop_response(tau1, tau2, zeta, a, kp, kd, omega) -> np.ndarray:
    """``L(j omega)`` broadcast over the member arrays, frequencies last.

    Examples
    --------
    At low frequency the double integrator dominates, ``L ~ a Kp / w^2`` (negative real):

    >>> L = loop_response(0.001, 0.02, 0.4, -1.4, 1.33, 0.2, [1e-3])
    >>> round(float(L[0].real / (-1.4 * 1.33 / 1e-6)), 4)
    1.0
    """
    return _response(actuator_coefficients(tau1, tau2, zeta), a, kp, kd, omega)


def _response(q, a, kp, kd, omega) -> np.ndarray:
    """:func:`loop_response` from the actuator coefficients ``q = (q3, q2, q1)``."""
    q3, q2, q1 = q
    a, kp, kd = (np.asarray(x, float) for x in (a, kp, kd))
    s = 1j * np.asarray(omega, float)
    ex = (...,) + (None,)
    D = ((q3[ex] * s + q2[ex]) * s + q1[ex]) * s + 1.0
    return -a[ex] * (kp[ex] + kd[ex] * s) / (s * s * D)


def loop_transfer_function(tau1, tau2, zeta, a, kp, kd):
    """``L(s)`` of one member as a python-control ``TransferFunction`` (for cross-checks)."""
    import control

    q3, q2, q1 = (float(q) for q in actuator_coefficients(tau1, tau2, zeta))
    return control.tf([-a * kd, -a * kp], [q3, q2, q1, 1.0, 0.0, 0.0])


def disk_margin_figures(alpha, skew: float = 0.0):
    """Disk-based gain margin (dB) and phase margin (deg) guaranteed by disk margin ``alpha``.

    The disk of gains ``(1 + (1 - sigma)/2 delta) / (1 - (1 + sigma)/2 delta)``,
    ``|delta| < alpha``, meets the real axis at ``gamma_min`` and ``gamma_max``; the gain
    margin is ``min(1 / gamma_min, gamma_max)`` and the phase margin
    ``arccos((1 + gamma_min gamma_max) / (gamma_min + gamma_max))`` (Seiler et al. 2020;
    the same formulas as python-control's ``disk_margins``).

    Examples
    --------
    >>> gm, pm = disk_margin_figures(0.5)
    >>> round(float(gm), 3), round(float(pm), 2)        # (2 + 0.5)/(2 - 0.5) = 5/3
    (4.437, 28.07)
    """
    alpha = np.asarray(alpha, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        gmin = (1 - 0.5 * alpha * (1 - skew)) / (1 + 0.5 * alpha * (1 + skew))
        gmax = (1 + 0.5 * alpha * (1 - skew)) / (1 - 0.5 * alpha * (1 + skew))
        gmax = np.where(gmax <= 0, np.inf, gmax)
        gm = 20 * np.log10(np.minimum(np.where(gmin > 0, 1 / gmin, np.inf), gmax))
        c = (1 + gmin * gmax) / (gmin + gmax)
        pm = np.where(np.isinf(gmax), 90.0,
                      np.where(np.abs(c) >= 1, np.inf, np.degrees(np.arccos(np.clip(c, -1, 1)))))
    return np.where(np.isnan(gm), np.inf, gm), pm


def _bisect(f, lo, hi, iterations=50):
    """Vectorised bisection in log-frequency for sign changes of ``f`` on ``[lo, hi]``."""
    flo = f(lo)
    for _ in range(iterations):
        mid = np.sqrt(lo * hi)
        fm = f(mid)
        left = np.sign(fm) == np.sign(flo)
        lo = np.where(left, mid, lo)
        flo = np.where(left, fm, flo)
        hi = np.where(left, hi, mid)
    return np.sqrt(lo * hi)


def _golden_max(f, lo, hi, iterations=60):
    """Vectorised golden-section search for a maximum of ``f`` on ``[lo, hi]`` (in log w)."""
    a, b = np.log(lo), np.log(hi)
    c, d = b - _GOLD * (b - a), a + _GOLD * (b - a)
    fc, fd = f(np.exp(c)), f(np.exp(d))
    for _ in range(iterations):
        left = fc > fd                    # the maximum lies in [a, d]
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        x = np.where(left, b - _GOLD * (b - a), a + _GOLD * (b - a))
        fx = f(np.exp(x))
        c, d, fc, fd = (np.where(left, x, d), np.where(left, c, x),
                        np.where(left, fx, fd), np.where(left, fc, fx))
    w = np.exp(0.5 * (a + b))
    return w, f(w)


def _crossings(g, omega):
    """(member, grid index) of sign changes of ``g`` between consecutive frequencies."""
    sg = np.sign(g)
    m, i = np.nonzero(sg[:, :-1] * sg[:, 1:] < 0)
    return m, i


def _member_margins(t1, t2, z, a, kp, kd, omega, skew, delay=0.0):
    """Margins of every member (1-D arrays ``t1, t2, z, a``) on the grid ``omega``, of
    the loop ``L(jw) exp(-jwT)`` with the loop delay ``T = delay`` (s)."""
    m = t1.size
    kp = np.broadcast_to(np.asarray(kp, float), t1.shape)
    kd = np.broadcast_to(np.asarray(kd, float), t1.shape)
    q = actuator_coefficients(t1, t2, z)       # once: every member's D(s), elementwise
    L = _response(q, a, kp, kd, omega) * np.exp(-1j * omega * delay)

    def members(idx):   # the members' data, gathered once per search (not per iteration)
        return tuple(qi[idx] for qi in q), a[idx], kp[idx], kd[idx]

    def at0(g, w):
        return _response(*g, w[:, None])[:, 0]

    def at(g, w):
        return at0(g, w) * np.exp(-1j * w * delay)

    out = {k: np.full(m, np.inf) for k in ("gm_upper", "pm", "delay")}
    out["gm_lower"] = np.zeros(m)
    out["wgc"] = np.full(m, np.nan)
    # gain crossovers |L| = 1
    mi, ii = _crossings(np.log(np.abs(L)), omega)
    if mi.size:
        g = members(mi)
        wc = _bisect(lambda w: np.log(np.abs(at(g, w))), omega[ii], omega[ii + 1])
        pm = np.degrees(np.angle(-at0(g, wc)))
        if delay:   # the first delay at which a root crosses at w_c is PM mod 360 / w_c
            pm = np.mod(pm, 360.0) - np.degrees(wc * delay)
        dm = np.where(pm > 0, np.radians(pm) / wc, 0.0)
        order = np.lexsort((pm, mi))            # smallest phase margin of each member first
        first = order[np.r_[True, mi[order][1:] != mi[order][:-1]]]
        out["pm"][mi[first]] = pm[first]
        out["wgc"][mi[first]] = wc[first]
        np.minimum.at(out["delay"], mi, dm)
    # phase crossovers: Im L = 0 with Re L < 0
    mi, ii = _crossings(L.imag, omega)
    neg = (L.real[mi, ii] < 0) & (L.real[mi, ii + 1] < 0)
    mi, ii = mi[neg], ii[neg]
    if mi.size:
        g = members(mi)
        wp = _bisect(lambda w: at(g, w).imag, omega[ii], omega[ii + 1])
        gm = -1.0 / at(g, wp).real
        up, low = gm > 1, gm < 1
        np.minimum.at(out["gm_upper"], mi[up], gm[up])
        np.maximum.at(out["gm_lower"], mi[low], gm[low])
    # disk margin: 1 / max |S + (skew - 1)/2|
    shift = 0.5 * (skew - 1.0)
    h = np.abs(1.0 / (1.0 + L) + shift)
    k = np.argmax(h, axis=1)
    lo = omega[np.maximum(k - 1, 0)]
    hi = omega[np.minimum(k + 1, omega.size - 1)]
    rows = np.arange(m)
    g = members(rows)
    _, peak = _golden_max(lambda w: np.abs(1.0 / (1.0 + at(g, w)) + shift), lo, hi)
    peak = np.maximum(peak, h[rows, k])
    out["disk_alpha"] = 1.0 / peak
    out["disk_gm_db"], out["disk_pm_deg"] = disk_margin_figures(out["disk_alpha"], skew)
    return out


_FIELDS = {  # name -> (label, unit, worst is the minimum?)
    "gm_upper": ("upper gain margin", "x", True),
    "gm_lower": ("lower gain margin (gain reduction)", "x", False),
    "pm": ("phase margin", "deg", True),
    "delay": ("delay margin (beyond the loop delay)", "s", True),
    "disk_alpha": ("disk margin alpha", "-", True),
    "disk_gm_db": ("disk-based gain margin", "dB", True),
    "disk_pm_deg": ("disk-based phase margin", "deg", True),
}


@dataclass(frozen=True)
class BoxMargins:
    """Classical and disk margins of one gain pair over sampled members of the family.

    Attributes
    ----------
    kp, kd : float
    skew : float
        Disk-margin skew sigma (0 balanced, 1 sensitivity S, -1 complementary T).
    members : numpy.ndarray, shape (n, 5)
        (tau1, tau2, zeta, t, a) of each member (t in s, a = a_psidelta(t) or an extreme
        of the widened range).
    stable : numpy.ndarray of bool, shape (n,)
        Frozen closed loop stable (roots of the characteristic polynomial).
    values : dict[str, numpy.ndarray]
        Per-member margins: ``gm_upper``, ``gm_lower`` (absolute ratios), ``pm`` (deg),
        ``wgc`` (rad/s, the crossover of ``pm``), ``delay`` (s), ``disk_alpha``,
        ``disk_gm_db`` (dB), ``disk_pm_deg`` (deg). Unstable members: all 0.
    omega : numpy.ndarray
        The frequency grid (rad/s).
    loop_delay : float
        The loop delay ``T`` (s) of the margins: every figure is of ``L(jw) exp(-jwT)``
        (the phase margin lowered by ``w_c T``; ``delay`` is then the further delay the
        member tolerates), and ``stable`` of the delayed closed loop. 0: undelayed.
    """

    kp: float
    kd: float
    skew: float
    members: np.ndarray
    stable: np.ndarray
    values: dict[str, np.ndarray]
    omega: np.ndarray
    loop_delay: float = 0.0

    def worst(self, name: str) -> tuple[float, dict[str, float]]:
        """Worst value of margin ``name`` and the member that has it."""
        if name not in _FIELDS:
            raise KeyError(f"unknown margin {name!r}; allowed: {list(_FIELDS)}")
        v = self.values[name]
        i = int(np.argmin(v) if _FIELDS[name][2] else np.argmax(v))
        t1, t2, z, t, a = self.members[i]
        return float(v[i]), {"tau1": float(t1), "tau2": float(t2), "zeta": float(z),
                             "t": float(t), "a": float(a)}

    def worst_index(self, name: str) -> int:
        """Index (into ``members``) of the member with the worst margin ``name``."""
        if name not in _FIELDS:
            raise KeyError(f"unknown margin {name!r}; allowed: {list(_FIELDS)}")
        v = self.values[name]
        return int(np.argmin(v) if _FIELDS[name][2] else np.argmax(v))

    def loop(self, i: int, omega) -> np.ndarray:
        """``L(j omega)`` of member ``i`` with these gains (loop broken at the actuator input)."""
        t1, t2, z, _, a = self.members[int(i)]
        w = np.asarray(omega, float).reshape(-1)
        return np.asarray(loop_response(t1, t2, z, a, self.kp, self.kd, w)).reshape(-1) \
            * np.exp(-1j * w * self.loop_delay)

    def summary(self) -> str:
        """Worst margins with the member that sets each."""
        lines = [f"Margins over {len(self.members)} sampled members (loop broken at the "
                 f"actuator input), Kp={self.kp:.4g}, Kd={self.kd:.4g}, disk skew "
                 f"{self.skew:g}{self._delay_note()} [sampled evidence]; "
                 f"{int((~self.stable).sum())} unstable"]
        for name, (label, unit, _) in _FIELDS.items():
            v, mem = self.worst(name)
            who = ", ".join(f"{k}={x:.4g}" for k, x in mem.items())
            lines.append(f"  worst {label}: {v:.4g} {unit}  ({who})")
        return "\n".join(lines)

    def _delay_note(self) -> str:
        return f", loop delay {self.loop_delay:g} s" if self.loop_delay else ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready worst values and members."""
        worst = {}
        for name, (label, unit, _) in _FIELDS.items():
            v, mem = self.worst(name)
            worst[name] = {"label": label, "unit": unit,
                           "value": v if np.isfinite(v) else None, "member": mem}
        return {"kind": "sampled evidence (finitely many members, frequency grid)",
                "kp": self.kp, "kd": self.kd, "skew": self.skew,
                "loop_break": "actuator input", "loop_delay_s": self.loop_delay,
                "n_members": int(len(self.members)),
                "n_unstable": int((~self.stable).sum()), "worst": worst,
                "omega_range": [float(self.omega[0]), float(self.omega[-1])],
                "n_omega": int(self.omega.size)}

    def plot(self, ax=None):
        """Nyquist curves near -1: every member (grey), the worst disk-margin member (red)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 5))
        w = self.omega
        m = self.members
        L = loop_response(m[:, 0], m[:, 1], m[:, 2], m[:, 4], self.kp, self.kd, w) \
            * np.exp(-1j * w * self.loop_delay)
        step = max(1, len(m) // 60)
        for row in L[::step]:
            ax.plot(row.real, row.imag, color="0.7", lw=0.5)
        i = int(np.argmin(self.values["disk_alpha"]))
        ax.plot(L[i].real, L[i].imag, color="C3", lw=1.5,
                label="worst disk-margin member: tau1={:.3g}, tau2={:.3g}, zeta={:.3g}, "
                      "t={:.3g}".format(*m[i, :4]))
        th = np.linspace(0, 2 * np.pi, 200)
        ax.plot(np.cos(th), np.sin(th), "k:", lw=0.8, label="unit circle")
        ax.plot([-1], [0], "k+", ms=12)
        ax.set_xlim(-3, 1)
        ax.set_ylim(-2, 2)
        ax.set_aspect("equal")
        ax.set_xlabel("Re L(jw)")
        ax.set_ylabel("Im L(jw)")
        ax.set_title(f"Loop at the actuator input{self._delay_note()}, Kp={self.kp:.3g}, "
                     f"Kd={self.kd:.3g}: "
                     f"worst disk margin {self.values['disk_alpha'][i]:.3f}\n"
                     "(sampled members, sampled evidence)", fontsize=9)
        ax.legend(fontsize=7, loc="lower left")
        ax.grid(alpha=0.3)
        return ax


def _members(scenario, n_grid, n_times):
    acts = np.unique(np.vstack([
        actuator_samples(scenario.tau1, scenario.tau2, scenario.zeta, "vertices"),
        actuator_samples(scenario.tau1, scenario.tau2, scenario.zeta, "grid", n_grid)]), axis=0)
    v = scenario.vehicle
    t0, t1 = scenario.t
    dense = np.linspace(t0, t1, 401)
    a_dense = np.asarray(v.a_psidelta(dense), float)
    times = np.unique(np.concatenate([np.linspace(t0, t1, n_times),
                                      [dense[np.argmin(a_dense)], dense[np.argmax(a_dense)]]]))
    ta = [(t, float(v.a_psidelta(t))) for t in times]
    if scenario.a_rel_error > 0:
        lo, hi = scenario.a_range
        ta += [(dense[np.argmin(a_dense)], lo), (dense[np.argmax(a_dense)], hi)]
    ta = np.array(ta)
    rep = np.repeat(acts, len(ta), axis=0)
    return np.column_stack([rep, np.tile(ta, (len(acts), 1))])


def box_margins(
    scenario,
    kp: float,
    kd: float,
    *,
    n_grid: int = 5,
    n_times: int = 9,
    skew: float = 0.0,
    omega=None,
    n_omega: int = 3000,
    loop_delay: float | None = None,
) -> BoxMargins:
    """Gain, phase, delay and disk margins of ``(kp, kd)`` over sampled members.

    Parameters
    ----------
    scenario : Scenario
        Actuator box, burn window (and relative error on ``a``).
    kp, kd : float
        The gain pair.
    n_grid : int
        Points per actuator parameter of the interior grid (the 8 corners always).
    n_times : int
        Instants across the burn window (the extremes of ``a`` always).
    skew : float
        Disk-margin skew sigma in [-1, 1]; 0 is the balanced (symmetric) disk.
    omega : array_like, optional
        Frequency grid (rad/s); default ``n_omega`` log-spaced points from 1e-3 rad/s to
        30 / min(tau1_lo, tau2_lo).
    loop_delay : float, optional
        The loop delay (s) the margins are of (``L(jw) exp(-jwT)``); default the
        scenario's worst one (:func:`robustyaw.sim.delayed.loop_delay_of`: the upper end
        of ``loop_delay``, 0 without one). A member counts as stable when it is for every
        delay in ``[0, loop_delay]`` (crossing delays ``PM / w_c``, see ``_stable``).

    Examples
    --------
    >>> from robustyaw import Scenario
    >>> m = box_margins(Scenario.paper(), 1.33, 0.2, n_grid=2, n_times=3)
    >>> bool(m.stable.all()) and 0 < m.worst("disk_alpha")[0] < 1
    True
    """
    skew = float(skew)
    if not -1.0 <= skew <= 1.0:
        raise ModelError(f"`skew` must be in [-1, 1], got {skew!r}")
    kp, kd = float(kp), float(kd)
    if not (np.isfinite(kp) and np.isfinite(kd)):
        raise ModelError(f"`kp` and `kd` must be finite, got {kp!r}, {kd!r}")
    mem = _members(scenario, int(n_grid), int(n_times))
    if omega is None:
        top = 30.0 / min(scenario.tau1[0], scenario.tau2[0])
        omega = np.logspace(-3, np.log10(top), int(n_omega))
    omega = np.asarray(omega, float)
    if omega.ndim != 1 or omega.size < 3 or np.any(omega <= 0) or np.any(np.diff(omega) <= 0):
        raise ModelError("`omega` must be an increasing 1-D grid of >= 3 positive "
                         "frequencies (rad/s)")
    delay = loop_delay_of(scenario) if loop_delay is None else check_loop_delay(loop_delay)
    t1, t2, z, _, a = mem.T
    vals = _member_margins(t1, t2, z, a, kp, kd, omega, skew, delay)
    stable = _stable(t1, t2, z, a, kp, kd, delay, vals["pm"])
    for key in vals:
        if key != "wgc":
            vals[key] = np.where(stable, vals[key], 0.0)
    return BoxMargins(kp, kd, skew, mem, stable, vals, omega, delay)


def _stable(t1, t2, z, a, kp, kd, delay: float, pm=None) -> np.ndarray:
    """Closed-loop stability of each member for every loop delay in ``[0, delay]``.

    The undelayed loop by its roots. A root of ``1 + L(s) exp(-s theta)`` reaches the
    imaginary axis only at a gain crossover ``jw_c`` (``|L| = 1``; ``L(0)`` is infinite),
    first at ``theta = (PM mod 360 deg) / w_c``, so a stable undelayed member stays stable
    for every delay up to ``delay`` exactly when every crossover's phase margin ``pm``
    at that delay (from :func:`_member_margins`) is positive (the direct method of
    Walton and Marshall, 1987; cross-checked by the argument principle in the tests)."""
    p0, p1, p2 = characteristic_coefficients(t1, t2, z, a)
    kp, kd = (np.asarray(k, float).reshape(-1, 1) for k in (kp, kd))
    stable = roots(p0 + kp * p1 + kd * p2).real.max(axis=1) < 0
    return stable if delay == 0.0 else stable & (np.asarray(pm) > 0.0)


def screening_margins(scenario, kp, kd, *, n_omega: int = 240, chunk: int = 20000,
                      loop_delay: float | None = None):
    """Worst phase margin, upper gain margin and disk margin of many gain pairs (design search).

    Over a small sample of the family: the 8 box corners at the smallest, middle and
    largest a_psidelta of the window (widened by the scenario's relative error), on an
    ``n_omega``-point grid refined by bisection and golden section as in
    :func:`box_margins`. Sampled evidence, for screening; the recommended pair is checked
    with :func:`box_margins` on a finer sample. ``loop_delay`` as in :func:`box_margins`
    (default the scenario's worst loop delay).

    Returns
    -------
    dict of numpy.ndarray
        ``pm`` (deg), ``gm_upper`` (ratio), ``disk_alpha``, each of shape ``(n_pairs,)``;
        0 when a sampled member is unstable.

    Examples
    --------
    >>> from robustyaw import Scenario
    >>> m = screening_margins(Scenario.paper(), [1.33, 0.81], [0.2, 0.38])
    >>> bool(m["pm"][1] > m["pm"][0] > 0)
    True
    """
    kp, kd = np.broadcast_arrays(np.atleast_1d(np.asarray(kp, float)).ravel(),
                                 np.atleast_1d(np.asarray(kd, float)).ravel())
    acts = actuator_samples(scenario.tau1, scenario.tau2, scenario.zeta, "vertices")
    lo, hi = scenario.a_range
    a = np.array([lo, 0.5 * (lo + hi), hi])
    mem = np.column_stack([np.repeat(acts, len(a), axis=0), np.tile(a, len(acts))])
    top = 30.0 / min(scenario.tau1[0], scenario.tau2[0])
    omega = np.logspace(-3, np.log10(top), int(n_omega))
    nm = len(mem)
    delay = loop_delay_of(scenario) if loop_delay is None else check_loop_delay(loop_delay)
    out = {k: np.empty(kp.size) for k in ("pm", "gm_upper", "disk_alpha")}
    per = max(1, int(chunk) // nm)
    for s in range(0, kp.size, per):
        p, d = kp[s:s + per], kd[s:s + per]
        k = p.size
        t1, t2, z, aa = (np.tile(mem[:, i], k) for i in range(4))
        pp, dd = np.repeat(p, nm), np.repeat(d, nm)
        vals = _member_margins(t1, t2, z, aa, pp, dd, omega, 0.0, delay)
        stable = _stable(t1, t2, z, aa, pp, dd, delay, vals["pm"])
        for key in out:
            v = np.where(stable, vals[key], 0.0).reshape(k, nm)
            out[key][s:s + k] = v.min(axis=1)
    return out


def certified_delay(scenario, kp, kd, *, t_max: float = 1.0, tol: float = 0.002,
                    max_steps: int = 14) -> dict[str, Any]:
    """Certified delay margin of ``(kp, kd)`` over the scenario's whole box and burn
    window, re-checked in ball arithmetic before it is reported, beside the sampled
    ``PM / w_c`` (:func:`box_margins`) kept as evidence.

    The proof (:func:`robustyaw.region.delay_margin.certified_delay_margin`): every member
    ``s^2 D(s) + b exp(-sT)(Kp + Kd s)`` is stable for every loop delay
    ``T in [0, certified_s]``; the budget is ``max_steps`` engine proofs (a bisection).

    Returns
    -------
    dict
        ``certified_s`` (None when nothing was proven or the re-check failed),
        ``not_certified_s`` (smallest delay tried that failed; None when none failed),
        ``verified`` (bool), ``steps``, ``n_boxes``.

    Examples
    --------
    >>> from robustyaw import Scenario
    >>> d = certified_delay(Scenario.paper(), 1.33, 0.2)
    >>> d["verified"], 0.10 < d["certified_s"] < 0.12
    (True, True)
    """
    from robustyaw.family.yaw import YawFamily
    from robustyaw.region.delay_margin import certified_delay_margin

    dm = certified_delay_margin(scenario, (kp, kd), t_max=t_max, tol=tol,
                                max_steps=max_steps)
    ok = bool(np.isfinite(dm.value)
              and dm.verify(YawFamily.from_scenario(scenario), (kp, kd), rigorous=True))
    return {"certified_s": float(dm.value) if ok else None,
            "not_certified_s": float(dm.upper) if np.isfinite(dm.upper) else None,
            "verified": ok, "steps": int(dm.steps),
            "n_boxes": None if dm.certificate is None else int(dm.certificate.n_boxes)}
