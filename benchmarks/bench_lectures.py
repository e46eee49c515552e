"""Lecture benchmark: each lecture's Run All, in a fresh kernel, and its slowest cells.

For every notebook of ``course/`` (or the ones named on the command line) the lecture is
executed top to bottom with nbclient, as ``tests/test_lectures.py`` and a learner's Run All do,
and the time of every cell is read from nbclient's per-cell timing (``shell.execute_reply``
minus ``iopub.execute_input``): the sum is the lecture's *cell time*, what a learner waits for
after the kernel has started. In the same run the peer is measured: a notebook of one cell that
imports what every lecture's first cell imports (numpy, sympy, matplotlib inline, ipywidgets,
rotations, rotations.symbolic, lectures.figures), so each lecture's cell time is also printed as
a ratio against that floor. The first cell of each lecture is split into where its time goes
(``-X importtime`` of the same imports in a plain interpreter, the heaviest modules).

Goal: each lecture's cell time under 5 s on the course's 2-core machine.

    .venv/bin/python benchmarks/bench_lectures.py [00-rotation-matrices ...] [--slowest 4]
        [--save DIR]
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import nbformat

REPO = Path(__file__).resolve().parents[1]
COURSE = REPO / "course"
PEER = ("%matplotlib inline\nimport numpy as np\nimport sympy as sp\n"
        "from ipywidgets import interact\nimport rotations as rot\n"
        "from rotations import symbolic as sym\nfrom lectures import figures\n"
        "figures.notebook_figures()")
IMPORTS = ("import numpy, sympy, ipywidgets, matplotlib_inline.backend_inline, rotations, "
           "rotations.symbolic, lectures.figures")


def _stamp(text: str) -> float:
    return dt.datetime.fromisoformat(text.replace("Z", "+00:00")).timestamp()


def cell_seconds(cell) -> float | None:
    timing = cell.get("metadata", {}).get("execution", {})
    start, end = timing.get("iopub.execute_input"), timing.get("shell.execute_reply")
    return None if not (start and end) else _stamp(end) - _stamp(start)


def execute(nb) -> tuple[float, list[tuple[int, float, str]]]:
    """Run ``nb`` in a fresh kernel; (wall seconds incl. kernel start, [(cell, s, first line)])."""
    from nbclient import NotebookClient

    client = NotebookClient(nb, timeout=300, kernel_name="python3", record_timing=True,
                            resources={"metadata": {"path": str(COURSE)}})
    start = time.perf_counter()
    client.execute()
    wall = time.perf_counter() - start
    cells = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        s = cell_seconds(cell)
        if s is not None:
            first = next((ln for ln in cell.source.splitlines() if ln.strip()), "")
            cells.append((i, s, first[:50]))
    return wall, cells


def heaviest_imports(n: int = 6) -> list[tuple[float, str]]:
    """The ``n`` modules whose import (with their own imports) takes longest, in seconds."""
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", IMPORTS],
                          capture_output=True, text=True, cwd=COURSE, check=True)
    rows = []
    for line in proc.stderr.splitlines():
        m = re.match(r"import time:\s+\d+ \|\s+(\d+) \|( *)(\S+)", line)
        if m and len(m.group(2)) <= 3:  # top-level imports and their direct imports
            rows.append((int(m.group(1)) / 1e6, m.group(2) + m.group(3)))
    return sorted(rows, reverse=True)[:n]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("lectures", nargs="*", help="lecture names (default: all of course/)")
    ap.add_argument("--slowest", type=int, default=4, help="slowest cells shown per lecture")
    ap.add_argument("--save", type=Path, default=None,
                    help="write each executed lecture there (to read its output, look at figures)")
    args = ap.parse_args()
    # the venv's own font cache, as the Makefile's test target (a shared one may lack fonts)
    os.environ.setdefault("MPLCONFIGDIR", str(REPO / ".venv" / "mplconfig"))
    names = args.lectures or sorted(p.stem for p in COURSE.glob("*.ipynb"))

    peer = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(PEER)])
    peer.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                   "language": "python"}
    _, peer_cells = execute(peer)
    floor = peer_cells[0][1]
    print(f"peer: the imports of a lecture's first cell, in a fresh kernel: {floor:.2f} s")
    print("  heaviest imports (plain interpreter, cumulative):")
    for seconds, module in heaviest_imports():
        print(f"    {seconds:6.2f} s  {module.strip()}")
    print()
    print(f"{'lecture':32s} {'cells s':>8s} {'x peer':>7s} {'wall s':>7s}  slowest cells")
    total = 0.0
    for name in names:
        nb = nbformat.read(COURSE / f"{name}.ipynb", as_version=4)
        wall, cells = execute(nb)
        if args.save is not None:
            args.save.mkdir(parents=True, exist_ok=True)
            nbformat.write(nb, args.save / f"{name}.ipynb")
        seconds = sum(s for _, s, _ in cells)
        total += seconds
        slow = sorted(cells, key=lambda c: -c[1])[: args.slowest]
        print(f"{name:32s} {seconds:8.2f} {seconds / floor:7.1f} {wall:7.2f}")
        for i, s, first in slow:
            print(f"{'':34s} cell {i:3d} {s:6.2f} s  {first}")
    print(f"{'all':32s} {total:8.2f}")


if __name__ == "__main__":
    main()
