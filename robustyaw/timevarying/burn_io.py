"""Reading a finite-burn certificate back from its JSON data (nothing is executed)."""

from __future__ import annotations

from typing import Any

import numpy as np

from robustyaw.errors import CertificateError
from robustyaw.timevarying.finite_burn import BoundPart, BurnVerdict, FiniteBurnCertificate, N
from robustyaw.validation import finite_float, interval, json_fields

__all__ = ["certificate_from_dict"]


def _part_from_dict(data: Any, name: str) -> BoundPart | None:
    if data is None:
        return None
    if not isinstance(data, dict):
        raise CertificateError(f"`{name}` must be a JSON object or null")
    try:
        kind = data["kind"]
        if kind not in ("growth", "peak"):
            raise CertificateError(f"`{name}.kind` must be 'growth' or 'peak', got {kind!r}")
        arrays = [np.array(data[k], dtype=float) for k in ("Q0", "Q", "M")]
        lam, mu, value = (finite_float(data[k], f"{name}.{k}", CertificateError)
                          for k in ("lambda", "mu", "value"))
    except KeyError as exc:
        raise CertificateError(f"`{name}` field {exc} is missing") from None
    except (TypeError, ValueError) as exc:
        raise CertificateError(f"`{name}` is malformed: {exc}") from None
    q0, q, m = arrays
    k = m.shape[0] - 1 if m.ndim == 3 else -1
    if q0.shape != (2, N, N) or k < 0 or m.shape != (k + 1, N, N):
        raise CertificateError(f"`{name}` matrices have the wrong shapes: Q0 {q0.shape}, "
                               f"M {m.shape}")
    q = q.reshape(2, k, N, N) if q.size == 2 * k * N * N else None
    if q is None:
        raise CertificateError(f"`{name}.Q` must have shape (2, {k}, {N}, {N})")
    return BoundPart(kind, lam, mu, q0, q, m, value)


def certificate_from_dict(data: Any) -> FiniteBurnCertificate:
    """Rebuild a :class:`FiniteBurnCertificate` from its :meth:`~FiniteBurnCertificate.
    to_dict` data (plain JSON; nothing is executed).

    Raises
    ------
    CertificateError
        Naming the field that is missing or malformed.
    """
    json_fields(data, ("kp", "kd", "box", "a_range", "a_rate", "window", "x0", "w_max",
                       "verdict", "growth", "peak", "scaling", "eps"),
                "finite-burn certificate", CertificateError)
    try:
        verdict = BurnVerdict(data["verdict"])
        box = tuple(interval(b, f"box[{i}]", CertificateError, positive=True)
                    for i, b in enumerate(data["box"]))
        x0 = np.array(data["x0"], dtype=float)
        scaling = np.array(data["scaling"], dtype=float)
    except (TypeError, ValueError) as exc:
        raise CertificateError(f"finite-burn certificate is malformed: {exc}") from None
    if x0.shape != (N,) or scaling.shape != (N,) or len(box) != 3:
        raise CertificateError("`x0` and `scaling` must hold 5 numbers and `box` 3 intervals")
    num = {k: finite_float(data[k], k, CertificateError)
           for k in ("kp", "kd", "a_rate", "w_max", "eps")}
    return FiniteBurnCertificate(
        num["kp"], num["kd"], box, interval(data["a_range"], "a_range", CertificateError),
        num["a_rate"], interval(data["window"], "window", CertificateError), x0,
        num["w_max"], verdict, str(data.get("reason", "")),
        _part_from_dict(data["growth"], "growth"), _part_from_dict(data["peak"], "peak"),
        scaling, num["eps"], float(data.get("elapsed", 0.0)),
        {str(k): str(v) for k, v in dict(data.get("assumptions", {})).items()})
