"""Flow 2 of issue 5: a learner opens a lecture and runs it.

Opened through the file browser (folder, then notebook, by double-click), run with
Run > Run All Cells; the page must then show the lecture's figures (PNG images that decoded to a
non-zero size) and its sympy results typeset by MathJax (``mjx-container`` elements in the
outputs, no ``mjx-merror``), and no cell may show an exception.
"""

from __future__ import annotations

import json

import pytest

pytestmark = pytest.mark.browser

LECTURE = "course/02-euler-angles.ipynb"


def test_lecture_figure_and_typeset_sympy(lab):
    cells = json.loads((lab.server.root / LECTURE).read_text())["cells"]
    lab.open_lab()
    lab.open_in_file_browser(LECTURE)
    lab.wait_for_cell_count(len(cells))
    lab.screenshot("01-opened")

    lab.run_all()
    lab.wait_for_rendered_outputs()
    shown = lab.cells()
    errors = {c.index: c.error for c in shown if c.error}
    assert not errors, f"{LECTURE}: cells show exceptions: {errors}"
    not_run = [c.index for c in shown if c.type == "code" and not c.executed]
    assert not not_run, f"{LECTURE}: code cells {not_run} did not run"

    figures = [c for c in shown if c.png_images]
    typeset = [c for c in shown if c.mathjax]
    if figures:
        lab.show_cell(figures[0].index)
        lab.screenshot("02-figure")
    if typeset:
        lab.show_cell(typeset[0].index)
        lab.screenshot("03-sympy-typeset")
    assert figures, f"{LECTURE}: no output shows a decoded PNG figure"
    assert typeset, f"{LECTURE}: no output is typeset by MathJax"
    bad_math = [c.index for c in shown if c.mathjax_errors]
    assert not bad_math, f"{LECTURE}: MathJax could not typeset the outputs of cells {bad_math}"
