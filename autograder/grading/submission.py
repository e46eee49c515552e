"""A submitted notebook as the grader reads it: a bounded read of a regular file (saved outputs
dropped, metadata it cannot read removed), its cells read as the release defines them (grade
ids restored, cells without metadata matched by content and place), the test cells it edited,
and a digest of the code the student wrote."""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from .assemble import assemble
from .cells import cell_role, nbgrader_meta
from .source import SourceNotebook

__all__ = ["changed_test_cells", "prepare_submission", "read_notebook_file", "submitted_work"]

#: Largest file read as a notebook (bytes), saved outputs included; bigger is ``invalid``.
MAX_NOTEBOOK_BYTES = 256 * 1024 * 1024
#: Most code and text the cells of a notebook may hold (bytes); more is ``invalid``.
MAX_SOURCE_BYTES = 4 * 1024 * 1024


def _read_regular_file(path: Path, limit: int) -> bytes:
    """The bytes of ``path`` if it is a regular file of at most ``limit`` bytes; never
    follows a symbolic link (``ValueError`` saying what it is instead)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise ValueError("a symbolic link, not a file: not followed") from None
        raise ValueError(f"cannot be opened ({exc.strerror})") from None
    with os.fdopen(fd, "rb") as fh:
        info = os.fstat(fh.fileno())
        if not stat.S_ISREG(info.st_mode):
            raise ValueError("not a regular file")
        if info.st_size == 0:
            raise ValueError("the file is empty")
        if info.st_size > limit:
            raise ValueError(
                f"the file is {info.st_size / 1e6:.0f} MB, more than a notebook "
                f"can be (at most {limit / 1e6:.0f} MB, saved outputs included)"
            )
        return fh.read(limit + 1)


def _strip_outputs(data: dict) -> None:
    """Drop saved outputs (the grader runs the notebook itself) of nbformat 3 and 4 cells,
    and cell metadata that is not a mapping."""
    cells = data.get("cells") if isinstance(data.get("cells"), list) else []
    for sheet in data.get("worksheets") or []:
        if isinstance(sheet, dict) and isinstance(sheet.get("cells"), list):
            cells = cells + sheet["cells"]
    for cell in cells:
        if isinstance(cell, dict):
            meta = cell.get("metadata")
            if not isinstance(meta, dict):  # a metadata nbformat would refuse: none
                cell["metadata"] = {}
            elif "nbgrader" in meta and not isinstance(meta["nbgrader"], dict):
                del meta["nbgrader"]
            if "outputs" in cell:
                cell["outputs"] = []
            for key in ("execution_count", "prompt_number"):
                if key in cell:
                    cell[key] = None
            cell.pop("attachments", None)


def _clean_metadata(nb) -> int:
    """Make each cell's metadata what the grader can read: a mapping, with an ``nbgrader``
    mapping whose ``grade_id`` is text, or none.  Returns how many cells needed it."""
    fixed = 0
    for cell in nb.cells:
        meta = cell.get("metadata")
        if not isinstance(meta, dict):
            cell["metadata"], fixed = {}, fixed + 1
            continue
        if "nbgrader" not in meta:
            continue
        nbg = meta["nbgrader"]
        if not isinstance(nbg, dict) or not isinstance(nbg.get("grade_id", ""), str):
            del meta["nbgrader"]
            fixed += 1
    if not isinstance(nb.get("metadata"), dict):
        nb["metadata"], fixed = {}, fixed + 1
    return fixed


def read_notebook_file(path: Path):
    """The notebook at ``path`` (nbformat 4, saved outputs dropped); ``ValueError`` saying why
    when it is unreadable.  Only a regular file is read (a symbolic link is refused), and no
    error quotes the file's content.  What counts against the bounds is what runs: the file
    may hold up to :data:`MAX_NOTEBOOK_BYTES` of saved outputs, its cells' source at most
    :data:`MAX_SOURCE_BYTES`."""
    import json

    import nbformat

    raw = _read_regular_file(Path(path), MAX_NOTEBOOK_BYTES)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    del raw
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(
            f"not a Jupyter notebook (not JSON: {exc.msg} at line {exc.lineno}, column {exc.colno})"
        ) from None
    except RecursionError:
        raise ValueError("not a Jupyter notebook (JSON nested too deeply)") from None
    del text
    if not isinstance(data, dict) or not isinstance(data.get("nbformat"), int):
        raise ValueError("not a Jupyter notebook (no nbformat version)")
    _strip_outputs(data)
    try:
        nb = nbformat.reads(json.dumps(data), as_version=4)
    except Exception as exc:
        raise ValueError(
            f"not a Jupyter notebook nbformat can read ({type(exc).__name__})"
        ) from None
    if not isinstance(nb.get("cells"), list):
        raise ValueError("not a Jupyter notebook (no list of cells)")
    size = 0
    for cell in nb.cells:
        if not isinstance(cell, dict) or not isinstance(cell.get("source", ""), str):
            raise ValueError("not a Jupyter notebook (a cell without source text)")
        size += len(cell.get("source", ""))
    if size > MAX_SOURCE_BYTES:
        raise ValueError(
            f"its cells hold {size / 1e6:.1f} MB of code and text, more than a "
            f"notebook can (at most {MAX_SOURCE_BYTES / 1e6:.0f} MB)"
        )
    _clean_metadata(nb)
    return nb


def _cell_key(cell) -> tuple[str, str]:
    """A cell's type and source with its whitespace normalised (to recognise copies)."""
    lines = (" ".join(line.split()) for line in str(cell.get("source", "")).splitlines())
    return cell.get("cell_type", ""), "\n".join(x for x in lines if x)


def _similarity(a: str, b: str) -> float:
    import difflib

    return difflib.SequenceMatcher(None, a, b, autojunk=False).ratio()


def prepare_submission(nb, source: SourceNotebook) -> list[str]:
    """Read the submission's cells as the release defines them; returns flags saying what
    was restored.  The submission is changed in place.

    - A cell carrying a grade id of the release gets the release's nbgrader metadata (points,
      roles and checksums are the instructor's, whatever the student's copy says); a cell
      with nbgrader metadata the release does not know is the student's own cell.
    - Cells without nbgrader metadata (a solved notebook pasted into a fresh notebook) are
      matched to the release's cells whose grade ids are missing: by content (a copied test
      or instruction cell is recognised as the release's), and each answer by its place
      between recognised cells, so a written answer still reaches its slot.
    """
    import copy
    import difflib

    rel = source.released if source.released is not None else source.nb
    if rel is None:
        return []
    released = {
        nbgrader_meta(c).get("grade_id"): c for c in rel.cells if nbgrader_meta(c).get("grade_id")
    }
    flags, restored = [], []
    for cell in nb.cells:
        meta = cell.get("metadata", {})
        gid = nbgrader_meta(cell).get("grade_id")
        if gid in released:
            want = copy.deepcopy(dict(nbgrader_meta(released[gid])))
            if dict(meta.get("nbgrader", {})) != want and gid not in restored:
                restored.append(gid)
            meta["nbgrader"] = want
        elif "nbgrader" in meta:
            del meta["nbgrader"]
    if restored:
        flags.append("metadata-restored:" + ",".join(restored))

    present = {nbgrader_meta(c).get("grade_id") for c in nb.cells} - {None}
    absent = {gid for gid in released if gid not in present}
    if not absent:
        return flags
    rel_keys = [_cell_key(c) for c in rel.cells]
    mine = [c for c in nb.cells]
    stu_keys = [
        ("#", nbgrader_meta(c)["grade_id"]) if nbgrader_meta(c).get("grade_id") else _cell_key(c)
        for c in mine
    ]
    matched: list[str] = []

    def take(rel_cell, cell) -> None:
        gid = nbgrader_meta(rel_cell)["grade_id"]
        cell.setdefault("metadata", {})["nbgrader"] = copy.deepcopy(dict(nbgrader_meta(rel_cell)))
        absent.discard(gid)
        matched.append(gid)

    ops = difflib.SequenceMatcher(None, rel_keys, stu_keys, autojunk=False).get_opcodes()
    for op, i1, i2, j1, j2 in ops:
        if op == "equal":
            for rel_cell, cell in zip(rel.cells[i1:i2], mine[j1:j2], strict=True):
                if nbgrader_meta(rel_cell).get("grade_id") in absent:
                    take(rel_cell, cell)
        elif op == "replace":
            free = [c for c in mine[j1:j2] if not nbgrader_meta(c).get("grade_id")]
            for rel_cell in rel.cells[i1:i2]:
                gid = nbgrader_meta(rel_cell).get("grade_id")
                if gid not in absent:
                    continue
                same = [c for c in free if c.get("cell_type") == rel_cell.get("cell_type")]
                if not same:
                    continue
                stub = _cell_key(rel_cell)[1]
                best = max(same, key=lambda c: _similarity(stub, _cell_key(c)[1]))
                if cell_role(rel_cell) != "answer" and _similarity(stub, _cell_key(best)[1]) < 0.6:
                    continue  # an instruction or test cell only when it looks like one
                take(rel_cell, best)
                free = free[free.index(best) + 1 :]  # the student's order is kept
    if matched:
        flags.append("matched-by-content:" + ",".join(matched))
    return flags


def changed_test_cells(nb, known: dict[str, set[str]]) -> list[str]:
    """Flags for the test cells the submission edited or deleted (the instructor's run anyway)."""
    seen: dict[str, str] = {}
    for cell in nb.cells:
        gid = nbgrader_meta(cell).get("grade_id")
        if gid in known and gid not in seen:
            seen[gid] = cell.get("source", "")
    out = []
    for gid, versions in known.items():
        if gid not in seen:
            out.append(f"deleted:{gid}")
        elif seen[gid].strip() not in versions:
            out.append(f"edited:{gid}")
    return out


def submitted_work(student_nb, source: SourceNotebook) -> str:
    """A digest of the code the student wrote (the cells that run as theirs): the same
    notebook always gets the same hidden cases, a changed one gets new ones."""
    import hashlib

    asm = assemble(student_nb, source.nb, {gid: "" for gid, _, _ in source.tests})
    digest = hashlib.sha256()
    for cell, where in zip(asm.nb.cells, asm.origin, strict=True):
        if where == "student" and cell.get("cell_type") == "code":
            digest.update(cell.get("source", "").strip().encode("utf-8", "surrogatepass"))
            digest.update(b"\0")
    return digest.hexdigest()
