"""Drive a real JupyterLab in a real Chromium, the way a learner uses it.

Two pieces, used by the fixtures in ``conftest.py``:

* :class:`JupyterLabServer` starts ``jupyter lab`` on a free local port with a random token, in a
  throwaway copy of the course, with every Jupyter state folder (config, data, runtime,
  settings, workspaces, IPython) redirected to a temporary folder, so that nothing is written
  into the checkout or the user's home; :meth:`JupyterLabServer.stop` stops it and its kernels.
* :class:`LabPage` wraps a Playwright page showing that JupyterLab: open a file by its URL
  ``/lab/tree/<path>``, use the menus, type into a cell's CodeMirror editor, save, and read the
  cells' prompts and outputs back from the DOM. Every wait is on an observable state (the
  kernel's status, the cells' prompts, a dialog), never a fixed sleep.

Chromium is Debian's (``apt-get install chromium``), found by :func:`find_chromium`.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

#: Environment variable naming the Chromium executable, when it is not /usr/bin/chromium.
CHROMIUM_ENV = "ROTATIONS_CHROMIUM"
#: Where Debian's ``chromium`` package puts the browser.
DEBIAN_CHROMIUM = "/usr/bin/chromium"
#: Chromium flags for a headless, sandbox-free, offline run (CI containers run as root).
CHROMIUM_ARGS = (
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-quic",
    "--disable-sync",
)
HOW_TO_ENABLE = (
    "install Debian's Chromium (`sudo apt-get install chromium`) or set "
    f"{CHROMIUM_ENV}=/path/to/chromium, then run `make test-browser`"
)

#: Seconds without activity after which the test server shuts itself down.
IDLE_SHUTDOWN = 900

#: Folders of the checkout that are not copied into the throwaway course.
COPY_IGNORE = shutil.ignore_patterns(
    ".git",
    ".venv",
    "artifacts",
    ".pytest_cache",
    ".hypothesis",
    ".ruff_cache",
    "__pycache__",
    "*.egg-info",
    ".ipynb_checkpoints",
    ".jupyter_runtime",
    "gradebook.db",
    "submitted",
    "autograded",
    "feedback",
    "nbgrader_out",
)

#: JupyterLab user settings for the test run (a temporary settings folder): no news or update
#: check toast over the notebook, and no request to the internet.
LAB_SETTINGS = {
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {
        "fetchNews": "false",
        "checkForUpdates": False,
    },
}


def find_chromium() -> tuple[str | None, str]:
    """The Chromium to drive and where it was found, or (None, why none was found).

    ``$ROTATIONS_CHROMIUM`` when set, else Debian's ``/usr/bin/chromium``, else ``chromium``
    (or ``chromium-browser``) on the PATH.
    """
    named = os.environ.get(CHROMIUM_ENV)
    if named:
        if os.path.isfile(named) and os.access(named, os.X_OK):
            return named, f"${CHROMIUM_ENV}"
        return None, f"{CHROMIUM_ENV}={named} is not an executable file"
    if os.access(DEBIAN_CHROMIUM, os.X_OK):
        return DEBIAN_CHROMIUM, "Debian's chromium package"
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found, "the PATH"
    return None, f"no {DEBIAN_CHROMIUM}, no chromium on the PATH, {CHROMIUM_ENV} not set"


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def copy_course(repo: Path, dest: Path) -> Path:
    """Copy the checkout (without .git, .venv, caches, grading folders) to ``dest``."""
    shutil.copytree(repo, dest, ignore=COPY_IGNORE)
    return dest


# --------------------------------------------------------------------------------------------
# The server
# --------------------------------------------------------------------------------------------


@dataclass
class JupyterLabServer:
    """``jupyter lab`` serving ``root`` on 127.0.0.1, its state kept under ``state``."""

    root: Path
    state: Path
    log_path: Path
    jupyter: str = field(default_factory=lambda: str(Path(sys.executable).with_name("jupyter")))
    port: int = 0
    token: str = ""
    process: subprocess.Popen | None = None

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def url(self, path: str = "lab") -> str:
        """The browser URL of ``path`` (e.g. ``lab/tree/x.ipynb``), logged in by the token."""
        sep = "&" if "?" in path else "?"
        return f"{self.base_url}/{path.lstrip('/')}{sep}token={self.token}"

    def _env(self) -> dict[str, str]:
        env = dict(os.environ)
        bindir = str(Path(self.jupyter).parent)
        env["PATH"] = bindir + os.pathsep + env.get("PATH", "")
        for var, sub in (
            ("JUPYTER_CONFIG_DIR", "config"),
            ("JUPYTER_DATA_DIR", "data"),
            ("JUPYTER_RUNTIME_DIR", "runtime"),
            ("IPYTHONDIR", "ipython"),
            ("JUPYTERLAB_SETTINGS_DIR", "settings"),
            ("JUPYTERLAB_WORKSPACES_DIR", "workspaces"),
        ):
            env[var] = str(self.state / sub)
        env.pop("JUPYTER_PATH", None)
        env.pop("JUPYTER_PREFER_ENV_PATH", None)
        return env

    def _write_settings(self) -> None:
        for rel, values in LAB_SETTINGS.items():
            path = self.state / "settings" / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(values))

    def start(self, timeout: float = 120.0) -> JupyterLabServer:
        """Start the server and wait until its REST API answers; RuntimeError if it does not."""
        if not Path(self.jupyter).exists():
            raise RuntimeError(f"jupyter not found at {self.jupyter}: run `make lab` once first")
        self.state.mkdir(parents=True, exist_ok=True)
        self._write_settings()
        self.token = secrets.token_hex(24)
        self.port = free_port()
        cmd = [
            self.jupyter,
            "lab",
            "--no-browser",
            "--allow-root",
            "--ip=127.0.0.1",
            f"--port={self.port}",
            "--ServerApp.port_retries=0",
            f"--IdentityProvider.token={self.token}",
            f"--ServerApp.root_dir={self.root}",
            "--LabApp.news_url=None",
            "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
            # A safety net should the test process die without stopping the server.
            f"--ServerApp.shutdown_no_activity_timeout={IDLE_SHUTDOWN}",
        ]
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        log = open(self.log_path, "w")
        self._log = log
        # A session of its own, so that stop() reaches the kernels too (by this group's id).
        self.process = subprocess.Popen(
            cmd,
            cwd=self.root,
            env=self._env(),
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        deadline = time.monotonic() + timeout
        while True:
            if self.process.poll() is not None:
                raise RuntimeError(
                    f"jupyter lab exited with status {self.process.returncode} "
                    f"before answering:\n{self.log_tail()}"
                )
            try:
                self.api("api/status", timeout=2)
                return self
            except (OSError, urllib.error.URLError):
                pass
            if time.monotonic() > deadline:
                raise RuntimeError(
                    f"jupyter lab did not answer within {timeout:.0f} s on "
                    f"{self.base_url}:\n{self.log_tail()}"
                )
            time.sleep(0.25)

    def api(self, path: str, timeout: float = 10.0):
        """GET ``path`` of the server's REST API (with the token); the decoded JSON."""
        req = urllib.request.Request(
            f"{self.base_url}/{path.lstrip('/')}", headers={"Authorization": f"token {self.token}"}
        )
        with urllib.request.urlopen(req, timeout=timeout) as resp:
            return json.loads(resp.read().decode())

    def kernel_of(self, path: str) -> dict | None:
        """The kernel model (execution_state, connections) of the session of notebook ``path``."""
        for s in self.api("api/sessions"):
            if s.get("path") == path and s.get("kernel"):
                return s["kernel"]
        return None

    def log_tail(self, n: int = 40) -> str:
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-n:])
        except OSError:
            return "(no server log)"

    def stop(self, timeout: float = 20.0) -> None:
        """SIGTERM the server's process group (server and kernels); SIGKILL what is left."""
        proc, self.process = self.process, None
        if proc is not None and proc.poll() is None:
            try:
                os.killpg(proc.pid, signal.SIGTERM)
                proc.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout)
            except ProcessLookupError:
                pass
        if proc is not None:
            # Kernels outlive a server killed hard: end whatever is left in its group.
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        if getattr(self, "_log", None):
            self._log.close()
            self._log = None


# --------------------------------------------------------------------------------------------
# The page
# --------------------------------------------------------------------------------------------

#: The notebook on show (JupyterLab hides the other tabs' panels with lm-mod-hidden).
PANEL = ".jp-NotebookPanel:not(.lm-mod-hidden)"

#: One entry per cell of the notebook on show: type, prompt, editor text, outputs.
_CELLS_JS = """(panelSel) => {
  const panel = document.querySelector(panelSel);
  if (!panel) return null;
  return [...panel.querySelectorAll('.jp-Notebook .jp-Cell')].map((c) => {
    const outs = [...c.querySelectorAll('.jp-OutputArea-output')];
    const prompt = c.querySelector('.jp-InputArea-prompt');
    return {
      type: c.classList.contains('jp-CodeCell') ? 'code'
          : c.classList.contains('jp-MarkdownCell') ? 'markdown' : 'raw',
      prompt: prompt ? prompt.textContent.trim() : '',
      outputs: outs.map((o) => o.textContent),
      stderr: outs.filter((o) => o.dataset.mimeType === 'application/vnd.jupyter.stderr')
                  .map((o) => o.textContent),
      images: [...c.querySelectorAll('.jp-OutputArea-output img')].map((i) => ({
          src: i.src.slice(0, 22), complete: i.complete,
          width: i.naturalWidth, height: i.naturalHeight})),
      mathjax: c.querySelectorAll('.jp-OutputArea-output mjx-container').length,
      mathjax_errors: c.querySelectorAll('.jp-OutputArea-output mjx-merror').length,
      widget_figures: [...c.querySelectorAll('.jp-OutputArea-output .jupyter-matplotlib')]
          .filter((f) => [...f.querySelectorAll('canvas')].some((k) => k.width > 0)).length,
      md_math: c.querySelectorAll('.jp-RenderedMarkdown mjx-container').length,
      md_math_errors: c.querySelectorAll('.jp-RenderedMarkdown mjx-merror').length,
      // the '>' relations MathJax typeset in the cell's markdown (its assistive MathML)
      md_math_gt: [...c.querySelectorAll('.jp-RenderedMarkdown mjx-assistive-mml mo')]
          .filter((m) => m.textContent.trim() === '>').length,
      // the rendered markdown's text outside formulas and code: a '$' left there is untypeset
      md_plain: (() => {
        const r = c.querySelector('.jp-RenderedMarkdown');
        if (!r) return '';
        const copy = r.cloneNode(true);
        copy.querySelectorAll('mjx-container, code, pre').forEach((e) => e.remove());
        return copy.textContent;
      })(),
    };
  });
}"""

#: The prompts of the notebook on show, as one string (to see that a run has started).
_PROMPTS_JS = """(panelSel) => {
  const panel = document.querySelector(panelSel);
  if (!panel) return '';
  return [...panel.querySelectorAll('.jp-Notebook .jp-CodeCell .jp-InputArea-prompt')]
      .map((p) => p.textContent.trim()).join('|');
}"""

#: True once the notebook on show has no queued or running cell ("[*]:") and an idle kernel.
_NONE_RUNNING_JS = """(panelSel) => {
  const panel = document.querySelector(panelSel);
  if (!panel) return false;
  const ind = panel.querySelector('.jp-Notebook-ExecutionIndicator');
  const prompts = [...panel.querySelectorAll('.jp-Notebook .jp-CodeCell .jp-InputArea-prompt')];
  return ind !== null && ind.dataset.status === 'idle'
      && prompts.every((p) => !p.textContent.includes('*'));
}"""

#: IPython's rendering of an exception: a traceback, or the "Cell In[n], line m" of a
#: SyntaxError. A warning or a print to stderr has neither.
_ERROR_RE = re.compile(r"Traceback \(most recent call last\)|^\s*Cell In\[\d+\], line \d+", re.M)


def _exactly(label: str) -> re.Pattern:
    """A label matched whole (a trailing ellipsis allowed): "Run" but not "Run All Cells"."""
    return re.compile(rf"^\s*{re.escape(label)}\s*(\u2026|\.\.\.)?\s*$")


@dataclass
class Cell:
    """What the DOM shows of one cell."""

    index: int
    type: str
    prompt: str
    outputs: list[str]
    stderr: list[str]
    images: list[dict]
    mathjax: int
    mathjax_errors: int
    widget_figures: int = 0
    md_math: int = 0
    md_math_errors: int = 0
    md_math_gt: int = 0
    md_plain: str = ""

    @property
    def text(self) -> str:
        """All the cell's outputs as one text."""
        return "\n".join(self.outputs)

    @property
    def executed(self) -> bool:
        """The prompt holds an execution count, e.g. ``[3]:``."""
        return re.search(r"\[\d+\]", self.prompt) is not None

    @property
    def error(self) -> str | None:
        """The text of the exception the cell shows, or None."""
        found = [t for t in self.stderr if _ERROR_RE.search(t)]
        return "\n".join(found) if found else None

    @property
    def png_images(self) -> list[dict]:
        """The PNG images of the outputs that are decoded and have a non-zero size."""
        return [
            i
            for i in self.images
            if i["src"].startswith("data:image/png")
            and i["complete"]
            and i["width"] > 0
            and i["height"] > 0
        ]


class LabPage:
    """A Playwright ``page`` showing JupyterLab, with the learner's actions as methods."""

    def __init__(self, page, server: JupyterLabServer, shots: Path, prefix: str):
        self.page = page
        self.server = server
        self.shots = shots
        self.prefix = prefix
        self.console: list[tuple[str, str]] = []  # (type, text) of every console message
        self.page_errors: list[str] = []  # uncaught exceptions in the page
        self.failed_requests: list[str] = []  # HTTP errors and failed requests
        page.on("console", lambda m: self.console.append((m.type, m.text)))
        page.on("pageerror", lambda e: self.page_errors.append(str(e)))
        page.on("response", self._on_response)
        page.on("requestfailed", self._on_request_failed)

    def _on_request_failed(self, request) -> None:
        # ERR_ABORTED is a request cancelled by the page itself (a navigation, a closed tab).
        if "ERR_ABORTED" not in (request.failure or ""):
            self.failed_requests.append(
                f"failed ({request.failure}): {request.method} {request.url.split('?')[0]}"
            )

    def _on_response(self, response) -> None:
        if response.status >= 400:
            self.failed_requests.append(
                f"HTTP {response.status}: {response.request.method} {response.url.split('?')[0]}"
            )

    # --- evidence ---------------------------------------------------------------------------

    def screenshot(self, step: str) -> Path:
        """Save a screenshot of the window as ``<prefix>-<step>.png``."""
        self.shots.mkdir(parents=True, exist_ok=True)
        path = self.shots / f"{self.prefix}-{step}.png"
        self.page.screenshot(path=str(path))
        return path

    def problems(self) -> list[str]:
        """Console errors, uncaught page errors and failed requests seen so far."""
        found = [f"console.error: {text}" for kind, text in self.console if kind == "error"]
        found += [f"page error: {text}" for text in self.page_errors]
        return found + [f"request {text}" for text in self.failed_requests]

    # --- opening ----------------------------------------------------------------------------

    def open_lab(self, timeout: float = 90_000) -> None:
        """Open JupyterLab in a fresh workspace; wait for the menu bar and the file browser."""
        self.page.goto(self.server.url("lab?reset"))
        self.page.locator(".lm-MenuBar-itemLabel").first.wait_for(timeout=timeout)
        self.page.locator(".jp-DirListing-item").first.wait_for(timeout=timeout)

    def open_notebook(self, path: str, timeout: float = 90_000) -> None:
        """Open ``path`` by its URL ``/lab/tree/<path>`` and wait for its kernel to be idle."""
        self.page.goto(self.server.url(f"lab/tree/{path}?reset"))
        self._wait_for_notebook(path, timeout)

    def open_in_file_browser(self, path: str, timeout: float = 90_000) -> None:
        """Open ``path`` by double-clicking its folders, then the file, in the file browser."""
        *folders, name = path.split("/")
        for folder in folders:
            self._file_item(folder).dblclick()
            # The breadcrumbs end with the folder once the listing is of it.
            self.page.wait_for_function(
                "(name) => { const b = document.querySelector('.jp-BreadCrumbs');"
                " return b !== null && b.textContent.replace(/\\s+/g, '').endsWith(name + '/'); }",
                arg=folder,
                timeout=timeout,
            )
        self._file_item(name).dblclick()
        self._wait_for_notebook(path, timeout)

    def _file_item(self, name: str):
        return self.page.locator(".jp-DirListing-item").filter(
            has=self.page.locator(".jp-DirListing-itemText", has_text=_exactly(name))
        )

    def _wait_for_notebook(self, path: str, timeout: float) -> None:
        self.page.locator(f"{PANEL} .jp-Notebook .jp-Cell").first.wait_for(timeout=timeout)
        self.wait_for_kernel(path, timeout)

    def wait_for_kernel(self, path: str, timeout: float = 90_000) -> None:
        """Wait until the notebook's kernel is started, connected to the page, and idle.

        The toolbar shows "idle" for a moment before any kernel exists, so the server's own
        record of the session comes first: an idle kernel with a live connection.
        """
        deadline = time.monotonic() + timeout / 1000
        while True:
            kernel = self.server.kernel_of(path)
            if kernel and kernel.get("execution_state") == "idle" and kernel.get("connections"):
                break
            if time.monotonic() > deadline:
                raise TimeoutError(f"the kernel of {path} is not idle and connected: {kernel}")
            self.page.wait_for_timeout(200)
        self.page.wait_for_function(_NONE_RUNNING_JS, arg=PANEL, timeout=timeout)

    def wait_for_cell_count(self, n: int, timeout: float = 30_000) -> None:
        """Wait until all ``n`` cells of the notebook on show are attached to the page."""
        self.page.wait_for_function(
            "([sel, n]) => document.querySelectorAll(sel + ' .jp-Notebook .jp-Cell').length === n",
            arg=[PANEL, n],
            timeout=timeout,
        )

    # --- menus and dialogs ------------------------------------------------------------------

    def menu(self, *labels: str) -> None:
        """Click through the menu bar, e.g. ``menu("Run", "Run All Cells")``."""
        top, *items = labels
        self.page.locator(".lm-MenuBar-item").filter(
            has=self.page.locator(".lm-MenuBar-itemLabel", has_text=_exactly(top))
        ).click()
        for label in items:
            self.page.locator(".lm-Menu:not(.lm-mod-hidden) .lm-Menu-item").filter(
                has=self.page.locator(".lm-Menu-itemLabel", has_text=_exactly(label))
            ).click()

    def menu_labels(self, top: str) -> list[str]:
        """The labels of the items of menu ``top`` (opened, read, closed again)."""
        self.page.locator(".lm-MenuBar-item").filter(
            has=self.page.locator(".lm-MenuBar-itemLabel", has_text=_exactly(top))
        ).click()
        items = self.page.locator(".lm-Menu:not(.lm-mod-hidden) .lm-Menu-itemLabel")
        items.first.wait_for()
        labels = [t.strip() for t in items.all_inner_texts()]
        self.page.keyboard.press("Escape")
        return labels

    def menu_bar(self) -> list[str]:
        """The labels of the menu bar."""
        return [t.strip() for t in self.page.locator(".lm-MenuBar-itemLabel").all_inner_texts()]

    def dialog(self, title: str | re.Pattern | None = None, timeout: float = 60_000):
        """The open JupyterLab dialog (a locator), once it shows (with ``title``, if given)."""
        loc = self.page.locator(".jp-Dialog-content")
        if title is not None:
            loc = loc.filter(has=self.page.locator(".jp-Dialog-header", has_text=title))
        loc.wait_for(state="visible", timeout=timeout)
        return loc

    def close_dialog(self, button: str, timeout: float = 30_000) -> None:
        """Click the dialog button labelled ``button``; wait until the dialog is gone."""
        self.dialog(timeout=timeout).locator(".jp-Dialog-button", has_text=_exactly(button)).click()
        self.page.locator(".jp-Dialog").wait_for(state="detached", timeout=timeout)

    # --- running ----------------------------------------------------------------------------

    def _run(self, action, timeout: float) -> None:
        """Do ``action`` (which starts a run); wait until it has started, then until it is over.

        Started: some prompt changed (to ``[*]:`` or to a new execution count). Over: the
        kernel indicator is idle and no prompt is ``[*]:``. A run that stops at an exception
        leaves the cells after it unexecuted, as JupyterLab does for a learner.
        """
        before = self.page.evaluate(_PROMPTS_JS, PANEL)
        action()
        self.page.wait_for_function(
            f"([sel, before]) => ({_PROMPTS_JS})(sel) !== before",
            arg=[PANEL, before],
            timeout=timeout,
            polling=50,
        )
        self.page.wait_for_function(_NONE_RUNNING_JS, arg=PANEL, timeout=timeout)

    def run_all(self, timeout: float = 120_000) -> None:
        """Run > Run All Cells, and wait until the run is over."""
        self._run(lambda: self.menu("Run", "Run All Cells"), timeout)

    def restart_and_run_all(self, timeout: float = 120_000) -> None:
        """Kernel > Restart Kernel and Run All Cells..., confirm, and wait until it is over."""

        def action():
            self.menu("Kernel", "Restart Kernel and Run All Cells")
            self.close_dialog("Restart")

        self._run(action, timeout)

    def run_by_keyboard(self, times: int, timeout: float = 60_000) -> None:
        """Press Shift+Enter ``times`` times from the active cell (run it, go to the next)."""

        def action():
            for _ in range(times):
                self.page.keyboard.press("Shift+Enter")

        self._run(action, timeout)

    def cells(self) -> list[Cell]:
        """Every cell of the notebook on show, as the DOM shows it now."""
        raw = self.page.evaluate(_CELLS_JS, PANEL)
        if raw is None:
            raise AssertionError("no notebook is on show")
        return [Cell(index=i, **c) for i, c in enumerate(raw)]

    def wait_for_rendered_outputs(self, timeout: float = 60_000) -> None:
        """Wait until every output image is decoded and every LaTeX output typeset by MathJax."""
        self.page.wait_for_function(
            """(sel) => {
              const panel = document.querySelector(sel);
              if (!panel) return false;
              const imgs = [...panel.querySelectorAll('.jp-OutputArea-output img')];
              const tex = [...panel.querySelectorAll(
                  '.jp-OutputArea-output[data-mime-type="text/latex"]')];
              return imgs.every((i) => i.complete)
                  && tex.every((t) => t.querySelector('mjx-container, mjx-merror') !== null);
            }""",
            arg=PANEL,
            timeout=timeout,
        )

    def show_cell(self, index: int, attempts: int = 20) -> None:
        """Scroll cell ``index`` to the top of the notebook's view (before a screenshot).

        Cells off screen are not laid out (JupyterLab's windowing), so the first scroll lands on
        estimated heights: scroll again, frame by frame, until the cell's position holds still.
        """
        previous = None
        for _ in range(attempts):
            top = self.cell(index).evaluate("""(el) => new Promise((done) => {
                el.scrollIntoView({block: 'start'});
                requestAnimationFrame(() => requestAnimationFrame(
                    () => done(Math.round(el.getBoundingClientRect().top))));
            })""")
            if top == previous:
                return
            previous = top

    def cell(self, index: int):
        """A locator of cell ``index`` of the notebook on show."""
        return self.page.locator(f"{PANEL} .jp-Notebook .jp-Cell").nth(index)

    # --- editing ----------------------------------------------------------------------------

    def set_cell_source(self, index: int, text: str) -> None:
        """Replace the source of cell ``index`` by typing into its CodeMirror editor.

        Click into the editor (a rendered Markdown cell is double-clicked first), select all
        of it (Ctrl+A in an editor selects its text only), insert ``text`` as one input, as a
        paste does (auto-indent and bracket closing act on key presses, so the text arrives
        verbatim), then Escape to command mode with the cell still active.
        """
        cell = self.cell(index)
        cell.scroll_into_view_if_needed()
        editor = cell.locator(".jp-InputArea-editor .cm-content")
        if not editor.is_visible():  # a rendered Markdown cell: double-click opens its editor
            cell.dblclick()
        editor.click()
        self.page.keyboard.press("Control+a")
        self.page.keyboard.insert_text(text)
        self.page.keyboard.press("Escape")

    def save(self, timeout: float = 30_000) -> None:
        """File > Save Notebook; wait until the tab no longer marks unsaved changes."""
        self.menu("File", "Save Notebook")
        self.page.wait_for_function(
            "() => { const t = document.querySelector("
            "'.lm-DockPanel-tabBar .lm-TabBar-tab.lm-mod-current');"
            " return t !== null && !t.classList.contains('jp-mod-dirty'); }",
            timeout=timeout,
        )

    # --- nbgrader ---------------------------------------------------------------------------

    def validate(self, timeout: float = 120_000) -> str:
        """Click nbgrader's Validate button; the text of the result dialog (left open).

        The extension saves the notebook, runs it on the server, and shows "Validation
        Results" (or "Validation failed" / "Version Mismatch" when it cannot validate).
        """
        self.validate_button().click()
        return self.dialog(title=re.compile("Validation|Version"), timeout=timeout).inner_text()

    def validate_button(self):
        """nbgrader's Validate button in the toolbar of the notebook on show."""
        return self.page.locator(f"{PANEL} .jp-Toolbar-item").filter(has_text=_exactly("Validate"))
