"""Shared test set-up: hypothesis profiles, the repository root, the kernel switch, and
``needs_bwrap`` for every test that runs a student's kernel in bubblewrap's sandbox."""

import os
from contextlib import contextmanager
from pathlib import Path

import pytest
from browser.labdriver import in_ci  # tests/ is on sys.path: the root conftest's folder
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
    """Run the real-browser tests last, after everything that needs no browser."""
    items.sort(key=lambda item: item.get_closest_marker("browser") is not None)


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


def require_bwrap() -> None:
    """Skip the calling test (a learner's machine) or, with CI set, fail it, when bubblewrap's
    sandbox cannot be used here; the reason says how to install it."""
    from autograder.grading.sandbox import sandbox_available

    problem = sandbox_available()
    if problem is None:
        return
    message = f"this test needs bubblewrap's sandbox: {problem}"
    if in_ci():
        pytest.fail(f"{message} (CI is set, so this is a failure, not a skip)", pytrace=False)
    pytest.skip(message)


@pytest.fixture(scope="session")
def needs_bwrap():
    """Every test that starts a sandboxed kernel (``grade`` without ``--no-sandbox``,
    ``start_kernel``) uses this: skipped without bubblewrap outside CI, failed in CI."""
    require_bwrap()
