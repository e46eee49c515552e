"""A student's markdown made safe to render in feedback and in formgrader, math kept.

A student's markdown cell is shown to the learner (feedback pages) and to an instructor
(formgrader's manual grading), both rendered by nbconvert's markdown (mistune, raw HTML passed
through, every link protocol allowed) and typeset by MathJax. So nothing of the student's may
become HTML, a link or an image there, while their formulas and code still read as written.

The text is cut into three kinds of pieces:

- **math** (``$...$``, ``$$...$$``, ``\\(...\\)``, ``\\[...\\]``, ``\\begin{env}...\\end{env}``,
  found as nbconvert finds them): kept as written, so ``&`` and ``\\\\`` reach MathJax, except
  ``<`` and ``>``, written ``\\lt`` and ``\\gt`` (the same symbols in TeX), and a ``]`` before
  ``(``, ``[`` or ``:``, followed by an empty TeX group ``{}``: a piece that the renderer does
  not take for math then still holds no tag and no link;
- **code** (fenced blocks and backtick spans): written as our own ``<pre><code>`` or ``<code>``
  element with the code escaped, so brackets and ``<`` show as typed;
- **text**: ``& < > [ ]`` turned into character references (no HTML, link, image, autolink or
  link definition of the student's), everything else left to markdown (emphasis, lists,
  headings).
"""

from __future__ import annotations

import html
import re

__all__ = ["plain_markdown", "student_markdown"]

#: Characters of a student's text turned into references: no HTML of theirs, no link or image
#: (``[x](javascript:...)``, ``[x]: url``) and no autolink (``<javascript:...>``).
_TEXT = {"&": "&amp;", "<": "&lt;", ">": "&gt;", "[": "&#91;", "]": "&#93;"}
#: Every character markdown gives a meaning to, for text that must show as it is (flags).
_PLAIN_TEXT = dict(_TEXT, **{c: f"&#{ord(c)};" for c in "\\`*_|~$"})

_PIECES = re.compile(
    r"(?P<fence>^[ ]{0,3}(?P<mark>`{3,}|~{3,})[^\n]*\n(?P<body>.*?)(?:^[ ]{0,3}(?P=mark)[`~]*"
    r"[ \t]*$|\Z))"
    r"|(?P<span>(?P<ticks>`+)(?P<code>(?:(?!\n[ \t]*\n).)+?)(?<!`)(?P=ticks)(?!`))"
    r"|(?P<math>(?<!\\)\$\$.*?(?<!\\)\$\$"
    r"|\\begin\{(?P<env>[a-z]*\*?)\}.*?\\end\{(?P=env)\}"
    r"|\\\\\[.*?\\\\\]|\\\\\(.*?\\\\\)|\\\[.*?\\\]|\\\(.*?\\\)"
    r"|(?<![$\\])\$.+?(?<![$\\])\$)",
    re.DOTALL | re.MULTILINE,
)


def _text(text: str) -> str:
    return "".join(_TEXT.get(ch, ch) for ch in text)


def _code(code: str) -> str:
    return html.escape(code, quote=False).replace("[", "&#91;").replace("]", "&#93;")


def _math(tex: str) -> str:
    tex = tex.replace("<", r"\lt ").replace(">", r"\gt ")
    return re.sub(r"\](?=[(\[:])", "]{}", tex)


def student_markdown(text: str) -> str:
    """A student's markdown as it may render for a learner or an instructor: formatting, math
    and code kept, no HTML, link or image of theirs."""
    out, pos = [], 0
    for m in _PIECES.finditer(text):
        out.append(_text(text[pos : m.start()]))
        if m.group("fence") is not None:
            out.append(f"<pre><code>{_code(m.group('body'))}</code></pre>\n")
        elif m.group("span") is not None:
            out.append(f"<code>{_code(m.group('code').strip())}</code>")
        else:
            out.append(_math(m.group("math")))
        pos = m.end()
    out.append(_text(text[pos:]))
    return "".join(out)


def plain_markdown(text: str) -> str:
    """``text`` shown literally in a markdown cell (one line)."""
    return "".join(_PLAIN_TEXT.get(ch, ch) for ch in " ".join(str(text).split()))
