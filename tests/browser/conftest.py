"""Fixtures of the browser tests: a real JupyterLab, driven in Debian's Chromium.

* ``lab_server`` (session): ``jupyter lab`` on a free 127.0.0.1 port with a random token,
  serving a throwaway copy of the repository, every Jupyter state folder in a temporary
  folder; stopped at the end of the session, also when a test or the start-up fails.
* ``browser_context`` (session): headless Chromium with a fresh profile, through Playwright.
* ``lab`` (per test): a new browser tab on that server, wrapped in
  :class:`~labdriver.LabPage`; it records console messages, page errors and failed requests,
  and leaves a ``<test>-FAILED.png`` screenshot when the test fails.

Screenshots and the server's log go to ``artifacts/browser/`` (git-ignored).

No Chromium (a learner's laptop): the tests are skipped, with the reason saying how to enable
them. With the environment variable ``CI`` set, a missing Chromium or Playwright fails them.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support import in_ci

from .labdriver import (
    CHROMIUM_ARGS,
    HOW_TO_ENABLE,
    JupyterLabServer,
    LabPage,
    copy_course,
    find_chromium,
)

REPO = Path(__file__).resolve().parents[2]
ARTIFACTS = REPO / "artifacts" / "browser"
VIEWPORT = {"width": 1400, "height": 900}
#: Playwright's default wait (ms) for one action; JupyterLab on 2 shared cores is not quick.
ACTION_TIMEOUT = 60_000


def _unavailable(why: str) -> None:
    """Skip (a learner's laptop) or, when CI is set, fail: the browser tests cannot run."""
    message = f"the browser tests cannot run: {why}. To run them, {HOW_TO_ENABLE}"
    if in_ci():
        pytest.fail(f"{message} (CI is set, so this is a failure, not a skip)", pytrace=False)
    pytest.skip(message)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    """Keep each phase's report on the test item, for the failure screenshot."""
    report = yield
    setattr(item, f"report_{report.when}", report)
    return report


@pytest.fixture(scope="session")
def chromium_executable() -> str:
    path, where = find_chromium()
    if path is None:
        _unavailable(where)
    return path


@pytest.fixture(scope="session")
def sync_playwright(chromium_executable):
    try:
        from playwright.sync_api import sync_playwright
    except ImportError as exc:
        _unavailable(f"the playwright package cannot be imported ({exc})")
    return sync_playwright


@pytest.fixture(scope="session")
def artifacts_dir() -> Path:
    """``artifacts/browser/``, emptied of the previous run's screenshots."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    for old in ARTIFACTS.glob("*.png"):
        old.unlink()
    return ARTIFACTS


# Package scope, not session: Playwright's sync API runs an event loop in this thread until it
# stops, and nbclient (the lecture and grading tests) cannot start its own while one is running.
@pytest.fixture(scope="package")
def lab_server(sync_playwright, tmp_path_factory, artifacts_dir):
    """JupyterLab serving a throwaway copy of the repository (one for all browser tests)."""
    base = tmp_path_factory.mktemp("jupyterlab")
    server = JupyterLabServer(
        root=copy_course(REPO, base / "repo"),
        state=base / "state",
        log_path=artifacts_dir / "jupyter-server.log",
    )
    try:
        server.start()
        yield server
    finally:
        server.stop()


@pytest.fixture(scope="package")
def browser_context(sync_playwright, chromium_executable, tmp_path_factory):
    """Headless Chromium with a fresh profile (user-data dir)."""
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(profile),
            executable_path=chromium_executable,
            headless=True,
            args=list(CHROMIUM_ARGS),
            viewport=VIEWPORT,
        )
        context.set_default_timeout(ACTION_TIMEOUT)
        try:
            yield context
        finally:
            context.close()


@pytest.fixture
def lab(request, browser_context, lab_server, artifacts_dir):
    """A new tab on the test server; its screenshots are named after the test."""
    page = browser_context.new_page()
    prefix = request.node.name.removeprefix("test_")
    driver = LabPage(page, lab_server, artifacts_dir, prefix)
    try:
        yield driver
    finally:
        report = getattr(request.node, "report_call", None)
        if report is not None and report.failed:
            try:
                driver.screenshot("FAILED")
            except Exception as exc:  # the page may be gone; the failure itself matters more
                print(f"no failure screenshot: {exc}")
        page.close()
