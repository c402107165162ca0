"""Expensive fixtures shared by the whole test session (computed once)."""

from __future__ import annotations

import pytest

from robustyaw.model.scenario import Scenario
from robustyaw.region.gain_region import robust_gain_region
from robustyaw.timevarying.certify import time_varying_certificate


@pytest.fixture(scope="session")
def paper_region():
    """The default robust gain region of the paper's scenario (computed once)."""
    return robust_gain_region(Scenario.paper())


@pytest.fixture(scope="session")
def tv_kp2_kd1():
    """README row "(2, 1), time-varying burn": certified over the paper's whole box."""
    return time_varying_certificate(2.0, 1.0)


@pytest.fixture(scope="session")
def tv_recommended():
    """README recommended gains (0.2975, 0.825), time-varying burn over the paper's box,
    with the certified decay rate (bisection to 0.01, as in the README: about 4 s)."""
    return time_varying_certificate(0.2975, 0.825, decay_tol=0.01)
