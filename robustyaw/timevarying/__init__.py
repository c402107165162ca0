"""Time-varying analyses of the burn: asymptotic regions, finite-burn bounds, the envelope."""

from robustyaw.timevarying.certify import time_varying_certificate
from robustyaw.timevarying.envelope import (
    EnvelopeCertificate,
    EnvelopeClaim,
    EnvelopeStatus,
    burn_envelope,
)

__all__ = ["EnvelopeCertificate", "EnvelopeClaim", "EnvelopeStatus", "burn_envelope",
           "time_varying_certificate"]
