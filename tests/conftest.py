"""Shared test set-up: hypothesis profiles, the browser tests last, and ``needs_bwrap`` for
every test that runs a student's kernel in bubblewrap's sandbox (helpers: tests/support.py)."""

import os

import pytest
from hypothesis import HealthCheck, settings

from tests.support import require_bwrap

settings.register_profile(
    "ci",
    max_examples=200,
    deadline=None,
    derandomize=True,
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
    if config.pluginmanager.hasplugin("xdist"):
        for item in items:
            item.add_marker(pytest.mark.xdist_group(_worker_group(item.nodeid)))


#: Test files that share one thing and so run in one pytest-xdist worker: the hub's tests share
#: one classroom (its Linux accounts and port), and the install tests each build the checkout
#: (setuptools writes its egg-info into the source tree).
SHARED_GROUPS = {
    "tests/hub/": "hub",
    "tests/test_install.py": "install",
    "tests/test_python_versions.py": "install",
}


def _worker_group(nodeid: str) -> str:
    """The group of ``make test``'s ``--dist loadgroup``: one per test file (a file's module and
    session fixtures are built once), files that share a resource together."""
    path = nodeid.split("::")[0]
    for prefix, group in SHARED_GROUPS.items():
        if path.startswith(prefix):
            return group
    return path


@pytest.fixture(scope="session")
def needs_bwrap():
    """Every test that starts a sandboxed kernel (``grade`` without ``--no-sandbox``,
    ``start_kernel``) uses this: skipped without bubblewrap outside CI, failed in CI."""
    require_bwrap()
