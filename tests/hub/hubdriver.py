"""Drive the classroom hub in Chromium: log a user in, and give LabPage that user's server.

:class:`HubUserServer` is what :class:`tests.browser.labdriver.LabPage` needs of a server
(``url``, ``api``, ``kernel_of``) for one user's JupyterLab behind JupyterHub, where the login
is the hub's cookie in the browser context instead of a token in the URL.
"""

from __future__ import annotations

import re


class HubUserServer:
    def __init__(self, room, user: str, context):
        self.room = room
        self.user = user
        self.context = context
        self.base_url = f"{room.url}/user/{user}"

    def url(self, path: str = "lab") -> str:
        return f"{self.base_url}/{path.lstrip('/')}"

    def api(self, path: str, timeout: float = 10.0):
        resp = self.context.request.get(self.url(path), timeout=timeout * 1000)
        if not resp.ok:
            raise OSError(f"GET {path}: HTTP {resp.status}")
        return resp.json()

    def kernel_of(self, path: str) -> dict | None:
        for s in self.api("api/sessions"):
            if s.get("path") == path and s.get("kernel"):
                return s["kernel"]
        return None


def log_in(page, room, user: str, timeout: float = 300_000) -> None:
    """The hub's login form, then wait until the user's JupyterLab has started and shows."""
    password = room.admin_password if user == room.instructor else room.password
    page.goto(f"{room.url}/hub/login")
    page.fill("#username_input", user)
    page.fill("#password_input", password)
    page.click("#login_submit")
    page.wait_for_url(re.compile(rf"/user/{re.escape(user)}/lab"), timeout=timeout)
    page.locator(".lm-MenuBar-itemLabel").first.wait_for(timeout=timeout)
