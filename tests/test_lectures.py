"""The lectures in course/*.ipynb: stored clean, well formed, and they run.

Every notebook in ``course/`` is picked up automatically (parametrised by file name). Two kinds of
tests:

* **static** (fast): stored without outputs and execution counts; the lecture derives with
  ``rotations.symbolic``, draws with ``rotations.plotting`` (no plotting code pasted into the
  notebook), has an "Errata" box for each mistake of the notes that it corrects (at least as
  many as listed in ``EXPECTED_ERRATA``, each followed by the sympy cell that shows it), the
  angle-set lectures have an ``ipywidgets.interact`` version, and the lecture ends with a "Try it
  yourself" cell with an ``assert`` and a pointer to ``exercises/<same name>/``.
* **executed** (``@pytest.mark.slow``): each notebook runs top to bottom in a fresh kernel
  (nbclient, 120 s per cell) with no error; it writes **nothing to stderr** and at least one
  real figure (an ``image/png`` output of at least 200 x 150 pixels).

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
    # section 3: "All representations yield the same rotation"
    "03-conventions": 1,
    # section 4: the labels "W B H_G"; "Row operations"; the translation (8, 1, 0) -> (8, 1, -1);
    # "the order used here is not relevant"; R_z R_y R_z / "same order zyz" for Z-X-Z
    "04-homogeneous-transforms": 5,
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
        i for i, c in enumerate(nb.cells)
        if c.cell_type == "code" and (c.outputs or c.execution_count is not None)
    ]
    assert not dirty, f"{lecture}: cells {dirty} carry outputs or execution counts; clear them"
    assert "widgets" not in nb.metadata, f"{lecture}: stored widget state; clear it"
    timed = [i for i, c in enumerate(nb.cells) if "execution" in c.get("metadata", {})]
    assert not timed, f"{lecture}: cells {timed} carry execution timing metadata"
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3"


def aliases(code: str) -> tuple[set[str], set[str]]:
    """Names under which a notebook imports the package ``rotations`` and ``rotations.plotting``."""
    ref, plot = set(), set()
    for m in re.finditer(r"^\s*import rotations(?: as (\w+))?\s*$", code, re.MULTILINE):
        ref.add(m.group(1) or "rotations")
    for m in re.finditer(r"^\s*from rotations import plotting(?: as (\w+))?", code, re.MULTILINE):
        plot.add(m.group(1) or "plotting")
    for m in re.finditer(r"^\s*import rotations\.plotting as (\w+)", code, re.MULTILINE):
        plot.add(m.group(1))
    plot |= {f"{r}.plotting" for r in ref}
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
    assert re.search(r"^\s*from rotations import symbolic|^\s*import rotations\.symbolic", code,
                     re.MULTILINE), f"{lecture}: derive with rotations.symbolic"
    ref, plot = aliases(code)
    assert ref, f"{lecture}: import the reference package (import rotations as ...)"
    assert _uses(plot, r"plot_\w+\(", code), f"{lecture}: no figure from rotations.plotting"
    # no plotting code pasted into the notebook: figures come from the shared helper
    # (rotations.plotting has new_panels/plot_curves for 2D line plots too)
    pasted = [
        src.splitlines()[0][:60] for src in code_sources(nb)
        if re.search(r"^\s*(import matplotlib|from matplotlib|from mpl_toolkits)|\bplt\.|"
                     r"\bax\w*\.(plot|quiver|plot3D|scatter|text|arrow|fill_between)\(|"
                     r"add_subplot\(", src.replace("%matplotlib inline", ""), re.MULTILINE)
    ]
    assert not pasted, (
        f"{lecture}: plotting code pasted into cells starting {pasted}; "
        "draw with rotations.plotting (plot_frame, plot_curves, ...)"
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
        following = next((c for c in cells[i + 1:] if c.cell_type == "code"), None)
        assert following is not None and re.search(r"\b(sp|sym|sympy)\.", following.source), (
            f"{lecture}: the Errata box in cell {i} must be followed by a sympy cell that shows it"
        )


@pytest.mark.parametrize("lecture", LECTURES)
def test_ends_with_try_it_and_the_exercise(lecture):
    nb = read_cached(lecture)
    cells = nb.cells
    last_md = [c for c in cells if c.cell_type == "markdown"][-1].source
    assert f"exercises/{lecture}/" in last_md, (
        f"{lecture}: the last markdown cell must point to exercises/{lecture}/"
    )
    if not (EXERCISES / lecture).is_dir():
        assert "next" in last_md and "released" in last_md, (
            f"{lecture}: exercises/{lecture}/ does not exist yet; say it is the next to be released"
        )
    try_it = [i for i, c in enumerate(cells)
              if c.cell_type == "markdown" and re.search(r"^#+ .*try it yourself", c.source,
                                                         re.IGNORECASE | re.MULTILINE)]
    assert try_it, f"{lecture}: no 'Try it yourself' section"
    following = next((c for c in cells[try_it[-1] + 1:] if c.cell_type == "code"), None)
    assert following is not None and re.search(r"^\s*assert\b", following.source, re.MULTILINE), (
        f"{lecture}: the 'Try it yourself' cell must check the learner's answer with assert"
    )
    ref, _ = aliases("\n".join(code_sources(nb)))
    assert _uses(ref, r"\w+", following.source), (
        f"{lecture}: the 'Try it yourself' check must use the reference package"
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
async def _execute_all(names: list[str], jobs: int) -> dict:
    from nbclient import NotebookClient

    gate = asyncio.Semaphore(jobs)
    results: dict = {}

    async def run(name):
        async with gate:
            nb = read(name)
            client = NotebookClient(
                nb, timeout=CELL_TIMEOUT, kernel_name="python3",
                resources={"metadata": {"path": str(COURSE)}},
            )
            start = time.perf_counter()
            error = None
            try:
                await client.async_execute()
            except Exception as exc:  # recorded; the tests report it per lecture
                error = f"{type(exc).__name__}: {exc}"
            results[name] = {"nb": nb, "seconds": time.perf_counter() - start, "error": error}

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
    wanted = sorted({
        item.callspec.params["lecture"] for item in request.session.items
        if "executed" in getattr(item, "fixturenames", ()) and hasattr(item, "callspec")
        and "lecture" in item.callspec.params
    })
    jobs = max(1, int(os.environ.get("LECTURE_JOBS", "2")))
    start = time.perf_counter()
    results = asyncio.run(_execute_all(wanted, jobs))
    wall = time.perf_counter() - start
    lines = [f"lectures: {len(wanted)} executed in {wall:.1f} s wall with {jobs} at a time "
             f"(sum of the lectures {sum(r['seconds'] for r in results.values()):.1f} s)"]
    lines += [f"  {name}: {results[name]['seconds']:.1f} s" for name in wanted]
    request.config.pluginmanager.register(_TimingSummary(lines), "lecture-timings")
    artifacts = ROOT / "artifacts"
    artifacts.mkdir(exist_ok=True)
    (artifacts / "lecture-timings.json").write_text(json.dumps({
        "jobs": jobs, "wall_seconds": round(wall, 2),
        "lectures": {n: round(results[n]["seconds"], 2) for n in wanted},
    }, indent=2) + "\n")
    return results


def _outputs(nb):
    """(cell index, cell id, output) for every output, widget outputs included."""
    for i, cell in enumerate(nb.cells):
        for out in cell.get("outputs", []):
            yield i, cell.get("id"), out
    for model in nb.metadata.get("widgets", {}).get(
        "application/vnd.jupyter.widget-state+json", {}
    ).get("state", {}).values():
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
    errors = [(i, o.get("ename"), o.get("evalue")) for i, _, o in _outputs(result["nb"])
              if o.get("output_type") == "error"]
    assert not errors, f"{lecture}: error outputs {errors}"


@pytest.mark.slow
@pytest.mark.parametrize("lecture", LECTURES)
def test_writes_nothing_to_stderr(executed, lecture):
    allowed = ALLOWED_STDERR.get(lecture, set())
    leaks = [(i, o.get("text", "")[:300]) for i, cid, o in _outputs(executed[lecture]["nb"])
             if o.get("output_type") == "stream" and o.get("name") == "stderr"
             and cid not in allowed]
    assert not leaks, f"{lecture}: stderr output (catch and print warnings instead): {leaks}"


@pytest.mark.slow
@pytest.mark.parametrize("lecture", LECTURES)
def test_renders_figures(executed, lecture):
    sizes = [_png_size(o["data"]["image/png"]) for _, _, o in _outputs(executed[lecture]["nb"])
             if o.get("output_type") in ("display_data", "execute_result")
             and "image/png" in o.get("data", {})]
    figures = [s for s in sizes if s[0] >= 200 and s[1] >= 150]
    assert figures, f"{lecture}: no figure rendered (PNG outputs of sizes {sizes})"
