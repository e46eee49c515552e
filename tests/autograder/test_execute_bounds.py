"""What the grader accepts from a student's kernel per cell and per notebook
(``autograder.grading.execute``), with a scripted kernel: no kernel is started."""

from __future__ import annotations

import queue

import pytest

from autograder.grading import execute
from autograder.grading.execute import run_cells
from autograder.kernel.harness import MIME


class ScriptedKernel:
    """A kernel manager and client in one: each executed cell answers with the messages
    ``script(index)`` returns, then goes idle."""

    def __init__(self, script):
        self.script, self.count, self.pending = script, 0, queue.Queue()

    def is_alive(self):
        return True

    def execute(self, code, **kwargs):
        msg_id = f"cell-{self.count}"
        for kind, content in self.script(self.count):
            self.pending.put(
                {
                    "header": {"msg_type": kind},
                    "parent_header": {"msg_id": msg_id},
                    "content": content,
                }
            )
        self.pending.put(
            {
                "header": {"msg_type": "status"},
                "parent_header": {"msg_id": msg_id},
                "content": {"execution_state": "idle"},
            }
        )
        self.count += 1
        return msg_id

    def get_iopub_msg(self, timeout):
        return self.pending.get(timeout=timeout)


def run(script, cells: int, output_kb: int = 64):
    kernel = ScriptedKernel(script)
    return run_cells(
        kernel, kernel, {i: f"cell {i}" for i in range(cells)}, 30, 300, output_kb=output_kb
    )


def kept_text(result) -> int:
    return sum(
        len(o.get("text", "")) + len(o.get("data", {}).get("text/plain", ""))
        for c in result.cells.values()
        for o in c.outputs
    )


def test_many_cells_each_under_the_cell_bound_are_cut_per_notebook():
    chunk = "x" * (64 * 1024)  # just what one cell may print under --output-kb 64
    result = run(lambda i: [("stream", {"name": "stdout", "text": chunk})], cells=400)
    assert kept_text(result) <= execute.NOTEBOOK_TEXT_CHARS + 200
    first_cut = min(i for i, c in result.cells.items() if c.truncated)
    assert not any(c.truncated for i, c in result.cells.items() if i < first_cut)
    assert all(c.status == "ok" for c in result.cells.values())  # every cell still ran
    cut = result.cells[first_cut].outputs[0]["text"]
    assert cut.endswith("[... output cut: more than the grader keeps per notebook ...]\n")
    assert all(result.cells[i].outputs == [] for i in range(first_cut + 1, 400))


def test_a_cell_over_its_own_bound_says_per_cell():
    result = run(lambda i: [("stream", {"name": "stdout", "text": "y" * 200_000})], cells=1)
    assert result.cells[0].truncated
    assert "keeps per cell" in result.cells[0].outputs[0]["text"]
    assert len(result.cells[0].outputs[0]["text"]) < 64 * 1024 + 200


@pytest.mark.slow
def test_payloads_are_bounded_per_notebook():
    big = {"cell": "test-rot-x", "outcomes": [{"value": "z" * 8_000_000}]}  # 8 MB each
    result = run(lambda i: [("display_data", {"data": {MIME: big}, "metadata": {}})] * 4, cells=10)
    kept = sum(len(c.payloads) for c in result.cells.values())
    assert kept * 8_000_000 <= execute.NOTEBOOK_PAYLOAD_CHARS
    assert kept >= 1 and any(c.truncated for c in result.cells.values())
    # the harness's own, small payload after a student's flood is still kept when it fits
    small = {"cell": "test-rot-x", "outcomes": [{"value": 1}]}
    result = run(lambda i: [("display_data", {"data": {MIME: small}, "metadata": {}})], cells=3)
    assert [len(c.payloads) for c in result.cells.values()] == [1, 1, 1]
    assert not any(c.truncated for c in result.cells.values())


def test_images_past_the_notebook_bound_are_dropped_and_said():
    png = "i" * 1_500_000
    result = run(
        lambda i: [
            ("display_data", {"data": {"image/png": png, "text/plain": "fig"}, "metadata": {}})
        ],
        cells=5,
    )
    images = [o for c in result.cells.values() for o in c.outputs if "image/png" in o["data"]]
    assert len(images) * len(png) <= execute.MAX_IMAGE_CHARS and len(images) == 2
    assert any(c.truncated for c in result.cells.values())
