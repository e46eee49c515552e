"""Flow 2 of the browser tests, for every lecture: a learner opens a lecture and runs it.

Each lecture is opened through the file browser (folder, then notebook, by double-click) and run
with Run > Run All Cells. The page must then show:

* no exception in any cell, and every code cell executed;
* its figures: in a live JupyterLab ``lectures.figures.notebook_figures`` makes them ipympl
  widgets a learner turns with the mouse (a ``.jupyter-matplotlib`` canvas), so the lecture must
  show at least one of those (or decoded PNG images, should ipympl be missing);
* its sympy results typeset by MathJax (``mjx-container`` in the outputs, no ``mjx-merror``);
* its markdown math typeset cleanly: no MathJax error, no ``$`` left untypeset in the text, and
  no stray character inside a formula. The one that happens is a ``>``: JupyterLab takes the
  math out of the markdown *before* parsing it, so a formula that continues onto the next
  ``> `` line of a blockquote (an Errata box) swallows that ``>``. The test counts the ``>``
  relations MathJax typeset in each markdown cell and compares them with the ``>`` the author
  wrote inside the cell's formulas.

Screenshots of each lecture's first figure go to ``artifacts/browser/``.
"""

from __future__ import annotations

import json
import re
import urllib.request
from pathlib import Path

import pytest

pytestmark = pytest.mark.browser

COURSE = Path(__file__).resolve().parents[2] / "course"
LECTURES = sorted(f"course/{p.name}" for p in COURSE.glob("*.ipynb"))
#: Run All of one lecture on a loaded 2-core machine (ms).
RUN_TIMEOUT = 300_000

_MATH_RE = re.compile(r"\$\$.*?\$\$|\$[^$]*\$", re.DOTALL)


def intended_gt(markdown: str) -> int:
    """How many '>' the author put inside the formulas of a markdown cell (blockquote markers
    at the start of a line are markdown, not math)."""
    text = "\n".join(re.sub(r"^\s*>\s?", "", line) for line in markdown.splitlines())
    text = text.replace("\\$", "")
    return sum(m.count(">") + m.count("\\gt") for m in _MATH_RE.findall(text))


def test_intended_gt_counts_math_only():
    assert intended_gt("> a box with $x > 0$ and\n> $$ a > b $$") == 2
    assert intended_gt("> a box $R_x(\\alpha)$\n> > nested, no math") == 0
    assert intended_gt("text > arrow, $\\beta \\gt 0$") == 1


def _shut_down(lab, path: str) -> None:
    """End the lecture's kernel (nine lectures' kernels at once would crowd the machine)."""
    server = lab.server
    for s in server.api("api/sessions"):
        if s.get("path") == path:
            req = urllib.request.Request(
                f"{server.base_url}/api/sessions/{s['id']}",
                method="DELETE",
                headers={"Authorization": f"token {server.token}"},
            )
            urllib.request.urlopen(req, timeout=10).close()


@pytest.mark.parametrize("lecture", LECTURES, ids=[Path(p).stem for p in LECTURES])
def test_lecture_runs_and_renders_its_figures_and_math(lab, lecture):
    cells = json.loads((lab.server.root / lecture).read_text())["cells"]
    lab.open_lab()
    lab.open_in_file_browser(lecture)
    lab.wait_for_cell_count(len(cells))
    try:
        lab.run_all(timeout=RUN_TIMEOUT)
        lab.wait_for_rendered_outputs()
        shown = lab.cells()
        figures = [c for c in shown if c.png_images or c.widget_figures]
        if figures:
            lab.show_cell(figures[0].index)
            lab.screenshot(f"{Path(lecture).stem}-figure")
    finally:
        _shut_down(lab, lecture)

    errors = {c.index: c.error for c in shown if c.error}
    assert not errors, f"{lecture}: cells show exceptions: {errors}"
    not_run = [c.index for c in shown if c.type == "code" and not c.executed]
    assert not not_run, f"{lecture}: code cells {not_run} did not run"
    assert figures, f"{lecture}: no output shows a figure (a decoded PNG or an ipympl canvas)"
    assert any(c.widget_figures for c in shown), (
        f"{lecture}: no figure a learner can turn: notebook_figures() should switch a live "
        "JupyterLab to ipympl's widget backend"
    )
    assert any(c.mathjax for c in shown), f"{lecture}: no output is typeset by MathJax"
    bad_math = [c.index for c in shown if c.mathjax_errors]
    assert not bad_math, f"{lecture}: MathJax could not typeset the outputs of cells {bad_math}"

    markdown = [(c, cells[c.index]) for c in shown if c.type == "markdown"]
    md_errors = [c.index for c, _ in markdown if c.md_math_errors]
    assert not md_errors, f"{lecture}: MathJax errors in the markdown of cells {md_errors}"
    stray = [
        (c.index, c.md_math_gt, intended_gt("".join(src["source"])))
        for c, src in markdown
        if c.md_math_gt > intended_gt("".join(src["source"]))
    ]
    assert not stray, (
        f"{lecture}: stray '>' typeset inside formulas (cell, '>' shown, '>' written): {stray}; "
        "a formula continues onto the next '> ' line of a blockquote"
    )
    untypeset = [
        (c.index, c.md_plain[:80]) for c, _ in markdown if re.search(r"\$[^$\s][^$]*\$", c.md_plain)
    ]
    assert not untypeset, f"{lecture}: math left untypeset (cell, text): {untypeset}"
    assert sum(c.md_math for c, _ in markdown) > 0, f"{lecture}: no markdown math typeset"


def test_a_3d_figure_turns_with_the_mouse(lab):
    """In JupyterLab a lecture's 3D figure is an ipympl canvas: dragging turns the view."""
    lecture = "course/00-rotation-matrices.ipynb"
    lab.open_lab()
    lab.open_in_file_browser(lecture)
    try:
        lab.run_all(timeout=RUN_TIMEOUT)
        first = next(c for c in lab.cells() if c.widget_figures)
        lab.show_cell(first.index)
        canvas = lab.cell(first.index).locator(".jupyter-matplotlib canvas").last
        canvas.scroll_into_view_if_needed()
        lab.page.wait_for_timeout(1000)  # the first image arrives from the kernel
        before = canvas.screenshot()
        box = canvas.bounding_box()
        x, y = box["x"] + 0.2 * box["width"], box["y"] + 0.5 * min(box["height"], 600)
        lab.page.mouse.move(x, y)
        lab.page.mouse.down()
        lab.page.mouse.move(x + 150, y + 30, steps=10)
        lab.page.mouse.up()
        lab.page.wait_for_timeout(2000)  # the redrawn image arrives from the kernel
        after = canvas.screenshot()
        lab.screenshot("00-figure-turned")
    finally:
        _shut_down(lab, lecture)
    assert before != after, f"{lecture}: dragging the 3D figure did not change it"
