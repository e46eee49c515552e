"""Bounded notebook execution for nbclient, shared by the grader and the learner's self-check.

nbclient (and so nbgrader) bounds each cell (``timeout``) but not a notebook: a notebook with
k looping cells takes k timeouts, and a kernel that does not come back after the timeout's
interrupt (code that catches ``KeyboardInterrupt``) makes nbgrader abandon the whole notebook
(``CellTimeoutError`` while waiting for the cell's output) or, without nbgrader, costs one
timeout per remaining cell.  ``BoundedCells`` is mixed into a ``NotebookClient`` subclass:

- the notebook has a deadline, ``notebook_timeout`` seconds after ``start_clock()``; each cell
  gets ``min(timeout, time left)`` (at least 1 s);
- once the deadline has passed, or the kernel is stuck, the remaining code cells are not run:
  each gets one error output (``NotebookTimeoutError``), so a test cell among them scores 0
  like a cell that timed out, while the cells that ran keep their results.

Subclasses may run something before and after each cell (``before_cell``, ``after_cell``).
"""

from __future__ import annotations

from time import monotonic

from nbclient.exceptions import CellTimeoutError
from nbclient.util import run_sync
from nbformat.notebooknode import NotebookNode

#: ``ename`` of the error output given to cells not run because the notebook ran out of time.
NOTEBOOK_TIMEOUT_ENAME = "NotebookTimeoutError"
#: ``ename`` nbgrader and the self-check give to a cell that ran out of time.
CELL_TIMEOUT_ENAME = "CellTimeoutError"


def not_run(cell, ename: str, why: str) -> None:
    """Give ``cell`` a single error output saying why it was not (completely) run."""
    cell.outputs = [NotebookNode(output_type="error", ename=ename, evalue=why,
                                 traceback=[f"{ename}: {why}"])]
    cell.execution_count = None


class BoundedCells:
    """Mixin for ``nbclient.NotebookClient`` subclasses; they declare ``notebook_timeout``
    (seconds; None or <= 0: no bound on the notebook)."""

    _deadline: float | None = None
    _stuck: str = ""  # why the remaining cells are not run ("" while all is well)

    def start_clock(self) -> None:
        """Start the notebook's time bound (call before executing a notebook)."""
        bound = self.notebook_timeout
        self._deadline = monotonic() + bound if bound is not None and bound > 0 else None
        self._stuck = ""

    def _time_left(self) -> float | None:
        return None if self._deadline is None else self._deadline - monotonic()

    def _get_timeout(self, cell):
        """Per-cell timeout, never beyond the notebook's deadline (at least 1 s)."""
        timeout = super()._get_timeout(cell)
        left = self._time_left()
        if left is None or cell is None:
            return timeout
        left = max(1, int(left + 0.999))
        return left if timeout is None else min(timeout, left)

    async def before_cell(self, cell):
        """Called before each code cell that runs; its result is given to ``after_cell``."""
        return None

    def after_cell(self, cell, before) -> None:
        """Called after each code cell that ran (also when it timed out)."""

    async def async_execute_cell(self, cell, cell_index, execution_count=None, store_history=True):
        """Run the cell; or, once the deadline passed or the kernel is stuck, mark it not run."""
        runnable = cell.cell_type == "code" and cell.source.strip()
        if not runnable:
            return await super().async_execute_cell(
                cell, cell_index, execution_count=execution_count, store_history=store_history)
        left = self._time_left()
        if not self._stuck and left is not None and left <= 0:
            self._stuck = (f"not run: the notebook exceeded its time limit of "
                           f"{self.notebook_timeout} s (an earlier cell ran too long)")
            self.log.error("Notebook time bound (%ss) reached at cell %s",
                           self.notebook_timeout, cell_index)
        if self._stuck:
            not_run(cell, NOTEBOOK_TIMEOUT_ENAME, self._stuck)
            return cell
        before = await self.before_cell(cell)
        try:
            cell = await super().async_execute_cell(
                cell, cell_index, execution_count=execution_count, store_history=store_history)
        except CellTimeoutError:
            # nbclient gave up waiting for the cell to finish after interrupting the kernel
            self._stuck = ("not run: an earlier cell ran out of time and the kernel could not "
                           "be interrupted")
            self.log.error("Kernel not responding after a timeout at cell %s", cell_index)
            not_run(cell, CELL_TIMEOUT_ENAME,
                    f"the cell ran longer than {self._get_timeout(cell)} s and could not be "
                    "interrupted (does it catch KeyboardInterrupt?)")
        self.after_cell(cell, before)
        return cell

    # nbclient binds the synchronous wrapper to its own coroutine: rebind it to ours
    execute_cell = run_sync(async_execute_cell)
