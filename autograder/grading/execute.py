"""Run a notebook's code cells in a (sandboxed) kernel and keep what came back, bounded.

The grader's client side of a student's kernel: the kernel itself is started by
:mod:`autograder.grading.sandbox`. Each code cell is sent with ``execute_request``; its output
messages are collected until the kernel is idle again, with

* a time bound per cell (``cell_timeout``) and for the whole notebook (``notebook_timeout``):
  past it the kernel is interrupted (an ``interrupt_request`` on the control channel, which
  works through the sandbox), and killed if it does not come back; the cells not run are
  marked so and the cells before keep what they produced;
* a bound on the text kept per cell (``Limits.output_kb``; stdout, stderr, tracebacks), so a
  50 MB print costs nothing but the time to read it, and per notebook (``NOTEBOOK_TEXT_CHARS``,
  all cells together: many cells of output each under the cell's bound make no huge feedback);
* a bound per notebook on the images kept (``MAX_IMAGE_CHARS``) and on the outcome payloads
  kept (``NOTEBOOK_PAYLOAD_CHARS``: what a student's own displays of that MIME type can make
  the grader hold); what is cut marks the cell ``truncated`` (the row's ``output-cut``);
* only inert output kinds kept for feedback (text and PNG/JPEG images: no HTML, SVG or
  JavaScript that could run in an instructor's browser);
* the outcome payloads of the harness (:data:`autograder.kernel.harness.MIME`) set apart.

A kernel that dies (``os._exit``, a segfault, the memory limit) ends the run: the cells that
finished before keep their results, and the run says ``kernel_died``.
"""

from __future__ import annotations

import json
import queue
import time
from dataclasses import dataclass, field

from ..kernel.harness import MIME

__all__ = ["KEEP_MIME", "CellRun", "RunResult", "run_cells"]

#: Kept image bytes per notebook (base64 text), beyond which images are dropped.
MAX_IMAGE_CHARS = 4_000_000
#: Largest outcome payloads per cell (several only if student code displays its own).
MAX_PAYLOADS = 4
#: Text kept per notebook, all cells together (each cell also has its own bound).
NOTEBOOK_TEXT_CHARS = 2_000_000
#: Outcome payloads kept per notebook, as JSON characters (the harness's own are far smaller).
NOTEBOOK_PAYLOAD_CHARS = 16_000_000
#: Seconds an interrupted kernel has to become idle before it is killed.
INTERRUPT_GRACE = 5.0
#: The output kinds kept for feedback (all a grading kernel needs to compute).
KEEP_MIME = ("text/plain", "image/png", "image/jpeg")


@dataclass
class CellRun:
    """What one code cell did: ``status`` is ok, error, timeout, dead (the kernel died while it
    ran) or not-run (the notebook stopped before it)."""

    index: int
    status: str = "not-run"
    outputs: list = field(default_factory=list)
    payloads: list = field(default_factory=list)
    ename: str = ""
    truncated: bool = False


@dataclass
class RunResult:
    cells: dict[int, CellRun] = field(default_factory=dict)
    kernel_died: bool = False
    timed_out: bool = False
    #: a cell ran out of time and did not come back when interrupted: the run ended there
    stuck: bool = False
    seconds: float = 0.0


@dataclass
class _NotebookBudget:
    """What the grader still accepts from the rest of the notebook (characters)."""

    text: int = NOTEBOOK_TEXT_CHARS
    images: int = MAX_IMAGE_CHARS
    payloads: int = NOTEBOOK_PAYLOAD_CHARS
    said: bool = False  # the cut of the notebook's text was told (in the cell it happened)


class _Collector:
    def __init__(self, run: CellRun, text_budget: int, notebook: _NotebookBudget):
        self.run, self.budget, self.notebook = run, text_budget, notebook

    def _cut(self) -> None:
        self.run.truncated = True

    def _text(self, text: str) -> str:
        room = min(self.budget, self.notebook.text)
        where = "per cell" if self.budget <= self.notebook.text else "per notebook"
        kept = text if len(text) <= room else text[: max(0, room)]
        self.budget -= len(kept)
        self.notebook.text -= len(kept)
        if len(kept) < len(text) and not self.run.truncated:
            self._cut()
            if where == "per cell" or not self.notebook.said:  # the notebook's cut, said once
                self.notebook.said = self.notebook.said or where == "per notebook"
                kept += f"\n[... output cut: more than the grader keeps {where} ...]\n"
        return kept

    def _payload(self, payload) -> None:
        if len(self.run.payloads) >= MAX_PAYLOADS:
            return
        try:
            size = len(json.dumps(payload, separators=(",", ":")))
        except (TypeError, ValueError):
            return
        if size > self.notebook.payloads:
            self._cut()
            return
        self.notebook.payloads -= size
        self.run.payloads.append(payload)

    def add(self, msg: dict) -> None:
        kind, content = msg["header"]["msg_type"], msg.get("content", {})
        outs = self.run.outputs
        if kind == "stream":
            text = self._text(str(content.get("text", "")))
            name = content.get("name") if content.get("name") in ("stdout", "stderr") else "stdout"
            if not text:
                return
            if outs and outs[-1]["output_type"] == "stream" and outs[-1]["name"] == name:
                outs[-1]["text"] += text
            else:
                outs.append({"output_type": "stream", "name": name, "text": text})
        elif kind in ("display_data", "execute_result"):
            data = content.get("data", {}) or {}
            if MIME in data:
                self._payload(data[MIME])
                return
            kept = {}
            if isinstance(data.get("text/plain"), str):
                kept["text/plain"] = self._text(data["text/plain"])
            for mime in KEEP_MIME[1:]:
                img = data.get(mime)
                if isinstance(img, str):
                    if len(img) <= self.notebook.images:
                        self.notebook.images -= len(img)
                        kept[mime] = img
                    else:
                        self._cut()
            if kept:
                out = {"output_type": "display_data", "data": kept, "metadata": {}}
                if kind == "execute_result":
                    out = {
                        "output_type": "execute_result",
                        "data": kept,
                        "metadata": {},
                        "execution_count": None,
                    }
                outs.append(out)
        elif kind == "error":
            self.run.ename = str(content.get("ename", "Error"))[:200]
            tb = [self._text(str(line)) for line in (content.get("traceback") or [])[:50]]
            outs.append(
                {
                    "output_type": "error",
                    "ename": self.run.ename,
                    "evalue": self._text(str(content.get("evalue", ""))[:2000]),
                    "traceback": [t for t in tb if t],
                }
            )
        elif kind == "clear_output":
            outs.clear()


def _interrupt(kc) -> None:
    msg = kc.session.msg("interrupt_request", {})
    kc.control_channel.send(msg)


def _wait_idle(kc, km, msg_id: str, collector: _Collector | None, until: float):
    """Read iopub until the kernel is idle for ``msg_id``: 'idle', 'timeout' or 'dead'."""
    while True:
        left = until - time.monotonic()
        if left <= 0:
            return "timeout"
        try:
            msg = kc.get_iopub_msg(timeout=min(0.5, left))
        except queue.Empty:
            if not km.is_alive():
                return "dead"
            continue
        if msg.get("parent_header", {}).get("msg_id") != msg_id:
            continue
        if msg["header"]["msg_type"] == "status":
            if msg["content"].get("execution_state") == "idle":
                return "idle"
            continue
        if collector is not None:
            collector.add(msg)


def run_cells(
    km,
    kc,
    sources: dict[int, str],
    cell_timeout: float,
    notebook_timeout: float,
    output_kb: int = 256,
) -> RunResult:
    """Run ``sources`` (cell index -> code, in order) on a started kernel; see the module doc.

    The caller starts and stops the kernel (:mod:`autograder.grading.sandbox`).
    """
    start = time.monotonic()
    deadline = start + notebook_timeout
    result = RunResult()
    notebook = _NotebookBudget()
    stopped = False
    for index, code in sources.items():
        run = CellRun(index)
        result.cells[index] = run
        if stopped:
            continue
        now = time.monotonic()
        if now >= deadline:
            result.timed_out = stopped = True
            continue
        if not km.is_alive():
            result.kernel_died = stopped = True
            continue
        collector = _Collector(run, output_kb * 1024, notebook)
        # the harness cells stay out of In/Out: the probes are no business of the notebook
        harness = code.startswith("import autograder.kernel.harness")
        msg_id = kc.execute(code, store_history=not harness, allow_stdin=False, stop_on_error=False)
        until = min(now + cell_timeout, deadline)
        state = _wait_idle(kc, km, msg_id, collector, until)
        if state == "idle":
            run.status = "error" if run.ename else "ok"
            continue
        if state == "dead":
            run.status = "dead"
            result.kernel_died = stopped = True
            continue
        # out of time: interrupt, and give up on the kernel if it does not come back
        run.status = "timeout"
        run.outputs.append(
            {
                "output_type": "error",
                "ename": "CellTimeoutError",
                "evalue": f"the cell ran longer than {cell_timeout:g} s"
                if until < deadline
                else f"the notebook ran longer than {notebook_timeout:g} s",
                "traceback": [],
            }
        )
        if until >= deadline:
            result.timed_out = True
        try:
            _interrupt(kc)
        except Exception:
            pass
        back = _wait_idle(kc, km, msg_id, None, time.monotonic() + INTERRUPT_GRACE)
        if back != "idle":
            result.timed_out = result.stuck = stopped = True
            if back == "dead":
                result.kernel_died = True
    result.seconds = time.monotonic() - start
    return result
