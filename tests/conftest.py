"""Session-wide fixtures: expensive results computed once per test run."""

from __future__ import annotations

import pytest

from robustyaw.model.scenario import Scenario
from robustyaw.region.gain_region import robust_gain_region


@pytest.fixture(scope="session")
def paper_region():
    """The default robust gain region of the paper's scenario (computed once)."""
    return robust_gain_region(Scenario.paper())
