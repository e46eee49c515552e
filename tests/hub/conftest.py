"""Fixtures of the classroom tests: one class on one JupyterHub, with real Linux accounts.

``room`` (package scope) sets up a :class:`classroom.hub.Classroom` (classroom/hub.py) with an
instructor and three students whose login names end in a random tag, in a state folder under
/tmp (never in the repository), and starts JupyterHub on free local ports. Afterwards the hub
and every process of those accounts are ended, the accounts removed (``userdel --remove``) and
the state folder deleted. The course's shared venv is kept between runs in
``$ROTATIONS_HUB_VENV`` (default /var/cache/rotation-course-hub/venv): building it takes
minutes; it is rebuilt when constraints.txt or pyproject.toml change.

Where the machine cannot run a hub (not root, no useradd/runuser, no node, no Python every
account can run) the tests skip with what to install; with CI set they fail.
"""

from __future__ import annotations

import os
import secrets
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from classroom.hub import Classroom, ClassroomError, free_ports, what_is_missing
from tests.support import in_ci

REPO = Path(__file__).resolve().parents[2]
ARTIFACTS = REPO / "artifacts" / "browser"
VENV = Path(os.environ.get("ROTATIONS_HUB_VENV", "/var/cache/rotation-course-hub/venv"))
HOW_TO_ENABLE = (
    "run the tests as root on Linux with useradd/runuser (passwd, util-linux), "
    "node and npm (apt-get install nodejs npm) and the system's python3 with venv "
    "(apt-get install python3-venv)"
)


def unavailable(why: str) -> None:
    message = f"the classroom hub cannot run here: {why}. To run these tests, {HOW_TO_ENABLE}"
    if in_ci():
        pytest.fail(f"{message} (CI is set, so this is a failure, not a skip)", pytrace=False)
    pytest.skip(message)


def wait_for_hub(room: Classroom, hub, log: Path, timeout: float = 90.0) -> None:
    deadline = time.monotonic() + timeout
    while True:
        if hub.poll() is not None:
            raise RuntimeError(f"JupyterHub exited ({hub.returncode}):\n{log.read_text()[-3000:]}")
        try:
            with urllib.request.urlopen(f"{room.url}/hub/api", timeout=2) as r:
                if r.status == 200:
                    return
        except (OSError, urllib.error.URLError):
            pass
        if time.monotonic() > deadline:
            raise RuntimeError(
                f"JupyterHub did not answer in {timeout:.0f} s:\n{log.read_text()[-3000:]}"
            )
        time.sleep(0.3)


@pytest.fixture(scope="package")
def room():
    missing = what_is_missing()
    if missing:
        unavailable(missing)
    tag = secrets.token_hex(2)
    state = Path(tempfile.mkdtemp(prefix="rotation-hub-", dir="/tmp"))
    os.chmod(state, 0o755)
    room = Classroom(
        state=state,
        instructor=f"teach{tag}",
        students=[f"ada{tag}", f"bo{tag}", f"cy{tag}"],
        port=free_ports(),
        venv=VENV,
    )
    hub = None
    try:
        try:
            room.setup(log=lambda msg: print(f"[classroom] {msg}"))
        except ClassroomError as exc:
            unavailable(str(exc))
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        log = ARTIFACTS / "jupyterhub.log"
        hub = room.start(log)
        wait_for_hub(room, hub, log)
        room.hub_process = hub
        yield room
    finally:
        room.teardown(hub)
        assert not state.exists(), f"the classroom left {state} behind"
