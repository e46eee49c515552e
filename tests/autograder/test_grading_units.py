"""Units of the grading judge (no kernels): the plain-data protocol, the srepr parser, the
assembly of the notebook to run, the plan/judge replay and the static integrity analysis."""

from __future__ import annotations

import json
import re

import nbformat
import numpy as np
import pytest
import sympy as sp

from autograder.checks.integrity import forbidden_in, static_flags
from autograder.grading.assemble import assemble
from autograder.grading.judge import judge_cell, plan_cell
from autograder.grading.source import split_hidden, student_names
from autograder.kernel.decode import DecodeError, Opaque, decode, parse_srepr
from autograder.kernel.encode import encode
from autograder.kernel.harness import answer_probe


def roundtrip(x):
    return decode(json.loads(json.dumps(encode(x))))


@pytest.mark.parametrize(
    "value",
    [
        None,
        True,
        3,
        -2.5,
        float("inf"),
        1 + 2j,
        "text",
        [1, 2.0, None],
        (1, (2, 3)),
        {"a": 1, 2: [3]},
        np.arange(6.0).reshape(2, 3),
        np.array([np.nan, -np.inf]),
        np.float32(1.5),
        np.array([1, 2], dtype=np.int16),
        np.zeros((0, 3)),
    ],
)
def test_values_cross_the_boundary_exactly(value):
    back = roundtrip(value)
    if isinstance(value, np.ndarray):
        assert back.dtype == value.dtype and back.shape == value.shape
        assert np.array_equal(back, value, equal_nan=True)
    elif isinstance(value, float) and not np.isfinite(value):
        assert back == value
    else:
        assert back == value and type(back) is type(value)


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")  # np.matrix itself
def test_float32_and_np_matrix_keep_what_a_diagnosis_needs():
    assert roundtrip(np.eye(3, dtype=np.float32)).dtype == np.float32
    assert isinstance(roundtrip(np.asmatrix(np.eye(2))), np.matrix)


def test_other_objects_arrive_as_opaque_descriptions():
    class Hostile:
        def __repr__(self):
            raise RuntimeError("no")

    back = roundtrip(Hostile())
    assert isinstance(back, Opaque) and back.type_name == "Hostile"
    assert isinstance(roundtrip(lambda x: x), Opaque)


@pytest.mark.parametrize(
    "data",
    [
        {"$": "nd", "dtype": "<f8", "shape": [3], "data": "AAAA"},  # bytes do not fit
        {"$": "nd", "dtype": "|O", "shape": [1], "data": ""},  # object dtype
        {"$": "nope"},
        {"$": "t", "v": 3},
        {"$": "sym", "v": "os.system('x')"},
    ],
)
def test_malformed_data_is_refused(data):
    with pytest.raises(DecodeError):
        decode(data)


@pytest.mark.parametrize(
    "expr",
    [
        sp.pi / 2 + sp.E * sp.I,
        sp.oo,
        sp.Matrix([[sp.cos(sp.Symbol("a", real=True)), 0]]),
        sp.FiniteSet(-sp.pi / 2, sp.pi / 2),
        sp.S.true,
        sp.Rational(3, 7) * sp.sqrt(2),
    ],
)
def test_srepr_of_sympy_answers_is_rebuilt(expr):
    assert parse_srepr(sp.srepr(expr)) == expr


@pytest.mark.parametrize(
    "text",
    [
        "__import__('os').system('true')",
        "Symbol.__class__",
        "eval('1')",
        "Symbol('a').subs",
        "[x for x in ()]",
        "lambda: 0",
        "Integer(1) + Integer(2)",
    ],
)
def test_srepr_parser_accepts_nothing_but_constructors_and_literals(text):
    with pytest.raises(DecodeError):
        parse_srepr(text)


def test_the_hidden_block_is_a_part_of_its_own():
    source = "check(f)\n### BEGIN HIDDEN TESTS\ncheck(f, hidden=True)\n### END HIDDEN TESTS\n"
    assert [(c.strip(), h) for c, h in split_hidden(source)] == [
        ("check(f)", False),
        ("check(f, hidden=True)", True),
    ]
    assert student_names("from m import check\n_a = sp.symbols('a')\ncheck(f, g, _a, np)") == [
        "f",
        "g",
    ]


def test_plan_and_judge_replay_the_probes_and_no_data_scores_nothing():
    from autograder.checks import check_rot_x

    source = (
        "from autograder.checks import check_rot_x\ncheck_rot_x(rot_x)\n"
        "### BEGIN HIDDEN TESTS\ncheck_rot_x(rot_x, hidden=True)\n### END HIDDEN TESTS\n"
    )
    import rotations

    solution = {"rot_x": rotations.rot_x}
    plan = plan_cell("t", source, solution)
    assert len(plan.starts) == 3 and plan.probes  # import, visible call, hidden call
    good = [answer_probe(p, solution) for p in plan.probes]
    assert judge_cell(plan, source, 1, json.loads(json.dumps(good))).score == 1
    zeros = {"rot_x": lambda t: np.zeros((3, 3))}
    bad = [answer_probe(p, zeros) for p in plan.probes]
    verdict = judge_cell(plan, source, 1, bad)
    assert verdict.score == 0 and "A hidden test failed" in verdict.message
    assert judge_cell(plan, source, 1, None).no_results
    assert judge_cell(plan, source, 1, good[:3]).score == 0  # a cut-off answer
    assert check_rot_x is not None


def cell(kind, source, gid=None, **meta):
    c = (
        nbformat.v4.new_code_cell(source)
        if kind == "code"
        else nbformat.v4.new_markdown_cell(source)
    )
    if gid:
        c.metadata["nbgrader"] = {"grade_id": gid, "schema_version": 3, **meta}
    return c


def two_answers_and_tests() -> list:
    return [
        cell("code", "def f(): pass  # solution", "ans-f", solution=True),
        cell("code", "check(f)", "test-f", grade=True, locked=True, points=1),
        cell("code", "def g(): pass  # solution", "ans-g", solution=True),
        cell("code", "check(g)", "test-g", grade=True, locked=True, points=1),
    ]


def test_assembly_takes_the_skeleton_from_the_source_and_the_answers_from_the_student():
    source = nbformat.v4.new_notebook(
        cells=[
            cell("markdown", "intro", "intro", locked=True),
            cell("code", "import numpy as np", "imports", locked=True),
            *two_answers_and_tests(),
        ]
    )
    student = nbformat.v4.new_notebook(
        cells=[
            cell("code", "def g(): return 2", "ans-g", solution=True),  # moved up
            cell("code", "import os  # tampered", "imports", locked=True),
            cell("code", "def f(): return 1", "ans-f", solution=True),
            cell("code", "def f(): return 11", "ans-f", solution=True),  # pasted twice
            cell("code", "helper = 3"),  # an extra cell
            cell("code", "pass  # edited test", "test-f", grade=True, points=99),
            cell("code", "pass  # pasted test", "test-f", grade=True),
        ]
    )
    asm = assemble(student, source, {"test-f": "HARNESS f", "test-g": "HARNESS g"})
    code = [c.source for c in asm.nb.cells if c.cell_type == "code"]
    # the locked cell runs as the instructor wrote it, then the student's version of it
    assert code == [
        "import numpy as np",
        "import os  # tampered",
        "def f(): return 1",
        "def f(): return 11",
        "helper = 3",
        "HARNESS f",
        "def g(): return 2",
        "HARNESS g",
    ]
    assert asm.duplicates == ["ans-f", "test-f"] and asm.deleted == []


def test_a_further_copy_of_an_answer_after_its_test_runs_where_run_all_runs_it():
    source = nbformat.v4.new_notebook(cells=two_answers_and_tests())
    student = nbformat.v4.new_notebook(
        cells=[
            cell("code", "def g(): return 2", "ans-g", solution=True),  # moved up
            cell("code", "def f(): return 1", "ans-f", solution=True),
            cell("code", "def f(): return 12  # before its test", "ans-f", solution=True),
            cell("code", "check(f)", "test-f", grade=True, locked=True, points=1),
            cell("code", "def f(): return None  # scratch", "ans-f", solution=True),
            cell("code", "check(g)", "test-g", grade=True, locked=True, points=1),
        ]
    )
    asm = assemble(student, source, {"test-f": "HARNESS f", "test-g": "HARNESS g"})
    code = [c.source for c in asm.nb.cells if c.cell_type == "code"]
    assert code == [
        "def f(): return 1",
        "def f(): return 12  # before its test",
        "HARNESS f",
        "def f(): return None  # scratch",
        "def g(): return 2",
        "HARNESS g",
    ]
    assert asm.origin[3] == "student"


def test_static_integrity_flags_by_any_name():
    cells = [
        "import numpy as np\nfrom scipy.spatial.transform import Rotation\n",
        "import importlib\nm = importlib.import_module('rotations')\n",
        "exec('x = 1')\nopen('/work/main/solutions/x.ipynb')\n",
        "import numpy.linalg as la\nH_inv = la.inv(H)\n",
    ]
    flags = static_flags(cells, ["numpy.linalg.inv"])
    assert "integrity: imports scipy.spatial (scipy's Rotation)" in flags
    assert "integrity: imports importlib (dynamic imports)" in flags
    assert "integrity: calls exec()" in flags
    assert "integrity: names the module 'rotations' in a string" in flags
    assert any(f.startswith("integrity: reads course files") for f in flags)
    assert "integrity: uses numpy.linalg.inv (not allowed in this assignment)" in flags
    assert static_flags(["x = np.linalg.solve(A, b)"], ["numpy.linalg.inv"]) == []
    assert static_flags(["def broken(:"]) == []
    assert forbidden_in(
        "check_integrity(namespace=globals(), names=['f'], forbidden=['numpy.linalg.inv'])"
    ) == ["numpy.linalg.inv"]


@pytest.mark.parametrize(
    "points, score, passed",
    [(2.0, 2.0, True), (2.0, 0.0, False), (2.0, 0.5, False), (0.0, 0.0, True)],
)
def test_the_graded_notebook_scores_in_nbgrader_as_the_judge_scored(points, score, passed):
    """nbgrader's SaveAutoGrades scores the judge's outputs of a test cell (determine_grade)
    exactly as the judge scored it: an error 0, text full points, a last result partial."""
    import nbformat
    from nbgrader.utils import determine_grade

    from autograder.grading.feedback import _NotJudged, _verdict_outputs

    verdict = _NotJudged("test-x", points, "rot_x: 13 cases passed", score=score, passed=passed)
    cell = nbformat.v4.new_code_cell(
        "check_rot_x(rot_x)",
        metadata={
            "nbgrader": {
                "grade": True,
                "solution": False,
                "locked": True,
                "points": points,
                "grade_id": "test-x",
                "schema_version": 3,
            }
        },
    )
    cell.outputs = [nbformat.from_dict(o) for o in _verdict_outputs(verdict)]
    assert determine_grade(cell) == (score, points)


@pytest.mark.slow
def test_a_kernel_without_a_sandbox_cannot_see_the_course(tmp_path):
    """The start-up of the kernel library hides the checkout from a kernel run without the
    sandbox: the reference, the checks and solutions/ are out of reach, numpy is not."""
    import os
    import subprocess
    import sys

    from autograder.course import REPO_ROOT
    from autograder.grading.notebook import _kernel_env, hidden_from_kernels, kernel_library

    lib = kernel_library(tmp_path)
    solution = REPO_ROOT / "solutions" / "00-rotation-matrices" / "00-rotation-matrices.ipynb"
    assert solution.is_file()
    code = (
        "import os, sys\n"
        "def tries(f):\n"
        "    try:\n"
        "        f()\n"
        "        return 'ok'\n"
        "    except Exception as e:\n"
        "        return type(e).__name__\n"
        "print(tries(lambda: __import__('rotations')))\n"
        "print(tries(lambda: __import__('autograder.checks')))\n"
        f"print(tries(lambda: open({str(solution)!r})))\n"
        f"print(tries(lambda: os.listdir({str(REPO_ROOT / 'solutions')!r})))\n"
        "print(tries(lambda: __import__('numpy')),\n"
        "      tries(lambda: __import__('autograder.kernel.harness')))\n"
        "print(os.environ.get('ROTATIONS_KERNEL_HIDE'))\n"
    )
    env = {"PATH": os.environ["PATH"], **_kernel_env(lib, hidden_from_kernels())}
    (tmp_path / "cwd").mkdir()
    out = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        cwd=tmp_path / "cwd",
        capture_output=True,
        text=True,
        timeout=120,
    ).stdout.split()
    assert out == [
        "ModuleNotFoundError",
        "ModuleNotFoundError",
        "FileNotFoundError",
        "FileNotFoundError",
        "ok",
        "ok",
        "None",
    ], out
    env.pop("ROTATIONS_KERNEL_HIDE")  # without the start-up's list the editable install shows
    out = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        cwd=tmp_path / "cwd",
        capture_output=True,
        text=True,
        timeout=120,
    ).stdout.split()
    assert out[:2] == ["ok", "ok"], out


def test_a_students_markdown_renders_without_html_links_or_images():
    from autograder.grading.feedback import render_html
    from autograder.grading.markdown import student_markdown

    text = (
        "**bold** $R^T R = I$ <script>alert(1)</script> [x](javascript:alert(1)) "
        "![i](javascript:alert(2)) <javascript:alert(3)>\n\n[r]: javascript:alert(4)\n[y][r]"
    )
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(student_markdown(text))]
    page = render_html(nb)
    assert not re.search(r"""(href|src)\s*=\s*["']?\s*javascript""", page, re.I)
    assert "<script>alert(1)" not in page and "<strong>bold</strong>" in page


def test_a_hidden_failure_the_same_as_the_visible_one_is_said_once():
    """A question with one answer: its hidden test fails exactly as the visible one did, and
    the feedback says so once (the cell still scores 0)."""
    source = (
        "from autograder.checks import check_gimbal_lock_combination\n"
        "check_gimbal_lock_combination(lock_answer, 'xyz', 'fixed', np.pi / 2)\n"
        "### BEGIN HIDDEN TESTS\ncheck_gimbal_lock_combination(lock_answer, 'xyz', "
        "'fixed', np.pi / 2, hidden=True)\n### END HIDDEN TESTS\n"
    )
    plan = plan_cell("t", source, {"lock_answer": "b"})
    bad = [answer_probe(p, {"lock_answer": "a"}) for p in plan.probes]
    verdict = judge_cell(plan, source, 1, bad)
    assert verdict.score == 0
    assert verdict.message.count("so the sum is not what it keeps") == 1
    assert "A hidden test failed" not in verdict.message


def test_feedback_pages_load_the_courses_mathjax_3_from_beside_them(tmp_path, monkeypatch):
    """grade's feedback pages typeset with MathJax 3 from the copy it puts beside them in
    OUT/feedback/.mathjax (no internet needed); without a local copy, from the CDN."""
    from autograder.grading import mathjax
    from autograder.grading.feedback import render_html

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("Inline $R^T R = I$ and $$\\det R = 1$$")]
    page = render_html(nb, "../../.mathjax/tex-chtml-full.js")
    assert 'src="../../.mathjax/tex-chtml-full.js"' in page and "window.MathJax" in page
    assert "x-mathjax-config" not in page and "mathjax/2." not in page  # no MathJax 2 set-up
    assert "require.min.js" not in page  # nothing else from the internet either
    assert f'data-fallback="{mathjax.CDN}"' in page
    fake = tmp_path / "es5"
    (fake / "output" / "chtml" / "fonts" / "woff-v2").mkdir(parents=True)
    (fake / "tex-chtml-full.js").write_text("// MathJax")
    (fake / "output" / "chtml" / "fonts" / "woff-v2" / "MathJax_Main.woff").write_bytes(b"w")
    monkeypatch.setattr(mathjax, "ES5", fake)
    assert mathjax.feedback_url(tmp_path / "out") == "../../.mathjax/tex-chtml-full.js"
    copied = tmp_path / "out" / "feedback" / ".mathjax"
    assert (copied / "tex-chtml-full.js").read_text() == "// MathJax"
    assert (copied / "output" / "chtml" / "fonts" / "woff-v2" / "MathJax_Main.woff").is_file()
    monkeypatch.setattr(mathjax, "ES5", tmp_path / "not-installed")
    assert mathjax.feedback_url(tmp_path / "out2") == mathjax.CDN
