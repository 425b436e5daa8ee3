"""pytest fixtures: the repository, the CLI to compare against, the bundled data."""
import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def site_decider():
    exe = os.environ.get("LUNARSITE_SITE_DECIDER", str(ROOT / "build/release/apps/site_decider"))
    if not os.access(exe, os.X_OK):
        pytest.fail(f"site_decider not found at {exe}: build the release preset or set LUNARSITE_SITE_DECIDER")
    return exe
