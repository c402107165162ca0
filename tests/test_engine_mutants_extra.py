"""More mutation-killing tests of the certified engine (see tests/test_engine_mutants.py)."""

from __future__ import annotations
