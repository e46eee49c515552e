"""Shared test set-up: hypothesis profiles, the browser tests last, and ``needs_bwrap`` for
every test that runs a student's kernel in bubblewrap's sandbox (helpers: tests/support.py)."""

import os

import pytest
from hypothesis import HealthCheck, settings

from tests.support import require_bwrap

settings.register_profile(
    "ci", max_examples=200, deadline=None, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", max_examples=60, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_collection_modifyitems(config, items):
    """Run the real-browser tests last, after everything that needs no browser; the classroom
    hub's tests (tests/hub, one hub for all of them) together just before."""
    def order(item):
        if item.nodeid.startswith("tests/hub/"):
            return 1
        return 2 if item.get_closest_marker("browser") is not None else 0
    items.sort(key=order)


@pytest.fixture(scope="session")
def needs_bwrap():
    """Every test that starts a sandboxed kernel (``grade`` without ``--no-sandbox``,
    ``start_kernel``) uses this: skipped without bubblewrap outside CI, failed in CI."""
    require_bwrap()
