"""MathJax 3 for the pages the course writes (feedback pages, the website): one local copy.

The copy is MathJax from the npm registry, installed once into ``build/mathjax`` of the
checkout (:func:`install`: ``make site`` and the website's build run it; ``npm`` is needed).
A page loads it from a folder beside it (:func:`copy_into`), so formulas typeset with no
internet. Where there is no local copy (no npm on the machine) a page loads the same version
from its CDN, and a page whose local copy is out of reach (a feedback page a student fetched
alone) falls back to the CDN too.

nbconvert's lab template writes a MathJax 2 set-up; the feedback pages of ``grade`` use
``templates/feedback.html.j2``, the lab page with MathJax 3's (``$...$`` inline, ``$$...$$``
and environments displayed). nbgrader's own pages (formgrader, ``generate_feedback``) keep
their templates, which load MathJax 2 from a CDN.
"""

from __future__ import annotations

import shutil
import subprocess
from functools import lru_cache
from pathlib import Path

from ..course import REPO_ROOT

VERSION = "3.2.2"
#: npm's prefix, and the package's browser build in it.
PREFIX = REPO_ROOT / "build" / "mathjax"
ES5 = PREFIX / "node_modules" / "mathjax" / "es5"
#: What a page needs: the TeX-to-HTML component with every TeX extension, and its fonts.
FILES = ("tex-chtml-full.js", "output/chtml/fonts/woff-v2")
SCRIPT = FILES[0]
CDN = f"https://cdn.jsdelivr.net/npm/mathjax@{VERSION}/es5/{SCRIPT}"
#: The feedback page's template (nbconvert's lab page with MathJax 3).
FEEDBACK_TEMPLATE = Path(__file__).with_name("templates") / "feedback.html.j2"
#: The folder of a feedback tree (OUT/feedback) that holds its copy.
FOLDER = ".mathjax"
NEEDS_NPM = "MathJax is installed with npm (Debian: sudo apt-get install npm)"


def installed() -> bool:
    return (ES5 / SCRIPT).is_file()


def install() -> None:
    """MathJax from the npm registry into :data:`PREFIX`, once (it has no dependencies)."""
    if installed():
        return
    npm = shutil.which("npm")
    if npm is None:
        raise RuntimeError(NEEDS_NPM)
    PREFIX.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [
            npm,
            "install",
            "--prefix",
            str(PREFIX),
            "--no-audit",
            "--no-fund",
            "--no-save",
            f"mathjax@{VERSION}",
        ],
        check=True,
    )


def files() -> list[Path]:
    """The files of the local copy a page needs, relative to :data:`ES5`."""
    out = []
    for name in FILES:
        source = ES5 / name
        out += (
            [p.relative_to(ES5) for p in sorted(source.rglob("*")) if p.is_file()]
            if source.is_dir()
            else [Path(name)]
        )
    return out


def copy_into(dest: Path) -> bool:
    """Copy what a page needs into ``dest`` (files already there are kept); False when there
    is no local copy to copy."""
    if not installed():
        return False
    for rel in files():
        target = dest / rel
        if not target.exists() or target.stat().st_size != (ES5 / rel).stat().st_size:
            target.parent.mkdir(parents=True, exist_ok=True)
            try:
                shutil.copyfile(ES5 / rel, target)
            except OSError as exc:  # name the file written (sendfile's error names the source)
                raise OSError(exc.errno, exc.strerror, str(target)) from exc
    return True


def feedback_url(out: Path) -> str:
    """The MathJax URL of a feedback page at ``out/feedback/<student>/<assignment>/``: the
    copy in ``out/feedback/.mathjax`` (made here), else the CDN."""
    if copy_into(Path(out) / "feedback" / FOLDER):
        return f"../../{FOLDER}/{SCRIPT}"
    return CDN


@lru_cache(maxsize=4)
def feedback_exporter(mathjax_url: str | None = None):
    """The nbconvert exporter of feedback pages that load MathJax from ``mathjax_url`` (else
    from the CDN), made once per process: a new exporter compiles its templates anew."""
    from nbconvert import HTMLExporter

    return HTMLExporter(
        template_name="lab", template_file=str(FEEDBACK_TEMPLATE), mathjax_url=mathjax_url or CDN
    )
