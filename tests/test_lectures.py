"""The lectures in course/*.ipynb: stored clean, well formed, and they run.

Every notebook in ``course/`` is picked up automatically (parametrised by file name). Two kinds of
tests:

* **static** (fast): stored without outputs and execution counts; the lecture derives with
  ``rotations.symbolic``, draws with ``lectures.figures`` (the course-side figures, built on
  ``rotations.plotting``; no plotting code pasted into the notebook) and calls
  ``figures.notebook_figures()``; it has an "Errata" box for each mistake of the
  notes that it corrects (at least as many as listed in ``EXPECTED_ERRATA``, each followed by
  the sympy cell that shows it), and no formula in a box continues onto the next ``> `` line
  (that renders a stray ``>``); code lines fit the notebook column (88 characters); no tool is
  used before the lecture that teaches it (``TAUGHT_LATER``); the angle-set lectures have an
  ``ipywidgets.interact`` version; a "Check yourself" section holds 2-3 questions, each a
  markdown question, an answer cell stored unanswered (``my_x = None`` or a stub raising
  NotImplementedError, with ``metadata.check_yourself = {"wrong": ..., "right": ...}``: a
  typical wrong answer and a right one, as replacement cells) and the cell
  ``from autograder.checks import practice, check_x`` / ``practice(check_x, my_x)``; the last
  markdown cell names the assignment ``exercises/<name>/<name>.ipynb``.
* **executed** (``@pytest.mark.slow``): each notebook runs top to bottom in a fresh kernel
  (nbclient, 120 s per cell) with no error; it writes **nothing to stderr**, at least one real
  figure (an ``image/png`` output of at least 200 x 150 pixels, a static PNG, not an ipympl
  canvas), printed lines of at most 88 characters; the text labels of every figure it draws
  (interactive ones included) do not overlap, no label is crossed by an arrow or a line, every
  legend swatch matches what is drawn, and no labelled axis is drawn end-on
  (``tests/figure_checks.py``, measured by a draw hook injected before the first cell); its
  unanswered questions say "Not answered yet"; and, run in a kernel of their own after the
  lecture's first cell, each question's wrong answer gets "Not yet right" and a message, its
  right answer "Well done".

The stderr policy. nbgrader scores a test cell that writes to stderr 0, and a learner reads
stderr as "something went wrong", so lectures never let warnings leak: a cell that demonstrates
a warning (the ``GimbalLockWarning`` of ``rotations.euler_from_matrix``) catches it with
``warnings.catch_warnings(record=True)`` and prints it to stdout. The only exceptions allowed are
the cells listed in ``ALLOWED_STDERR`` (lecture name -> cell ids), which is empty.

The notebooks run in parallel, ``LECTURE_JOBS`` at a time (default 2, the cores of the course's
CI machine); the wall time of the whole course and of each lecture is printed at the end of the
session and written to ``artifacts/lecture-timings.json``. The goal is under 60 s for all nine.
"""

from __future__ import annotations

import asyncio
import functools
import json
import os
import re
import struct
import time
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
COURSE = ROOT / "course"
EXERCISES = ROOT / "exercises"
LECTURE_NAMES = (
    "00-rotation-matrices",
    "01-fixed-angles",
    "02-euler-angles",
    "03-conventions",
    "04-homogeneous-transforms",
    "05-axis-angle",
    "06-quaternions",
    "07-rodrigues",
    "08-exponential-coordinates",
)
LECTURES = sorted(p.stem for p in COURSE.glob("*.ipynb"))

#: Minimum number of "Errata (notes, section N)" boxes per lecture: the mistakes of the notes in
#: that lecture's section that the lecture must correct (see each box for what they are).
#: 00 has no section in the notes; 01 (section 1) is correct as written.
EXPECTED_ERRATA = {
    "00-rotation-matrices": 0,
    "01-fixed-angles": 0,
    # section 2: the angle labels of R_x'y'z'(gamma, beta, alpha) = R_x(alpha) R_y(beta) R_z(gamma)
    "02-euler-angles": 1,
    # section 3: none ("All representations yield the same rotation" is right but terse: a Note)
    "03-conventions": 0,
    # section 4: the labels "W B H_G"; the translation (8, 1, 0) -> (8, 1, -1); R_z R_y R_z /
    # "same order zyz" for Z-X-Z ("Row operations" and "the order used here is not relevant"
    # are right but terse: Note boxes)
    "04-homogeneous-transforms": 3,
    # sections 5-8: the boxes written by the lectures' author (one each at the time of writing)
    "05-axis-angle": 1,
    "06-quaternions": 1,
    "07-rodrigues": 1,
    "08-exponential-coordinates": 1,
}
#: Lectures on angle sets: they need an ipywidgets.interact version and a gimbal-lock figure.
ANGLE_SET_LECTURES = {"01-fixed-angles", "02-euler-angles", "03-conventions"}
#: Cells allowed to write to stderr (lecture -> cell ids); see the module docstring.
ALLOWED_STDERR: dict[str, set[str]] = {}

ERRATA_RE = re.compile(
    r"^\s*(?:>\s*|<div[^>]*>\s*)\*\*Errata \(notes, section (\d+)\)\*\*", re.MULTILINE
)
CELL_TIMEOUT = 120


def read(name: str):
    return nbformat.read(COURSE / f"{name}.ipynb", as_version=4)


@functools.cache
def read_cached(name: str):
    """The stored notebook, read once per session for the static checks (do not modify it)."""
    return read(name)


def code_sources(nb) -> list[str]:
    return [c.source for c in nb.cells if c.cell_type == "code"]


def markdown_sources(nb) -> list[str]:
    return [c.source for c in nb.cells if c.cell_type == "markdown"]


# --------------------------------------------------------------------------------------------
# static checks
# --------------------------------------------------------------------------------------------
def test_the_course_has_its_nine_lectures():
    missing = [n for n in LECTURE_NAMES if n not in LECTURES]
    extra = [n for n in LECTURES if n not in LECTURE_NAMES]
    assert not missing, f"lectures missing from course/: {missing}"
    assert not extra, f"unexpected notebooks in course/ (name them like their assignment): {extra}"


@pytest.mark.parametrize("lecture", LECTURES)
def test_stored_without_outputs(lecture):
    nb = read_cached(lecture)
    nbformat.validate(nb)
    dirty = [
        i
        for i, c in enumerate(nb.cells)
        if c.cell_type == "code" and (c.outputs or c.execution_count is not None)
    ]
    assert not dirty, f"{lecture}: cells {dirty} carry outputs or execution counts; clear them"
    assert "widgets" not in nb.metadata, f"{lecture}: stored widget state; clear it"
    timed = [i for i, c in enumerate(nb.cells) if "execution" in c.get("metadata", {})]
    assert not timed, f"{lecture}: cells {timed} carry execution timing metadata"
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3"


def aliases(code: str) -> tuple[set[str], set[str]]:
    """Names under which a notebook imports the package ``rotations`` and the lectures' figures
    ``lectures.figures``."""
    ref, plot = set(), set()
    for m in re.finditer(r"^\s*import rotations(?: as (\w+))?\s*$", code, re.MULTILINE):
        ref.add(m.group(1) or "rotations")
    for m in re.finditer(r"^\s*from lectures import figures(?: as (\w+))?", code, re.MULTILINE):
        plot.add(m.group(1) or "figures")
    for m in re.finditer(r"^\s*import lectures\.figures as (\w+)", code, re.MULTILINE):
        plot.add(m.group(1))
    return ref, plot


def _uses(names: set[str], attribute_re: str, code: str) -> bool:
    return any(re.search(rf"\b{re.escape(n)}\.{attribute_re}", code) for n in names)


@pytest.mark.parametrize("lecture", LECTURES)
def test_derives_with_sympy_and_draws_with_the_shared_helper(lecture):
    nb = read_cached(lecture)
    code = "\n".join(code_sources(nb))
    assert nb.cells[0].cell_type == "markdown" and nb.cells[0].source.startswith(
        f"# {lecture[:2]} "
    ), f"{lecture}: the first cell must be the title '# {lecture[:2]} · ...'"
    assert "%matplotlib inline" in code, f"{lecture}: needs %matplotlib inline (PNG outputs)"
    assert re.search(
        r"^\s*from rotations import symbolic|^\s*import rotations\.symbolic", code, re.MULTILINE
    ), f"{lecture}: derive with rotations.symbolic"
    ref, plot = aliases(code)
    assert ref, f"{lecture}: import the reference package (import rotations as ...)"
    assert _uses(plot, r"plot_\w+\(", code), f"{lecture}: no figure from lectures.figures"
    # no plotting code pasted into the notebook: figures come from the shared helper
    # (lectures.figures has new_figure(projection=None)/plot_curves for 2D line plots too)
    pasted = [
        src.splitlines()[0][:60]
        for src in code_sources(nb)
        if re.search(
            r"^\s*(import matplotlib|from matplotlib|from mpl_toolkits)|\bplt\.|"
            r"\bax\w*\.(plot|quiver|plot3D|scatter|text|arrow|fill_between)\(|"
            r"add_subplot\(",
            src.replace("%matplotlib inline", ""),
            re.MULTILINE,
        )
    ]
    assert not pasted, (
        f"{lecture}: plotting code pasted into cells starting {pasted}; "
        "draw with lectures.figures (plot_frame, plot_curves, ...)"
    )


@pytest.mark.parametrize("lecture", LECTURES)
def test_errata_boxes(lecture):
    nb = read_cached(lecture)
    cells = nb.cells
    section = int(lecture[:2])
    boxes = []
    for i, c in enumerate(cells):
        if c.cell_type != "markdown":
            continue
        for m in ERRATA_RE.finditer(c.source):
            boxes.append((i, int(m.group(1))))
    expected = EXPECTED_ERRATA.get(lecture, 0)
    assert len(boxes) >= expected, (
        f"{lecture}: {len(boxes)} Errata boxes, expected at least {expected} "
        "(format: a blockquote or div starting '**Errata (notes, section N)**')"
    )
    for i, sec in boxes:
        assert sec == section, f"{lecture}: cell {i} is an erratum for section {sec}, not {section}"
        assert len(cells[i].source) > 200, f"{lecture}: cell {i}: say what the notes say and why"
        following = next((c for c in cells[i + 1 :] if c.cell_type == "code"), None)
        assert following is not None and re.search(r"\b(sp|sym|sympy)\.", following.source), (
            f"{lecture}: the Errata box in cell {i} must be followed by a sympy cell that shows it"
        )


@pytest.mark.parametrize("lecture", LECTURES)
def test_ends_with_the_exercise(lecture):
    last_md = [c for c in read_cached(lecture).cells if c.cell_type == "markdown"][-1].source
    assert f"exercises/{lecture}/{lecture}.ipynb" in last_md, (
        f"{lecture}: the last markdown cell must name the assignment "
        f"exercises/{lecture}/{lecture}.ipynb"
    )
    stale = re.search(r"next (one )?to be released|today only|not released yet", last_md)
    assert not stale, f"{lecture}: drop {stale.group(0)!r}: the assignment exists"


# --------------------------------------------------------------------------------------------
# check yourself: 2-3 questions answered in the lecture, judged by the assignments' checks
# --------------------------------------------------------------------------------------------
PRACTICE_RE = re.compile(
    r"^\s*from autograder\.checks import practice, (check_\w+)\s*\n"
    r"\s*practice\(\1,\s*(\w+)",
    re.MULTILINE,
)
#: The answer cell of a question, as stored: unanswered.
UNANSWERED_RE = re.compile(r"^\s*\w+\s*=\s*None\b|raise NotImplementedError", re.MULTILINE)


def questions(nb) -> list[dict]:
    """The check-yourself questions of a lecture, in order: for each, the cell indices of the
    question (markdown), the answer (code, stored unanswered, with ``metadata.check_yourself``
    holding a ``wrong`` and a ``right`` replacement) and the practice call; the check's name
    and the answer's name."""
    found = []
    cells = nb.cells
    for i, c in enumerate(cells):
        m = PRACTICE_RE.search(c.source) if c.cell_type == "code" else None
        if m:
            found.append(
                {
                    "question": i - 2,
                    "answer": i - 1,
                    "practice": i,
                    "check": m.group(1),
                    "name": m.group(2),
                }
            )
    return found


@pytest.mark.parametrize("lecture", LECTURES)
def test_has_two_or_three_check_yourself_questions(lecture):
    nb = read_cached(lecture)
    cells = nb.cells
    heading = [
        i
        for i, c in enumerate(cells)
        if c.cell_type == "markdown"
        and re.search(r"^#+ .*check yourself", c.source, re.IGNORECASE | re.MULTILINE)
    ]
    assert heading, f"{lecture}: no 'Check yourself' section"
    qs = questions(nb)
    assert 2 <= len(qs) <= 3, (
        f"{lecture}: {len(qs)} check-yourself questions, expected 2 or 3, each a markdown "
        "question, an answer cell (`my_x = None` or a stub raising NotImplementedError) and "
        "`from autograder.checks import practice, check_x` / `practice(check_x, my_x)`"
    )
    import autograder.checks as checks

    for q in qs:
        where = f"{lecture}: question before cell {q['practice']}"
        assert q["question"] > heading[0], f"{where} comes before the 'Check yourself' heading"
        assert cells[q["question"]].cell_type == "markdown", f"{where}: no question above it"
        answer = cells[q["answer"]]
        assert answer.cell_type == "code" and UNANSWERED_RE.search(answer.source), (
            f"{where}: the answer cell must be stored unanswered (`= None` or a stub)"
        )
        assert re.search(rf"\b{q['name']}\b", answer.source), (
            f"{where}: the answer cell does not define {q['name']}"
        )
        assert callable(getattr(checks, q["check"], None)), (
            f"{where}: autograder.checks has no {q['check']}"
        )
        meta = answer.metadata.get("check_yourself", {})
        assert meta.get("wrong") and meta.get("right"), (
            f"{where}: the answer cell needs metadata check_yourself = {{'wrong': <a typical "
            "wrong answer cell>, 'right': <a right one>}, for the test that runs them"
        )
        assert not UNANSWERED_RE.search(meta["wrong"]) and not UNANSWERED_RE.search(
            meta["right"]
        ), f"{where}: the wrong and right answers must be answers"


# --------------------------------------------------------------------------------------------
# what the learner sees: lines that fit the column, math that renders, no forward references
# --------------------------------------------------------------------------------------------
#: Characters of a code line that the notebook column shows without scrolling.
MAX_CODE_LINE = 88


@pytest.mark.parametrize("lecture", LECTURES)
def test_code_lines_fit_the_notebook_column(lecture):
    long = [
        (i, len(line), line[:50])
        for i, c in enumerate(read_cached(lecture).cells)
        if c.cell_type == "code"
        for line in c.source.splitlines()
        if len(line) > MAX_CODE_LINE
    ]
    assert not long, (
        f"{lecture}: code lines longer than {MAX_CODE_LINE} characters run past the editor's "
        f"edge (cell, length, start): {long}"
    )


def _math_breaks_in_blockquotes(source: str) -> list[str]:
    """Blockquote lines on which a $...$ or $$...$$ span opens but does not close: the next
    line's '> ' would be read as part of the formula (JupyterLab takes the math out before it
    parses the markdown)."""
    bad = []
    for line in source.splitlines():
        if not line.lstrip().startswith(">"):
            continue
        text = re.sub(r"\\\$", "", line)
        if text.count("$") % 2:
            bad.append(line.strip()[:70])
    return bad


@pytest.mark.parametrize("lecture", LECTURES)
def test_math_in_blockquotes_stays_on_one_line(lecture):
    bad = [
        (i, b)
        for i, c in enumerate(read_cached(lecture).cells)
        if c.cell_type == "markdown"
        for b in _math_breaks_in_blockquotes(c.source)
    ]
    assert not bad, (
        f"{lecture}: a formula continues onto the next '> ' line of a box, which renders a "
        f"stray '>' inside it; keep each formula on one line (cell, line): {bad}"
    )
    tiny = [
        i
        for i, c in enumerate(read_cached(lecture).cells)
        if c.cell_type == "markdown" and "smallmatrix" in c.source
    ]
    assert not tiny, f"{lecture}: cells {tiny} use smallmatrix; use a display bmatrix"


def test_the_blockquote_math_check_finds_a_broken_formula():
    assert _math_breaks_in_blockquotes("> text $a +\n> b$ more") == ["> text $a +", "> b$ more"]
    assert not _math_breaks_in_blockquotes("> text $a + b$ and $$c$$\n> plain, \\$5")


#: Tools of rotations.symbolic taught in a later lecture: (name, lecture that teaches it).
TAUGHT_LATER = [("exp_so3", 7), ("log_so3", 8), ("rodrigues", 7)]


@pytest.mark.parametrize("lecture", LECTURES)
def test_no_forward_references_to_later_tools(lecture):
    code = "\n".join(code_sources(read_cached(lecture)))
    early = [
        (name, n)
        for name, n in TAUGHT_LATER
        if int(lecture[:2]) < n and re.search(rf"\b\w+\.{name}\(", code)
    ]
    assert not early, f"{lecture}: uses {early} before the lecture that teaches it"


@pytest.mark.parametrize("lecture", LECTURES)
def test_figures_are_crisp_and_turnable(lecture):
    code = "\n".join(code_sources(read_cached(lecture)))
    ref, plot = aliases(code)
    assert _uses(plot, r"notebook_figures\(", code), (
        f"{lecture}: call figures.notebook_figures() in the first cell (after %matplotlib inline): "
        "retina PNGs headless, figures a learner can turn in JupyterLab"
    )


@pytest.mark.parametrize("lecture", sorted(ANGLE_SET_LECTURES & set(LECTURES)))
def test_angle_set_lectures_are_interactive_and_show_gimbal_lock(lecture):
    code = "\n".join(code_sources(read_cached(lecture)))
    assert re.search(r"\binteract\b", code) and "ipywidgets" in code
    assert _uses(aliases(code)[1], r"plot_gimbal_lock\(", code)
    assert "catch_warnings(record=True)" in code, "show the GimbalLockWarning, do not leak it"


# --------------------------------------------------------------------------------------------
# executed checks
# --------------------------------------------------------------------------------------------
#: Marks the line with which the injected last cell hands back the figure measurements.
FIGURES_MARK = "FIGURE-CHECKS-JSON:"
#: Cells put around every lecture that is executed: measure every figure as it is drawn
#: (tests/figure_checks.py, no extra drawing), then print what was found.
# (loaded from its file: putting tests/ on sys.path would let tests/rotations/, a folder without
# __init__.py, shadow the real package as a namespace package)
_HOOK_CELL = (
    "import importlib.util as _u, sys as _s\n"
    f"_spec = _u.spec_from_file_location('figure_checks', "
    f"{str(Path(__file__).parent / 'figure_checks.py')!r})\n"
    "_fc = _u.module_from_spec(_spec); _s.modules['figure_checks'] = _fc\n"
    "_spec.loader.exec_module(_fc); _fc.install_draw_hook()"
)
_REPORT_CELL = f"print({FIGURES_MARK!r} + _fc.findings_json())"


def _take_findings(nb) -> list[dict]:
    """Remove the injected cells from the executed notebook; return the figure findings."""
    first, last = nb.cells[0], nb.cells[-1]
    assert first.source == _HOOK_CELL and last.source == _REPORT_CELL
    del nb.cells[-1], nb.cells[0]
    for out in last.get("outputs", []):
        for line in out.get("text", "").splitlines():
            if line.startswith(FIGURES_MARK):
                return json.loads(line[len(FIGURES_MARK) :])
    return [
        {
            "cell": None,
            "title": "",
            "clashes": [],
            "error": "no report: the lecture "
            f"stopped before its end ({[o.get('ename') for o in last.get('outputs', [])]})",
        }
    ]


async def _execute_all(names: list[str], jobs: int) -> dict:
    from nbclient import NotebookClient

    gate = asyncio.Semaphore(jobs)
    results: dict = {}

    async def run(name):
        async with gate:
            nb = read(name)
            nb.cells.insert(0, nbformat.v4.new_code_cell(_HOOK_CELL))
            nb.cells.append(nbformat.v4.new_code_cell(_REPORT_CELL))
            client = NotebookClient(
                nb,
                timeout=CELL_TIMEOUT,
                kernel_name="python3",
                resources={"metadata": {"path": str(COURSE)}},
            )
            start = time.perf_counter()
            error = None
            try:
                await client.async_execute()
            except Exception as exc:  # recorded; the tests report it per lecture
                error = f"{type(exc).__name__}: {exc}"
            seconds = time.perf_counter() - start
            figures = _take_findings(nb)
            results[name] = {"nb": nb, "seconds": seconds, "error": error, "figures": figures}

    await asyncio.gather(*(run(n) for n in names))
    return results


class _TimingSummary:
    """A plugin registered by the fixture: prints the lecture timings in pytest's summary."""

    def __init__(self, lines: list[str]):
        self.lines = lines

    def pytest_terminal_summary(self, terminalreporter):
        terminalreporter.section("lecture execution times")
        for line in self.lines:
            terminalreporter.write_line(line)


@pytest.fixture(scope="session")
def executed(request):
    """Execute, in parallel, every lecture that the selected tests ask for; report the times."""
    wanted = sorted(
        {
            item.callspec.params["lecture"]
            for item in request.session.items
            if "executed" in getattr(item, "fixturenames", ())
            and hasattr(item, "callspec")
            and "lecture" in item.callspec.params
        }
    )
    jobs = max(1, int(os.environ.get("LECTURE_JOBS", "2")))
    start = time.perf_counter()
    results = asyncio.run(_execute_all(wanted, jobs))
    wall = time.perf_counter() - start
    lines = [
        f"lectures: {len(wanted)} executed in {wall:.1f} s wall with {jobs} at a time "
        f"(sum of the lectures {sum(r['seconds'] for r in results.values()):.1f} s)"
    ]
    lines += [f"  {name}: {results[name]['seconds']:.1f} s" for name in wanted]
    request.config.pluginmanager.register(_TimingSummary(lines), "lecture-timings")
    artifacts = ROOT / "artifacts"
    artifacts.mkdir(exist_ok=True)
    (artifacts / "lecture-timings.json").write_text(
        json.dumps(
            {
                "jobs": jobs,
                "wall_seconds": round(wall, 2),
                "lectures": {n: round(results[n]["seconds"], 2) for n in wanted},
            },
            indent=2,
        )
        + "\n"
    )
    return results


def _outputs(nb):
    """(cell index, cell id, output) for every output, widget outputs included."""
    for i, cell in enumerate(nb.cells):
        for out in cell.get("outputs", []):
            yield i, cell.get("id"), out
    for model in (
        nb.metadata.get("widgets", {})
        .get("application/vnd.jupyter.widget-state+json", {})
        .get("state", {})
        .values()
    ):
        for out in model.get("state", {}).get("outputs", []) or []:
            yield None, None, out


def _png_size(b64: str) -> tuple[int, int]:
    import base64

    data = base64.b64decode(b64)
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    return struct.unpack(">II", data[16:24])


@pytest.mark.slow
@pytest.mark.parametrize("lecture", LECTURES)
def test_executes_from_a_clean_kernel(executed, lecture):
    result = executed[lecture]
    assert result["error"] is None, f"{lecture} failed to execute:\n{result['error'][:3000]}"
    errors = [
        (i, o.get("ename"), o.get("evalue"))
        for i, _, o in _outputs(result["nb"])
        if o.get("output_type") == "error"
    ]
    assert not errors, f"{lecture}: error outputs {errors}"


@pytest.mark.slow
@pytest.mark.parametrize("lecture", LECTURES)
def test_writes_nothing_to_stderr(executed, lecture):
    allowed = ALLOWED_STDERR.get(lecture, set())
    leaks = [
        (i, o.get("text", "")[:300])
        for i, cid, o in _outputs(executed[lecture]["nb"])
        if o.get("output_type") == "stream" and o.get("name") == "stderr" and cid not in allowed
    ]
    assert not leaks, f"{lecture}: stderr output (catch and print warnings instead): {leaks}"


@pytest.mark.slow
@pytest.mark.parametrize("lecture", LECTURES)
def test_renders_figures(executed, lecture):
    sizes = [
        _png_size(o["data"]["image/png"])
        for _, _, o in _outputs(executed[lecture]["nb"])
        if o.get("output_type") in ("display_data", "execute_result")
        and "image/png" in o.get("data", {})
    ]
    figures = [s for s in sizes if s[0] >= 200 and s[1] >= 150]
    assert figures, f"{lecture}: no figure rendered (PNG outputs of sizes {sizes})"
    canvases = [
        i
        for i, _, o in _outputs(executed[lecture]["nb"])
        if "application/vnd.jupyter.widget-view+json" in o.get("data", {})
        and "image/png" in o.get("data", {})
    ]
    assert not canvases, (
        f"{lecture}: cells {canvases} show ipympl canvases in a headless run; "
        "notebook_figures() must keep static PNGs outside a live JupyterLab"
    )


@pytest.mark.slow
def test_notebook_figures_is_static_under_nbconvert_execute():
    """nbconvert --execute sets JPY_SESSION_NAME like a Jupyter server; figures stay PNGs."""
    from nbconvert.preprocessors import ExecutePreprocessor

    nb = nbformat.v4.new_notebook(
        cells=[
            nbformat.v4.new_code_cell(
                "%matplotlib inline\nfrom lectures import "
                "figures\nprint(figures.notebook_figures())"
            )
        ]
    )
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    ExecutePreprocessor(timeout=CELL_TIMEOUT).preprocess(
        nb, {"metadata": {"path": str(COURSE), "filename": "probe.ipynb"}}
    )
    assert nb.cells[0].outputs[0]["text"].strip() == "static"


@pytest.mark.slow
@pytest.mark.parametrize("lecture", LECTURES)
def test_figure_labels_do_not_overlap(executed, lecture):
    """Every figure the lecture draws (interactive ones included), measured as it was drawn."""
    figures = executed[lecture]["figures"]
    nb = executed[lecture]["nb"]
    cell_of = {c.get("execution_count"): i for i, c in enumerate(nb.cells) if c.cell_type == "code"}
    assert figures, f"{lecture}: no figure was drawn"
    broken = [f["error"] for f in figures if f.get("error")]
    assert not broken, f"{lecture}: the labels could not be measured: {broken}"
    clashes = [
        f"cell {cell_of.get(f['cell'], '?')} ({f['title'][:60]!r}): {line}"
        for f in figures
        for line in f["clashes"]
    ]
    assert not clashes, (
        f"{lecture}: text labels print over each other (tests/figure_checks.py):\n  "
        + "\n  ".join(clashes)
    )


#: What the figure checks find besides text over text (tests/figure_checks.py, ``problems``).
FIGURE_FINDINGS = {
    "covers": "a label is crossed by an arrow, an arrowhead or a line",
    "legends": "a legend swatch has a colour or line style that nothing drawn has",
    "end_on": "a labelled axis is drawn end-on (a dot, its label on the origin)",
}


@pytest.mark.slow
@pytest.mark.parametrize("finding", list(FIGURE_FINDINGS))
@pytest.mark.parametrize("lecture", LECTURES)
def test_figures_are_readable(executed, lecture, finding):
    """Labels clear of arrows and lines, legends that match, no labelled axis seen end-on."""
    figures = executed[lecture]["figures"]
    nb = executed[lecture]["nb"]
    cell_of = {c.get("execution_count"): i for i, c in enumerate(nb.cells) if c.cell_type == "code"}
    assert figures, f"{lecture}: no figure was drawn"
    found = [
        f"cell {cell_of.get(f['cell'], '?')} ({f['title'][:60]!r}): {line}"
        for f in figures
        for line in f.get(finding, [])
    ]
    assert not found, (
        f"{lecture}: {FIGURE_FINDINGS[finding]} (tests/figure_checks.py):\n  " + "\n  ".join(found)
    )


@pytest.mark.slow
@pytest.mark.parametrize("lecture", LECTURES)
def test_check_yourself_runs_unanswered(executed, lecture):
    nb = executed[lecture]["nb"]
    qs = questions(nb)
    assert qs, f"{lecture}: no check-yourself questions"
    for q in qs:
        text = "".join(o.get("text", "") for o in nb.cells[q["practice"]].get("outputs", []))
        assert text.startswith("Not answered yet"), (
            f"{lecture}: cell {q['practice']} (unanswered) should say 'Not answered yet', "
            f"printed {text[:200]!r}"
        )


def _answers_notebook(nb) -> tuple[nbformat.NotebookNode, list[tuple[dict, str, int]]]:
    """The lecture's first code cell, then for each question: its wrong answer, the practice
    cell, its right answer, the practice cell. Returns it and (question, kind, cell index)."""
    first = next(c for c in nb.cells if c.cell_type == "code")
    cells = [nbformat.v4.new_code_cell(first.source)]
    where = []
    for q in questions(nb):
        meta = nb.cells[q["answer"]].metadata["check_yourself"]
        for kind in ("wrong", "right"):
            cells.append(nbformat.v4.new_code_cell(meta[kind]))
            cells.append(nbformat.v4.new_code_cell(nb.cells[q["practice"]].source))
            where.append((q, kind, len(cells) - 1))
    answers = nbformat.v4.new_notebook(cells=cells, metadata=nb.metadata)
    return answers, where


@pytest.fixture(scope="session")
def answered(request):
    """Each lecture's questions answered wrong, then right, in a kernel of their own."""
    from nbclient import NotebookClient

    wanted = sorted(
        {
            item.callspec.params["lecture"]
            for item in request.session.items
            if "answered" in getattr(item, "fixturenames", ()) and hasattr(item, "callspec")
        }
    )

    async def run_all():
        gate = asyncio.Semaphore(max(1, int(os.environ.get("LECTURE_JOBS", "2"))))
        out = {}

        async def run(name):
            async with gate:
                nb, where = _answers_notebook(read(name))
                client = NotebookClient(
                    nb,
                    timeout=CELL_TIMEOUT,
                    kernel_name="python3",
                    resources={"metadata": {"path": str(COURSE)}},
                )
                try:
                    await client.async_execute()
                    error = None
                except Exception as exc:
                    error = f"{type(exc).__name__}: {exc}"
                out[name] = {"nb": nb, "where": where, "error": error}

        await asyncio.gather(*(run(n) for n in wanted))
        return out

    return asyncio.run(run_all())


@pytest.mark.slow
@pytest.mark.parametrize("lecture", LECTURES)
def test_check_yourself_wrong_answers_get_a_message(answered, lecture):
    result = answered[lecture]
    assert result["error"] is None, f"{lecture}: the answers did not run: {result['error']}"
    nb = result["nb"]
    for q, kind, i in result["where"]:
        text = "".join(o.get("text", "") for o in nb.cells[i].get("outputs", []))
        label = f"{lecture}: question {q['name']} answered {kind} ({nb.cells[i - 1].source!r})"
        if kind == "wrong":
            assert text.startswith("Not yet right") and len(text.splitlines()) >= 2, (
                f"{label}: expected 'Not yet right' and a message, got {text!r}"
            )
        else:
            assert "Well done" in text, f"{label}: expected 'Well done', got {text!r}"


#: Characters of a printed line that the notebook column shows without wrapping.
MAX_PRINTED_LINE = 88


@pytest.mark.slow
@pytest.mark.parametrize("lecture", LECTURES)
def test_printed_lines_fit_the_notebook_column(executed, lecture):
    long = [
        (i, len(line), line[:60])
        for i, _, o in _outputs(executed[lecture]["nb"])
        if o.get("output_type") == "stream"
        for line in o.get("text", "").splitlines()
        if len(line) > MAX_PRINTED_LINE
    ]
    assert not long, (
        f"{lecture}: printed lines longer than {MAX_PRINTED_LINE} characters wrap in the middle "
        f"of a word or number in the notebook (cell, length, start): {long}"
    )
