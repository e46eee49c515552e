"""A student's markdown in a feedback page: math typesets as written, nothing of theirs runs."""

import re

import nbformat
import pytest

from autograder.grading.feedback import render_html
from autograder.grading.markdown import student_markdown

MATRIX = r"$\begin{bmatrix} a & b \\ c & d \end{bmatrix}$"
HOSTILE = (
    "[x](javascript:alert(1)) <script>alert(2)</script> ![i](javascript:alert(3)) "
    "<javascript:alert(4)> $[y](javascript:alert(5))$ $$a < b <script>alert(6)</script>$$"
    "\n\n[r]: javascript:alert(7)\n[z][r] [r]\n\n```\n<script>alert(8)</script>\n```\n"
)


def page_of(*texts: str) -> str:
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(student_markdown(t)) for t in texts]
    return render_html(nb)


def test_math_reaches_mathjax_as_written():
    """MathJax reads the text of the page: ``&`` must arrive as ``&`` (``&amp;`` in the HTML,
    once), not as ``&amp;amp;`` ("Misplaced &") or as a character reference shown literally."""
    page = page_of(f"The matrix {MATRIX} and $$R^T R = I,\\ x_{{[0]}} < 1$$ and `v[0] & 1`.")
    assert r"$\begin{bmatrix} a &amp; b \\ c &amp; d \end{bmatrix}$" in page
    assert r"$$R^T R = I,\ x_{[0]} \lt  1$$" in page
    assert "<code>v[0] &amp; 1</code>" in page
    assert "&amp;#9" not in page and "&amp;amp;" not in page


@pytest.mark.parametrize("text", [HOSTILE, f"{MATRIX} {HOSTILE}", "$" + HOSTILE, "`" + HOSTILE])
def test_nothing_of_the_students_becomes_html_a_link_or_an_image(text):
    page = page_of(text)
    assert not re.search(r"""(href|src)\s*=\s*["']?\s*javascript""", page, re.I)
    assert not re.search(r"<script>\s*alert", page)
    body = page[page.index("<body") :]
    assert not re.search(r"<(a|img|iframe)\b", body.split("jp-MarkdownOutput", 1)[-1])


def test_formatting_is_kept():
    page = page_of("**bold**, *em* and a list:\n\n- one\n- two")
    assert "<strong>bold</strong>" in page and "<em>em</em>" in page and "<li>two</li>" in page
