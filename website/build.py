"""Build the course's website: ``make site`` (``python website/build.py``) writes ``site/``.

1. **Stage** a Sphinx source folder (``build/site/src``): the pages of ``website/``, the
   lectures of ``course/`` executed, the released notebooks of ``exercises/``, each where the
   repository keeps it, so the notebooks' relative links (``../exercises/...``) hold.
2. **Execute** each lecture once, cached by its content: the key is the SHA-256 of the notebook
   and of the Python sources it runs (``rotations/``, ``autograder/``); a second build with
   nothing changed executes nothing and rewrites no staged file, so Sphinx rebuilds nothing.
3. **Prepare** the executed lectures for a page without a kernel: a widget (slider) view is
   replaced by a note saying how to run it live (its first image stays), every figure gets alt
   text built from what it shows (titles, legend, axes), and the notes' Errata, Note and
   Check-yourself boxes become admonitions.
4. **MathJax** comes from the site: the course's copy of MathJax 3 (from the npm registry, see
   ``autograder/grading/mathjax.py``, the one the feedback pages load), in ``_static/mathjax``.
5. ``sphinx-build -W`` (every warning is an error) writes ``site/``.
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

# jsonschema (imported by nbformat) builds parsers for IRI formats from rfc3987_syntax at import
# time, seconds of a build that does nothing else; no notebook schema uses those formats.
sys.modules.setdefault("rfc3987_syntax", None)

REPO = Path(__file__).resolve().parents[1]
WEBSITE = REPO / "website"
BUILD = REPO / "build" / "site"
STAGE = BUILD / "src"
CACHE = BUILD / "executed"
#: Python packages whose change can change a lecture's outputs.
CODE_TREES = ("rotations", "autograder", "lectures")
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
LIVE_NOTE = (
    "*In JupyterLab (`make lab`) this figure has sliders; this page shows it at "
    "their first setting.*"
)
CHECK_NOTE = (
    "Run these cells in JupyterLab (`make lab`): the cell after each answer says "
    "at once whether it is right and, if not, what went wrong."
)

#: Run in the kernel before the lecture (the cell is removed afterwards): every matplotlib
#: figure shown as PNG carries, in its output metadata, a description of what it shows. The
#: lecture chooses its figure format itself (lectures.figures.notebook_figures), so the PNG
#: printer is wrapped after each cell, before the inline backend shows that cell's figures.
ALT_TEXT_HOOK = r"""
def _site_alt_text():
    import re
    from IPython import get_ipython
    from matplotlib.figure import Figure

    greek = {"alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "theta": "θ", "phi": "φ",
             "psi": "ψ", "omega": "ω", "pi": "π", "circ": "°", "times": "×", "cdot": "·"}

    def plain(text):
        text = re.sub(r"\$([^$]*)\$", r"\1", text)
        text = re.sub(r"\^?\\(" + "|".join(greek) + r")(?![a-z])", lambda m: greek[m.group(1)],
                      text)
        text = re.sub(r"\\(mathrm|mathbf|hat|operatorname|text)\{([^}]*)\}", r"\2", text)
        text = text.replace("\\", "").replace("{", "").replace("}", "").replace("^", "")
        return " ".join(text.split())

    def describe(fig):
        axes = [a for a in fig.axes if a.get_visible()]
        kind = "3D figure" if any(getattr(a, "name", "") == "3d" for a in axes) else "figure"
        parts = []
        if fig._suptitle is not None and fig._suptitle.get_text():
            parts.append(plain(fig._suptitle.get_text()))
        titles = [plain(a.get_title()) for a in axes if a.get_title()]
        if titles:
            parts.append("; ".join(titles))
        labels = []
        for a in axes:
            legend = a.get_legend()
            for t in legend.get_texts() if legend is not None else []:
                if plain(t.get_text()) not in labels:
                    labels.append(plain(t.get_text()))
        if labels:
            parts.append("legend: " + ", ".join(labels))
        if not titles:
            for a in axes[:1]:
                names = [plain(x) for x in (a.get_xlabel(), a.get_ylabel()) if x]
                if names:
                    parts.append("axes " + " and ".join(names))
        count = f", {len(axes)} panels" if len(axes) > 1 else ""
        return f"{kind}{count}" + (": " + ". ".join(parts) if parts else "")

    png = get_ipython().display_formatter.formatters["image/png"]

    def wrap():
        try:
            printer = png.lookup_by_type(Figure)
        except KeyError:
            return
        if getattr(printer, "site_alt", False):
            return

        def with_alt(fig, *args, **kwargs):
            out = printer(fig, *args, **kwargs)
            data, meta = out if isinstance(out, tuple) else (out, {})
            return data, {**(meta or {}), "alt": describe(fig)}

        with_alt.site_alt = True
        png.for_type(Figure, with_alt)

    get_ipython().events.register("post_execute", wrap)
_site_alt_text()
del _site_alt_text
"""


def sha256_of(paths) -> str:
    digest = hashlib.sha256()
    for path in sorted(paths):
        digest.update(str(path.relative_to(REPO)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def code_digest() -> str:
    """What runs when a lecture runs, besides the notebook: the packages, the hook."""
    files = [
        p for tree in CODE_TREES if (REPO / tree).is_dir() for p in (REPO / tree).rglob("*.py")
    ]
    return hashlib.sha256((sha256_of(files) + ALT_TEXT_HOOK).encode()).hexdigest()


#: Every file staged by this build (the others in STAGE are left from earlier builds).
STAGED: set[Path] = set()


def write_if_changed(dest: Path, data: bytes) -> bool:
    """Write ``dest`` only when its content changes (Sphinx rebuilds by modification time)."""
    STAGED.add(dest)
    if dest.exists() and dest.read_bytes() == data:
        return False
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_bytes(data)
    return True


def execute(path: Path):
    """The lecture at ``path`` executed top to bottom with static figures (nbclient), its
    kernel reached over Unix sockets in a private folder."""
    import tempfile

    import nbformat
    from jupyter_client import KernelManager
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    hook = nbformat.v4.new_code_cell(ALT_TEXT_HOOK)
    nb.cells.insert(0, hook)
    env = dict(
        os.environ,
        ROTATIONS_FIGURES="static",
        MPLBACKEND="module://matplotlib_inline.backend_inline",
        PYDEVD_DISABLE_FILE_VALIDATION="1",
    )
    saved = dict(os.environ)
    os.environ.update(env)
    try:
        with tempfile.TemporaryDirectory(prefix="site-kernel-") as sockets:
            km = KernelManager(kernel_name="python3", transport="ipc", ip=f"{sockets}/k")
            NotebookClient(
                nb,
                km=km,
                timeout=600,
                extra_arguments=["--IPKernelApp.log_level=ERROR"],
                resources={"metadata": {"path": str(path.parent)}},
            ).execute()
    finally:
        os.environ.clear()
        os.environ.update(saved)
    nb.cells.pop(0)
    for index, cell in enumerate(nb.cells):
        for out in cell.get("outputs", []):
            if out.get("output_type") == "error":
                raise SystemExit(
                    f"site: {path.name}, cell {index} ({cell.get('id', '?')}) "
                    f"shows an error: {out.get('ename')}: {out.get('evalue')}"
                )
    return nb


def _alt_from_outputs(cell) -> str:
    texts = [
        o.get("metadata", {}).get("image/png", {}).get("alt", "")
        for o in cell.get("outputs", [])
        if "image/png" in o.get("data", {})
    ]
    texts = [t for t in texts if t]
    if not texts:
        return ""
    return (
        texts[0]
        if len(set(texts)) == 1
        else " | ".join(f"figure {i + 1}: {t}" for i, t in enumerate(texts))
    )


def prepare_lecture(nb):
    """Make an executed lecture fit a page without a kernel (see the module docstring)."""
    import nbformat

    nb = copy.deepcopy(nb)
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            cell.source = boxes(cell.source)
            continue
        if cell.cell_type != "code":
            continue
        had_widget = any(WIDGET_VIEW in o.get("data", {}) for o in cell.outputs)
        cell.outputs = [o for o in cell.outputs if WIDGET_VIEW not in o.get("data", {})]
        if had_widget:
            cell.outputs.append(
                nbformat.v4.new_output("display_data", data={"text/markdown": LIVE_NOTE})
            )
        alt = _alt_from_outputs(cell)
        if alt:
            cell.metadata.setdefault("mystnb", {}).setdefault("image", {})["alt"] = alt
    return nb


_BOX = re.compile(r"^> \*\*(Errata|Note)([^*]*)\*\*[ \t]*(.*)$")


def boxes(source: str) -> str:
    """The notes' boxes as MyST admonitions: a quote block opening with **Errata ...** or
    **Note ...**, and the text under a "Check yourself" heading."""
    lines = source.split("\n")
    out, i = [], 0
    while i < len(lines):
        m = _BOX.match(lines[i])
        if not m:
            out.append(lines[i])
            if re.match(r"^#{2,3} +Check yourself", lines[i]):
                out += ["", ":::{admonition} Check yourself", ":class: tip", CHECK_NOTE, ":::"]
            i += 1
            continue
        kind, rest, first = m.group(1), m.group(2).strip(), m.group(3)
        body = [first] if first else []
        i += 1
        while i < len(lines) and lines[i].startswith(">"):
            body.append(lines[i][1:].removeprefix(" "))
            i += 1
        title = f"{kind} {rest}".strip()
        css = "warning" if kind == "Errata" else "note"
        out += [f"::::{{admonition}} {title}", f":class: {css}", *body, "::::"]
    return "\n".join(out)


def stage_lectures(force: bool = False) -> list[str]:
    """Each lecture executed (or from the cache) into STAGE/course/; returns their names."""
    import nbformat

    code = code_digest()
    names = []
    CACHE.mkdir(parents=True, exist_ok=True)
    for path in sorted((REPO / "course").glob("[0-9][0-9]-*.ipynb")):
        key = hashlib.sha256((sha256_of([path]) + code).encode()).hexdigest()[:20]
        cached = CACHE / f"{path.stem}-{key}.ipynb"
        if force or not cached.exists():
            start = time.perf_counter()
            print(f"site: executing {path.name}", flush=True)
            executed = execute(path)
            for old in CACHE.glob(f"{path.stem}-*.ipynb"):
                old.unlink()
            nbformat.write(executed, cached)
            print(f"site: {path.name} executed in {time.perf_counter() - start:.1f} s", flush=True)
        nb = prepare_lecture(nbformat.read(cached, as_version=4))
        write_if_changed(STAGE / "course" / path.name, nbformat.writes(nb).encode())
        names.append(path.stem)
    for page in sorted((REPO / "course").glob("*.md")):
        write_if_changed(STAGE / "course" / page.name, page.read_bytes())
    return names


#: Pages for instructors kept beside the code they describe (the README links them).
INSTRUCTOR_PAGES = ("classroom/DEPLOY.md",)


def exercise_header(name: str) -> str:
    return "\n".join(
        [
            ":::{admonition} Work on this exercise",
            ":class: tip",
            f"{{download}}`Download {name}.ipynb <../../notebooks/{name}/{name}.ipynb>` and open "
            "it in JupyterLab "
            "(`make lab` in a clone of the course). Its test cells check each answer at once; "
            "to check the whole notebook, run in the clone:",
            "",
            "```bash",
            f".venv/bin/python -m autograder check exercises/{name}/{name}.ipynb",
            "```",
            "",
            "The visible tests check your answers on a few public cases; graded work also runs "
            "hidden tests, so a full score here is a good sign, not a guarantee.",
            ":::",
        ]
    )


def stage_exercises() -> list[str]:
    """Each released notebook, with a header cell (download link, self-check command)."""
    import nbformat

    names = []
    for path in sorted((REPO / "exercises").glob("*/*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        title = next(
            (
                c.source.splitlines()[0].lstrip("# ").strip()
                for c in nb.cells
                if c.cell_type == "markdown" and c.source.startswith("#")
            ),
            path.stem,
        )
        header = nbformat.v4.new_markdown_cell(f"# {title}\n\n{exercise_header(path.stem)}")
        header.id = "site-exercise-header"  # fixed, so that a rebuild writes the same file
        first = nb.cells[0] if nb.cells else None
        if first is not None and first.cell_type == "markdown" and first.source.startswith("# "):
            first.source = first.source.split("\n", 1)[1] if "\n" in first.source else ""
        nb.cells.insert(0, header)
        write_if_changed(
            STAGE / "exercises" / path.parent.name / path.name, nbformat.writes(nb).encode()
        )
        # the file a learner downloads: the released notebook itself (not a page source)
        write_if_changed(STAGE / "notebooks" / path.parent.name / path.name, path.read_bytes())
        names.append(f"{path.parent.name}/{path.stem}")
    return names


def copy_mathjax(dest: Path) -> None:
    """The course's MathJax (autograder.grading.mathjax, installed from npm on first use),
    the parts a page loads, into ``dest``."""
    from autograder.grading import mathjax

    try:
        mathjax.install()
    except RuntimeError as exc:
        raise SystemExit(f"site: {exc}") from None
    mathjax.copy_into(dest)
    STAGED.update(dest / rel for rel in mathjax.files())


def stage_static() -> None:
    for item in WEBSITE.iterdir():
        if item.name in ("build.py", "index.md", "__pycache__") or item.name.startswith("."):
            continue
        if item.is_dir():
            for f in item.rglob("*"):
                if f.is_file():
                    write_if_changed(STAGE / f.relative_to(WEBSITE), f.read_bytes())
        else:
            write_if_changed(STAGE / item.name, item.read_bytes())
    copy_mathjax(STAGE / "_static" / "mathjax")


def write_index_toc(lectures: list[str], exercises: list[str]) -> None:
    """The toctrees of the home page, listing what was staged."""
    pages = ["course/notation"] if (STAGE / "course" / "notation.md").exists() else []
    toc = [
        "",
        "```{toctree}",
        ":caption: Lectures",
        ":maxdepth: 1",
        "",
        *[f"course/{n}" for n in lectures],
        *pages,
        "```",
        "",
        "```{toctree}",
        ":caption: Exercises",
        ":maxdepth: 1",
        "",
        *[f"exercises/{n}" for n in exercises],
        "```",
        "",
        "```{toctree}",
        ":caption: For instructors",
        ":maxdepth: 1",
        "",
        "instructors",
        *[page.removesuffix(".md") for page in INSTRUCTOR_PAGES if (REPO / page).exists()],
        "```",
        "",
    ]
    index = (WEBSITE / "index.md").read_text(encoding="utf-8")
    write_if_changed(STAGE / "index.md", (index + "\n".join(toc)).encode())


def stage_digest() -> str:
    """What Sphinx would read: every staged file (the MathJax copy aside) and its name."""
    return sha256_of(p for p in STAGED if "mathjax" not in p.relative_to(STAGE).parts)


def build(out: Path, force: bool = False) -> int:
    """Stage, run Sphinx unless nothing staged changed, and copy the pages to ``out``.

    Sphinx writes into build/site/html (myst-nb puts its image files beside its output folder,
    so that folder's parent must be a build folder, not the repository)."""
    STAGE.mkdir(parents=True, exist_ok=True)
    stage_static()
    lectures = stage_lectures(force)
    exercises = stage_exercises()
    for page in INSTRUCTOR_PAGES:
        if (REPO / page).exists():
            write_if_changed(STAGE / page, (REPO / page).read_bytes())
    write_index_toc(lectures, exercises)
    for old in [p for p in STAGE.rglob("*") if p.is_file() and p not in STAGED]:
        old.unlink()  # a page or file whose source is gone
    for folder in sorted((p for p in STAGE.rglob("*") if p.is_dir()), reverse=True):
        if not any(folder.iterdir()):
            folder.rmdir()
    html = BUILD / "html"
    stamp = BUILD / "html.built-from"
    digest = stage_digest()
    if force or not stamp.exists() or stamp.read_text() != digest:
        stamp.unlink(missing_ok=True)
        cmd = [
            sys.executable,
            "-m",
            "sphinx",
            "-b",
            "html",
            "-W",
            "--keep-going",
            "-q",
            "-d",
            str(BUILD / "doctrees"),
            str(STAGE),
            str(html),
        ]
        code = subprocess.call(cmd, cwd=REPO)
        if code != 0:
            return code
        stamp.write_text(digest)
    else:
        print("site: up to date (nothing staged changed)", flush=True)
    copied = out / ".built-from"
    if copied.exists() and copied.read_text() == digest:
        return 0
    shutil.rmtree(out, ignore_errors=True)
    shutil.copytree(html, out, ignore=shutil.ignore_patterns(".buildinfo"))
    copied.write_text(digest)
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=REPO / "site")
    parser.add_argument("--force", action="store_true", help="execute every lecture again")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    code = build(args.out.resolve(), args.force)
    print(
        f"site: {'built' if code == 0 else 'FAILED'} in {time.perf_counter() - start:.1f} s"
        f" -> {args.out}",
        flush=True,
    )
    return code


if __name__ == "__main__":
    sys.exit(main())
