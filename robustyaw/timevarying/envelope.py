"""Certified finite-burn envelope: peak |delta|, peak |delta'| and |psi(t1)| over the actuator box.

For one gain pair, every steering machine of the scenario's box (``tau1``, ``tau2``,
``zeta`` constant during the burn), the vehicle's ``a_psidelta(t)`` within its relative
error band, the disturbance ``M_z(t)`` and the vehicle's initial state applied at the
window's start ``t0``, :func:`burn_envelope` returns sound upper bounds on

- the peak engine deflection ``max |delta(t)|`` over ``[t0, t1]``,
- the peak deflection rate ``max |delta'(t)|``,
- the attitude at the end of the window ``|psi(t1)|``,

by validated reachability and branch and bound over the actuator box: on each
sub-box, a second-order Taylor model in the steering-machine parameters around the
centre member, integrated by a Taylor series method whose defect is bounded a
posteriori, with a rigorous third-order remainder (Gronwall's lemma in a weighted
norm whose log-norm is certified at the vertices of the sub-box);
:mod:`robustyaw.timevarying.envelope_core` states the method. The sub-box with the
largest bounds relative to the best simulated sub-box centre are bisected until every
bound is within ``tol`` of it or the budget of boxes (work, never seconds) is spent: identical
runs give identical certificates.

:meth:`EnvelopeCertificate.verify` re-derives every bound from the stored tiling,
weight and log-norm bounds (no optimisation solver: the nominal Taylor polynomials are
recomputed by the same deterministic recursion and their defect proven) against the
claim it is used for; ``rigorous=True`` proves the vertex inequalities and the norms of
the weight in python-flint balls.

References
----------
W. Tucker, *Validated Numerics*, Princeton University Press, 2011, ch. 6.
S. Boyd, L. El Ghaoui, E. Feron, V. Balakrishnan, *Linear Matrix Inequalities in System
and Control Theory*, SIAM, 1994, section 5.1.
M. Althoff, *Reachability Analysis and its Application to the Safety Assessment of
Autonomous Cars*, PhD thesis, TU Munich, 2010, ch. 3 (linear systems with uncertain
parameters).
"""

from __future__ import annotations

import enum
import functools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robustyaw.analyses.verification import Check, VerificationReport
from robustyaw.errors import CertificateError
from robustyaw.model.scenario import Scenario
from robustyaw.timevarying import envelope_core as core
from robustyaw.timevarying.envelope_checks import log_norms, weight_norms
from robustyaw.timevarying.envelope_modal import metzler, modal_data, modal_transform
from robustyaw.timevarying.envelope_weight import common_weight
from robustyaw.validation import finite_float

__all__ = ["EnvelopeClaim", "EnvelopeCertificate", "EnvelopeStatus", "burn_envelope"]

DEFAULT_MAX_BOXES = 160
"""Default budget: sub-boxes evaluated by the branch and bound."""
N_SEG = 8
DEGREE = 20
SAMPLES = 16
SPLIT_FRACTION = 0.34     # share of the sub-boxes bisected per round (the largest bounds)
STEP_NORM = 4.0          # step x (largest rate of the loop matrix)
OUTPUTS = ("delta", "delta_rate", "psi_t1")


class EnvelopeStatus(enum.Enum):
    """Outcome of :func:`burn_envelope`."""

    CERTIFIED = "certified"
    NOT_CERTIFIED = "not certified"


def _floats(x, name: str) -> tuple[float, ...]:
    return tuple(finite_float(v, name, CertificateError) for v in x)


@dataclass(frozen=True)
class EnvelopeClaim:
    """What an envelope is about: box, window, a band, gains, initial state, vehicle data.

    Attributes
    ----------
    box : ((float, float), (float, float), (float, float))
        ``tau1`` (s), ``tau2`` (s), ``zeta`` intervals.
    window : (float, float)
        Burn window ``[t0, t1]`` (s); the initial state is applied at ``t0``.
    a_rel_error : float
        Relative error band of ``a_psidelta``: ``|a - a_nom(t)| <= e |a_nom(t)|`` at every t.
    gains : (float, float)
        ``(Kp, Kd)``.
    x0 : (float, float)
        ``(psi0, psi'0)`` at ``t0`` (rad, rad/s); deflection and its rates start at 0.
    a_coefficients, mz_coefficients : tuple of float
        ``a_psidelta(t)`` and ``M_z(t)`` (ascending powers of t, s).
    """

    box: tuple[tuple[float, float], ...]
    window: tuple[float, float]
    a_rel_error: float
    gains: tuple[float, float]
    x0: tuple[float, float]
    a_coefficients: tuple[float, ...]
    mz_coefficients: tuple[float, ...]

    def __post_init__(self) -> None:
        box = tuple(_floats(iv, "box") for iv in self.box)
        if len(box) != 3 or any(len(iv) != 2 or not 0 < iv[0] <= iv[1] for iv in box):
            raise CertificateError(f"`box` must be three intervals 0 < lo <= hi, got {self.box!r}")
        window = _floats(self.window, "window")
        if len(window) != 2 or not window[0] < window[1]:
            raise CertificateError(f"`window` must be (t0, t1) with t0 < t1, got {self.window!r}")
        e = finite_float(self.a_rel_error, "a_rel_error", CertificateError)
        if not 0.0 <= e < 1.0:
            raise CertificateError(f"`a_rel_error` must be in [0, 1), got {e!r}")
        gains = _floats(self.gains, "gains")
        x0 = _floats(self.x0, "x0")
        if len(gains) != 2 or len(x0) != 2:
            raise CertificateError("`gains` and `x0` must be pairs of numbers")
        for name in ("a_coefficients", "mz_coefficients"):
            c = _floats(getattr(self, name), name)
            if not 1 <= len(c) <= 64:
                raise CertificateError(f"`{name}` must hold 1 to 64 coefficients, got {len(c)}")
            object.__setattr__(self, name, c)
        for name, v in (("box", box), ("window", window), ("a_rel_error", e), ("gains", gains),
                        ("x0", x0)):
            object.__setattr__(self, name, v)

    @classmethod
    def of(cls, scenario: Scenario, gains) -> EnvelopeClaim:
        """The claim of ``scenario`` (its box, window, a band, vehicle) for ``gains``."""
        if not isinstance(scenario, Scenario):
            raise CertificateError(f"`scenario` must be a Scenario, got {type(scenario).__name__}")
        v = scenario.vehicle
        return cls(scenario.actuator_box, scenario.t, scenario.a_rel_error, tuple(gains),
                   (v.psi0, v.psi_rate0), v.coefficients["a_psidelta"], v.coefficients["M_z"])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        return {"box": [list(b) for b in self.box], "window": list(self.window),
                "a_rel_error": self.a_rel_error, "gains": list(self.gains), "x0": list(self.x0),
                "a_coefficients": list(self.a_coefficients),
                "mz_coefficients": list(self.mz_coefficients)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> EnvelopeClaim:
        """Inverse of :meth:`to_dict`."""
        try:
            return cls(tuple(tuple(b) for b in d["box"]), tuple(d["window"]), d["a_rel_error"],
                       tuple(d["gains"]), tuple(d["x0"]), tuple(d["a_coefficients"]),
                       tuple(d["mz_coefficients"]))
        except (KeyError, TypeError) as exc:
            raise CertificateError(f"malformed envelope claim: {exc}") from None

    def covered_by(self, other: EnvelopeClaim) -> list[Check]:
        """Checks that a certificate claiming ``other`` covers this claim."""
        def ok(name, cond):
            return Check(f"claim: {name}", 0.0 if cond else 1.0, 0.0, bool(cond))

        box = all(o[0] <= c[0] and c[1] <= o[1] for c, o in zip(self.box, other.box, strict=True))
        return [ok("certificate box contains the claimed box", box),
                ok("window equal", self.window == other.window),
                ok("a band contains the claimed band", other.a_rel_error >= self.a_rel_error),
                ok("gains equal", self.gains == other.gains),
                ok("initial state equal", self.x0 == other.x0),
                ok("a_psidelta(t) and M_z(t) equal",
                   self.a_coefficients == other.a_coefficients
                   and self.mz_coefficients == other.mz_coefficients)]


def _grid_shape(claim: EnvelopeClaim) -> tuple[int, int]:
    (t1a, _), (t2a, _), (_, zb) = claim.box
    kp, kd = claim.gains
    g, w = 1.0 / t1a, 1.0 / t2a
    rate = g + w * (abs(kp) + abs(kd) + 2.0 + 2.0 * zb) + abs(kd) + 1.0
    n = max(N_SEG, math.ceil((claim.window[1] - claim.window[0]) * rate / STEP_NORM))
    return N_SEG, math.ceil(n / N_SEG)


@dataclass(frozen=True, eq=False)  # holds arrays: identity equality
class EnvelopeCertificate:
    """Certified bounds on peak |delta|, peak |delta'| and |psi(t1)| over a box of actuators.

    Attributes
    ----------
    claim : EnvelopeClaim
        What is covered.
    status : EnvelopeStatus
    reason : str
        Why not certified (empty otherwise).
    boxes : numpy.ndarray, shape (B, 3, 2)
        Sub-boxes (tau1, tau2, zeta) tiling the claim's box.
    weight : numpy.ndarray, shape (5, 5)
        ``T`` of the norm ``|v|_P = |T v|_2`` (natural coordinates).
    mu : numpy.ndarray, shape (B, n_seg)
        Log-norm bounds (1/s) per sub-box and time segment (nominal error).
    modal : numpy.ndarray, shape (B, 5, 5)
        ``W`` per sub-box: the remainder's modal coordinates ``y = W R``.
    blocks : numpy.ndarray of int, shape (B, 5)
        Block of each modal coordinate.
    metzler : numpy.ndarray, shape (B, n_seg, 5, 5)
        Bounds of the block comparison system (1/s) per sub-box and segment.
    bounds : numpy.ndarray, shape (B, 3)
        Stated bounds per sub-box (delta rad, delta' rad/s, psi(t1) rad).
    envelope : numpy.ndarray, shape (2, n_steps)
        Stated bounds of |delta| and |delta'| on each step (max over the sub-boxes).
    grid : (int, int, int, int)
        ``(n_seg, steps per segment, Taylor degree, samples per step)``.
    eps, margin : float
        Margin of the log-norm inequalities (1/s) and relative margin of the stated
        bounds over the computed ones; both must be > 0.
    lower : numpy.ndarray, shape (3,)
        Largest values among the simulated sub-box centres (sampled evidence).
    work : dict
        Boxes evaluated, rounds, whether the tolerance was reached.
    limit_rad : float
        The scenario's deflection limit (rad), drawn by :meth:`plot` (not part of the proof).
    limit_label : str
        Its label (from the scenario).
    """

    claim: EnvelopeClaim
    status: EnvelopeStatus
    reason: str
    boxes: np.ndarray
    weight: np.ndarray
    mu: np.ndarray
    modal: np.ndarray
    blocks: np.ndarray
    metzler: np.ndarray
    bounds: np.ndarray
    envelope: np.ndarray
    grid: tuple[int, int, int, int]
    eps: float = 1e-6
    margin: float = 1e-6
    lower: np.ndarray = field(default_factory=lambda: np.zeros(3))
    work: dict[str, Any] = field(default_factory=dict)
    limit_rad: float = math.nan
    limit_label: str = ""

    # ------------------------------------------------------------------ claims
    @functools.cached_property
    def _self_check(self) -> VerificationReport:
        return self.verify()

    @property
    def certified(self) -> bool:
        """True when the status is CERTIFIED and :meth:`verify` passes."""
        return self.status is EnvelopeStatus.CERTIFIED and bool(self._self_check)

    def _value(self, k: int) -> float:
        if not self.certified:
            return math.inf
        return float(self.bounds[:, k].max())

    @property
    def delta_peak_rad(self) -> float:
        """Certified bound of ``max |delta(t)|`` over the window (rad; inf if not certified)."""
        return self._value(0)

    @property
    def delta_rate_peak_rad_s(self) -> float:
        """Certified bound of ``max |delta'(t)|`` (rad/s; inf if not certified)."""
        return self._value(1)

    @property
    def psi_t1_rad(self) -> float:
        """Certified bound of ``|psi(t1)|`` (rad; inf if not certified)."""
        return self._value(2)

    @property
    def t_span_s(self) -> tuple[float, float]:
        """The window ``(t0, t1)`` (s)."""
        return self.claim.window

    @property
    def tightness(self) -> np.ndarray:
        """Stated bound over the best simulated sub-box centre, per output (>= 1)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.bounds.max(axis=0) / self.lower

    @property
    def nodes(self) -> np.ndarray:
        """Time grid (s) of :attr:`envelope` (the step ``i`` spans ``nodes[i:i+2]``)."""
        n_seg, per, _, _ = self.grid
        t0, t1 = self.claim.window
        return np.linspace(t0, t1, n_seg * per + 1)

    # ------------------------------------------------------------------ verification
    def verify(self, claim: EnvelopeClaim | Scenario | None = None,
               rigorous: bool = False) -> VerificationReport:
        """Re-derive every bound from the stored numbers, against ``claim``.

        Parameters
        ----------
        claim : EnvelopeClaim, optional
            The claim the certificate is used for (default: its own). A Scenario is
            not enough (the gains are needed): pass ``EnvelopeClaim.of(scenario, gains)``.
        rigorous : bool
            Prove the log-norm inequalities and the norms of the weight in python-flint
            balls (the step sums always carry IEEE-754 rounding bounds).

        Returns
        -------
        VerificationReport
            Falsy on any failure, with the reason.
        """
        from robustyaw.timevarying.envelope_verify import verify_envelope

        if isinstance(claim, Scenario):
            raise CertificateError("`claim` must be an EnvelopeClaim (EnvelopeClaim.of("
                                   "scenario, gains)), got a Scenario")
        if claim is not None and not isinstance(claim, EnvelopeClaim):
            raise CertificateError(f"`claim` must be an EnvelopeClaim, got {type(claim).__name__}")
        return verify_envelope(self, claim, rigorous)

    # ------------------------------------------------------------------ output
    def summary(self) -> str:
        """Readable account of the bounds, the claim and the work."""
        c = self.claim
        head = (f"Finite-burn envelope, Kp={c.gains[0]:g}, Kd={c.gains[1]:g}, t in "
                f"[{c.window[0]:g}, {c.window[1]:g}] s, x0 = (psi {c.x0[0]:g} rad, psi' "
                f"{c.x0[1]:g} rad/s) at t0: {self.status.value}")
        if self.status is not EnvelopeStatus.CERTIFIED:
            return f"{head}\n  {self.reason}"
        b = self.bounds.max(axis=0)
        lines = [head,
                 f"  max |delta|  <= {b[0]:.5g} rad ({math.degrees(b[0]):.4g} deg); best member "
                 f"simulated {self.lower[0]:.5g} rad",
                 f"  max |delta'| <= {b[1]:.5g} rad/s; simulated {self.lower[1]:.5g} rad/s",
                 f"  |psi(t1)|    <= {b[2]:.5g} rad; simulated {self.lower[2]:.5g} rad",
                 f"  {len(self.boxes)} sub-boxes ({self.work.get('evaluated', '?')} evaluated), "
                 f"a band {c.a_rel_error:g}, tightness {np.round(self.tightness, 3).tolist()}"]
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data (every number :meth:`verify` needs)."""
        return {"kind": "finite-burn envelope", "claim": self.claim.to_dict(),
                "status": self.status.value, "reason": self.reason,
                "boxes": self.boxes.tolist(), "weight": self.weight.tolist(),
                "mu": self.mu.tolist(), "modal": self.modal.tolist(),
                "blocks": self.blocks.tolist(), "metzler": self.metzler.tolist(),
                "bounds": self.bounds.tolist(),
                "envelope": self.envelope.tolist(), "grid": list(self.grid), "eps": self.eps,
                "margin": self.margin, "lower": self.lower.tolist(), "work": dict(self.work),
                "limit_rad": None if math.isnan(self.limit_rad) else self.limit_rad,
                "limit_label": self.limit_label,
                "t_span_s": list(self.t_span_s),
                "delta_peak_rad": float(self.bounds[:, 0].max()) if len(self.bounds) else None,
                "delta_rate_peak_rad_s": float(self.bounds[:, 1].max()) if len(self.bounds)
                else None,
                "psi_t1_rad": float(self.bounds[:, 2].max()) if len(self.bounds) else None}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> EnvelopeCertificate:
        """Rebuild from :meth:`to_dict` data (plain numbers only; nothing evaluated)."""
        if not isinstance(d, dict):
            raise CertificateError(f"envelope data must be a dict, got {type(d).__name__}")
        try:
            grid = tuple(int(x) for x in d["grid"])
            if len(grid) != 4:
                raise ValueError("grid must hold 4 integers")
            arr = {k: np.array(d[k], dtype=float) for k in (
                "boxes", "weight", "mu", "modal", "metzler", "bounds", "envelope", "lower")}
            blocks = np.array(d["blocks"])
            if blocks.dtype.kind not in "iu":
                raise ValueError("blocks must be integers")
            return cls(EnvelopeClaim.from_dict(d["claim"]), EnvelopeStatus(d["status"]),
                       str(d["reason"]), arr["boxes"].reshape(-1, 3, 2), arr["weight"],
                       arr["mu"], arr["modal"], blocks, arr["metzler"],
                       arr["bounds"].reshape(-1, 3), arr["envelope"], grid,
                       float(d["eps"]), float(d["margin"]), arr["lower"], dict(d.get("work", {})),
                       math.nan if d.get("limit_rad") is None else float(d["limit_rad"]),
                       str(d.get("limit_label", "")))
        except (KeyError, TypeError, ValueError) as exc:
            raise CertificateError(f"malformed envelope certificate: {exc}") from None

    def plot(self, ax=None, *, limit_rad: float | None = None, limit_label: str | None = None):
        """The certified |delta| envelope against time (deg), with the scenario's limit.

        The limit and its label default to the scenario's (stored when the envelope was
        computed); nothing is assumed.
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.5))
        t = self.nodes
        env = np.degrees(self.envelope[0])
        ax.stairs(env, t, color="C0", lw=1.5, label="certified bound of |delta| (every member)")
        ax.axhline(math.degrees(self.lower[0]), color="C2", ls=":", lw=1,
                   label="worst simulated sub-box centre (sampled)")
        limit_rad = self.limit_rad if limit_rad is None else limit_rad
        limit_label = limit_label or self.limit_label
        if limit_rad is not None and math.isfinite(limit_rad):
            ax.axhline(math.degrees(limit_rad), color="C3", ls="--", lw=1,
                       label=limit_label or f"limit {math.degrees(limit_rad):.3g} deg")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("|delta| [deg]")
        g = self.claim.gains
        ax.set_title(f"Certified finite-burn envelope, Kp={g[0]:.4g}, Kd={g[1]:.4g}", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
        return ax


def _evaluate(claim: EnvelopeClaim, grid, tau: np.ndarray, T: np.ndarray, eps: float):
    """Bounds of a batch of sub-boxes (float), their certificates and per-step envelopes."""
    kp, kd = claim.gains
    boxes = core.make_boxes(tau)
    mu = log_norms(kp, kd, boxes, T, grid.a_lo, grid.a_hi) + 2.0 * eps
    norms = weight_norms(kp, kd, boxes, T, rigorous=False)
    a_mid = 0.5 * (float(grid.a_lo.min()) + float(grid.a_hi.max()))
    W, blk = modal_transform(kp, kd, boxes, a_mid)
    M = metzler(kp, kd, boxes, W, blk, grid.a_lo, grid.a_hi)
    M = M + eps * (1.0 + np.abs(M))
    modal = modal_data(W, blk, M, grid, rigorous=False)
    z0 = np.array([claim.x0[0], claim.x0[1], 0.0, 0.0, 0.0])
    out = core.propagate(kp, kd, z0, grid, boxes, norms, mu, degree=DEGREE, samples=SAMPLES,
                         modal=modal)
    bounds = np.stack([out["delta"].max(axis=1), out["rate"].max(axis=1), out["psi_t1"]], axis=1)
    return (mu, W, blk, M), bounds, out


def make_grid(claim: EnvelopeClaim, grid_shape) -> core.EnvelopeGrid:
    """The time grid of ``claim`` with ``grid_shape = (n_seg, per_seg, ...)``."""
    return core.make_grid(claim.window, grid_shape[0], grid_shape[1], claim.a_coefficients,
                          claim.mz_coefficients, claim.a_rel_error)


def burn_envelope(scenario: Scenario, gains, *, max_boxes: int = DEFAULT_MAX_BOXES,
                  tol: float = 0.03, eps: float = 1e-6, margin: float = 1e-6
                  ) -> EnvelopeCertificate:
    """Certified envelope of the burn for ``gains`` over the scenario's actuator box.

    Parameters
    ----------
    scenario : Scenario
        Box, burn window, a band and vehicle (initial state applied at ``t0``).
    gains : (float, float)
        ``(Kp, Kd)``.
    max_boxes : int
        Budget: sub-boxes evaluated by the branch and bound (work, not time).
    tol : float
        Stop when every bound is within ``1 + tol`` of the largest value simulated at a
        sub-box centre (sampled evidence; it steers the search and proves nothing).
    eps, margin : float
        Log-norm margin (1/s) and relative margin of the stated bounds (> 0).

    Returns
    -------
    EnvelopeCertificate

    Examples
    --------
    >>> sc = Scenario(tau1=(0.002, 0.003), tau2=(0.02, 0.022), zeta=(0.3, 0.35), t=(0.5, 0.6))
    >>> env = burn_envelope(sc, (1.33, 0.2), max_boxes=4)
    >>> env.certified, bool(env.delta_peak_rad >= env.lower[0])
    (True, True)
    """
    claim = EnvelopeClaim.of(scenario, gains)
    if isinstance(max_boxes, bool) or not isinstance(max_boxes, (int, np.integer)) \
            or max_boxes < 1:
        raise CertificateError(f"`max_boxes` must be an integer >= 1, got {max_boxes!r}")
    tol = finite_float(tol, "tol", CertificateError)
    for name, v in (("eps", eps), ("margin", margin)):
        if not finite_float(v, name, CertificateError) > 0:
            raise CertificateError(f"`{name}` must be > 0, got {v!r}")
    shape = _grid_shape(claim) + (DEGREE, SAMPLES)
    grid = make_grid(claim, shape)
    box = np.array(claim.box)
    kp, kd = claim.gains
    T, reason = common_weight(kp, kd, core.make_boxes(box[None]), float(grid.a_lo.min()),
                              float(grid.a_hi.max()))
    empty = EnvelopeCertificate(claim, EnvelopeStatus.NOT_CERTIFIED, reason, box[None],
                                np.eye(5), np.zeros((1, shape[0])), np.eye(5)[None],
                                np.arange(5)[None], np.zeros((1, shape[0], 5, 5)),
                                np.full((1, 3), np.inf),
                                np.full((2, shape[0] * shape[1]), np.inf), shape, eps, margin)
    if T is None:
        return empty
    tau = _initial_split(box, max_boxes)
    parts, bounds, out = _evaluate(claim, grid, tau, T, eps)
    env = np.stack([out["delta"], out["rate"]], axis=1)       # (B, 2, n)
    lower = out["lower"].max(axis=0)
    evaluated, rounds = len(tau), 0
    while True:
        if not np.all(np.isfinite(bounds)):
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(lower > 0, bounds / lower, np.inf)     # (B, 3)
        worst = ratio.max(axis=1)
        converged = bool(worst.max() <= 1.0 + tol)
        cand = np.flatnonzero(worst > 1.0 + tol)
        room = (max_boxes - evaluated) // 2
        if converged or room <= 0 or len(cand) == 0:
            break
        take = min(room, max(1, math.ceil(SPLIT_FRACTION * len(tau))))
        cand = cand[np.argsort(-worst[cand], kind="stable")][:take]
        children = []
        for b in cand:
            o = int(np.argmax(ratio[b]))
            k = int(np.argmax(_split_score(out["contrib"][b, o], tau[b])))
            lo, hi = tau[b, k]
            mid = 0.5 * (lo + hi)
            c1, c2 = tau[b].copy(), tau[b].copy()
            c1[k, 1] = mid
            c2[k, 0] = mid
            children += [c1, c2]
        keep = np.setdiff1d(np.arange(len(tau)), cand)
        new = np.array(children)
        parts_n, bounds_n, out_n = _evaluate(claim, grid, new, T, eps)
        evaluated += len(new)
        rounds += 1
        lower = np.maximum(lower, out_n["lower"].max(axis=0))
        tau = np.concatenate([tau[keep], new])
        parts = tuple(np.concatenate([a[keep], b]) for a, b in zip(parts, parts_n, strict=True))
        bounds = np.concatenate([bounds[keep], bounds_n])
        env = np.concatenate([env[keep], np.stack([out_n["delta"], out_n["rate"]], axis=1)])
        out = {"contrib": np.concatenate([out["contrib"][keep], out_n["contrib"]])}
    if not np.all(np.isfinite(bounds)):
        return EnvelopeCertificate(claim, EnvelopeStatus.NOT_CERTIFIED,
                                   "not certified: a sub-box bound is not finite", tau, T, *parts,
                                   np.full(bounds.shape, np.inf), np.full(env.shape[1:], np.inf),
                                   shape, eps, margin, lower)
    stated = core.round_up(bounds * (1.0 + margin))
    env_stated = core.round_up(env.max(axis=0) * (1.0 + margin))
    work = {"evaluated": int(evaluated), "rounds": int(rounds), "max_boxes": int(max_boxes),
            "tol": tol, "converged": bool(converged), "weight_mu": float(parts[0].max())}
    lim = scenario.vehicle.delta_limit
    label = f"engine limit +-{math.degrees(lim):.3g} deg ({scenario.vehicle.name})"
    return EnvelopeCertificate(claim, EnvelopeStatus.CERTIFIED, "", tau, T, *parts, stated,
                               env_stated, shape, eps, margin, lower, work, lim, label)


def _initial_split(box: np.ndarray, max_boxes: int) -> np.ndarray:
    """The box halved along each axis of positive width (when the budget allows it)."""
    axes = [k for k in range(3) if box[k, 1] > box[k, 0]]
    if 2 ** len(axes) > max_boxes:
        return box[None]
    parts = [box]
    for k in axes:
        mid = 0.5 * (box[k, 0] + box[k, 1])
        new = []
        for p in parts:
            a, b = p.copy(), p.copy()
            a[k, 1] = mid
            b[k, 0] = mid
            new += [a, b]
        parts = new
    return np.array(parts)


def _split_score(contrib: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Where to bisect: the first-order contribution of each parameter, zero when degenerate."""
    width = tau[:, 1] > tau[:, 0]
    return np.where(width, contrib + 1e-300, -1.0)
