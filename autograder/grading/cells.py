"""What a cell of an nbgrader notebook is to the grader: its nbgrader metadata (a mapping, or
none) and its role.  Every layer asks these two functions, so a test cell, an answer cell and
a locked cell mean the same thing to the release, the assembly, the judge, the feedback, the
gradebook and the self-check."""

from __future__ import annotations

__all__ = ["cell_role", "nbgrader_meta"]


def nbgrader_meta(cell) -> dict:
    """The cell's nbgrader metadata; an empty mapping when it has none (or not a mapping)."""
    meta = (cell.get("metadata") or {}).get("nbgrader", {})
    return meta if isinstance(meta, dict) else {}


def cell_role(cell) -> str:
    """test (autograded test cell), answer (solution cell, code or markdown), locked or free."""
    meta = nbgrader_meta(cell)
    if meta.get("solution"):
        return "answer"
    if meta.get("grade") and cell.get("cell_type") == "code":
        return "test"
    if meta.get("locked") or meta.get("grade") or meta.get("task"):
        return "locked"
    return "free"
