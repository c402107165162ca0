"""Time-varying guarantees: LMI certificates, certified gain cells, finite-burn bounds.

The public names below are imported on first access (the solvers load only then):

- :func:`time_varying_certificate`, :class:`TimeVaryingResult`: is the time-varying burn
  certified for one gain pair over the whole actuator box?
- :func:`time_varying_gain_region`, :class:`TimeVaryingRegion`: a union of gain cells,
  each certified by one LMI;
- :func:`finite_burn_certificate`, :class:`FiniteBurnCertificate`: growth and peak
  deflection bounds over the finite burn window (an ellipsoid bound);
- :func:`burn_envelope`, :class:`EnvelopeCertificate`, :class:`EnvelopeClaim`: the certified
  finite-burn envelope (peak deflection, deflection rate, attitude at the window's end).

Examples
--------
>>> from robustyaw.timevarying import time_varying_certificate
>>> time_varying_certificate.__name__
'time_varying_certificate'
"""

from __future__ import annotations

from robustyaw._lazy import lazy_exports

#: public name -> module that defines it (imported on first access)
_LAZY = {
    "time_varying_certificate": "robustyaw.timevarying.certify",
    "TimeVaryingResult": "robustyaw.timevarying.certify",
    "SubBoxCertificate": "robustyaw.timevarying.certify",
    "time_varying_gain_region": "robustyaw.timevarying.cell_region",
    "TimeVaryingRegion": "robustyaw.timevarying.cell_region",
    "RegionSettings": "robustyaw.timevarying.cell_region",
    "finite_burn_certificate": "robustyaw.timevarying.finite_burn",
    "FiniteBurnCertificate": "robustyaw.timevarying.finite_burn",
    "BurnVerdict": "robustyaw.timevarying.finite_burn",
    "CellCertificate": "robustyaw.timevarying.gain_cell",
    "certify_cell": "robustyaw.timevarying.gain_cell",
    "burn_envelope": "robustyaw.timevarying.envelope",
    "EnvelopeCertificate": "robustyaw.timevarying.envelope",
    "EnvelopeClaim": "robustyaw.timevarying.envelope",
    "EnvelopeStatus": "robustyaw.timevarying.envelope",
}

__all__ = list(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
