"""Shared test set-up: hypothesis profiles, the repository root, and the kernel switch."""

import os
from contextlib import contextmanager
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

from rotations import _compiled

ROOT = Path(__file__).resolve().parents[1]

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


#: The compiled kernels as installed (rotations/_compiled.py), before any test switches them.
BUILT_KERNELS = _compiled.kernels


@contextmanager
def kernels_as(kind):
    """Within the block, rotations runs its 'compiled' or its 'numpy' kernels."""
    saved = _compiled.kernels
    _compiled.kernels = BUILT_KERNELS if kind == "compiled" else None
    try:
        yield kind
    finally:
        _compiled.kernels = saved


@pytest.fixture(scope="module", params=["compiled", "numpy"])
def each_kernel(request):
    """Run a module's tests under both kinds of kernels of rotations/_compiled.py.

    A module with ``pytestmark = pytest.mark.usefixtures("each_kernel")`` runs every test twice:
    with the compiled loops of rotations/_kernels.c and with the numpy kernels. Where the
    compiled ones are not built their run is skipped (tests/rotations/test_compiled.py fails
    instead when a C compiler was there to build them).
    """
    if request.param == "compiled" and BUILT_KERNELS is None:
        pytest.skip("rotations._kernels is not built (no C compiler at install time)")
    with kernels_as(request.param):
        yield request.param
