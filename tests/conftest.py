"""Shared fixtures: the public reference data in ../shared/refdata (skipped when absent).

The reference data serves cross-checks only (published DH tables, the ROS 2 description, the
URScript function database, and the byte-for-byte check of data/real/ against its source); the
real datasets the tests use ship with labkit in data/real/ and never skip.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Where the cross-checks look for the reference data. The environment variable (tests only, not
#: a labkit setting) points them elsewhere; naming a folder that does not exist runs the suite as
#: a checkout without ../shared sees it: LABKIT_TEST_REFDATA=/nonexistent pytest ...
REFDATA_ENV = "LABKIT_TEST_REFDATA"
REFDATA = Path(os.environ.get(REFDATA_ENV) or ROOT.parent / "shared" / "refdata")


@pytest.fixture(scope="session")
def refdata() -> Path:
    """Path of ../shared/refdata; the test skips with a reason when it is not there."""
    if not REFDATA.is_dir():
        pytest.skip(
            f"public reference data not found at {REFDATA} (cross-check only; "
            f"{REFDATA_ENV} names another folder)"
        )
    return REFDATA


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20200101)


# Hypothesis: reproducible in CI (same examples on every run, so a red run is not a dice roll);
# random locally, where new counterexamples are welcome.
from hypothesis import settings  # noqa: E402

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("dev", deadline=None, print_blob=True)
settings.load_profile("ci" if os.environ.get("CI") else "dev")
