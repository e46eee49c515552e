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

The machine is shared, so wall time depends on the load: the kernel's CPU time of every cell is
recorded too (``time.process_time`` in IPython's ``pre_run_cell``/``post_run_cell`` events, set
up by a cell put before the lecture and read by one after it, neither counted), and the load
average is printed with every lecture.

With ``--against REV`` each lecture also runs as it is at the git revision ``REV`` (its
``course/``, ``lectures/`` and ``rotations/`` exported to a temporary folder and put first on the
kernel's path), right before the work tree's, and the work tree's CPU and cell time are printed
as ratios against it: a change measured against the code it replaces under the same load.

Goal: each lecture's cell time under 5 s on the course's 2-core machine.

    .venv/bin/python benchmarks/bench_lectures.py [00-rotation-matrices ...] [--slowest 4]
        [--save DIR] [--against REV]
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import re
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import nbformat

REPO = Path(__file__).resolve().parents[1]
COURSE = REPO / "course"
PEER = (
    "%matplotlib inline\nimport numpy as np\nimport sympy as sp\n"
    "from ipywidgets import interact\nimport rotations as rot\n"
    "from rotations import symbolic as sym\nfrom lectures import figures\n"
    "figures.notebook_figures()"
)
IMPORTS = (
    "import numpy, sympy, ipywidgets, matplotlib_inline.backend_inline, rotations, "
    "rotations.symbolic, lectures.figures"
)


def _stamp(text: str) -> float:
    return dt.datetime.fromisoformat(text.replace("Z", "+00:00")).timestamp()


def cell_seconds(cell) -> float | None:
    timing = cell.get("metadata", {}).get("execution", {})
    start, end = timing.get("iopub.execute_input"), timing.get("shell.execute_reply")
    return None if not (start and end) else _stamp(end) - _stamp(start)


#: Put before a lecture: the kernel's CPU seconds of every cell that follows, in _bench_cpu.
CPU_SETUP = """\
import time as _bench_time
_bench_cpu, _bench_t0 = [], [0.0]
_bench_on = get_ipython().events.register
_bench_on("pre_run_cell", lambda *a: _bench_t0.__setitem__(0, _bench_time.process_time()))
_bench_on("post_run_cell", lambda *a: _bench_cpu.append(_bench_time.process_time() - _bench_t0[0]))
"""
CPU_REPORT = "import json as _bench_json; print(_bench_json.dumps(_bench_cpu))"


def execute(
    nb, course: Path = COURSE, env: dict | None = None
) -> tuple[float, list[tuple[int, float, float, str]]]:
    """Run ``nb`` in a fresh kernel started in ``course`` (with the environment ``env``);
    (wall seconds incl. kernel start, [(cell, wall s, CPU s, first line)] for its code cells)."""
    import json

    from nbclient import NotebookClient

    code = [i for i, cell in enumerate(nb.cells) if cell.cell_type == "code"]
    run = nbformat.from_dict(nb)
    run.cells = (
        [nbformat.v4.new_code_cell(CPU_SETUP)]
        + list(nb.cells)
        + [nbformat.v4.new_code_cell(CPU_REPORT)]
    )
    client = NotebookClient(
        run,
        timeout=300,
        kernel_name="python3",
        record_timing=True,
        resources={"metadata": {"path": str(course)}},
    )
    start = time.perf_counter()
    client.execute(**({} if env is None else {"env": env}))
    wall = time.perf_counter() - start
    nb.cells = run.cells[1:-1]
    report = "".join(o.get("text", "") for o in run.cells[-1].outputs)
    cpu = json.loads(report)[1:]  # the first is the setup cell's own post_run_cell
    cells = []
    for i, c in zip(code, cpu, strict=False):
        cell = nb.cells[i]
        s = cell_seconds(cell)
        if s is not None:
            first = next((ln for ln in cell.source.splitlines() if ln.strip()), "")
            cells.append((i, s, c, first[:50]))
    return wall, cells


def heaviest_imports(n: int = 6) -> list[tuple[float, str]]:
    """The ``n`` modules whose import (with their own imports) takes longest, in seconds."""
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", IMPORTS],
        capture_output=True,
        text=True,
        cwd=COURSE,
        check=True,
    )
    rows = []
    for line in proc.stderr.splitlines():
        m = re.match(r"import time:\s+\d+ \|\s+(\d+) \|( *)(\S+)", line)
        if m and len(m.group(2)) <= 3:  # top-level imports and their direct imports
            rows.append((int(m.group(1)) / 1e6, m.group(2) + m.group(3)))
    return sorted(rows, reverse=True)[:n]


def export_revision(rev: str, into: Path) -> dict:
    """The lectures and the packages they run as they are at ``rev``, written under ``into``;
    the environment of a kernel that imports them (``into`` first on its path)."""
    archive = subprocess.run(
        ["git", "archive", rev, "course", "lectures", "rotations"],
        cwd=REPO,
        capture_output=True,
        check=True,
    ).stdout
    with tempfile.TemporaryFile() as fh:
        fh.write(archive)
        fh.seek(0)
        with tarfile.open(fileobj=fh) as tar:
            tar.extractall(into, filter="data")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(into)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])
    )
    return env


def _row(name, cells, wall, floor):
    seconds, cpu = sum(c[1] for c in cells), sum(c[2] for c in cells)
    print(
        f"{name:32s} {seconds:8.2f} {cpu:6.2f} {seconds / floor:7.1f} {wall:7.2f} "
        f"{os.getloadavg()[0]:5.1f}"
    )
    return seconds, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("lectures", nargs="*", help="lecture names (default: all of course/)")
    ap.add_argument("--slowest", type=int, default=4, help="slowest cells shown per lecture")
    ap.add_argument(
        "--save",
        type=Path,
        default=None,
        help="write each executed lecture there (to read its output, look at figures)",
    )
    ap.add_argument(
        "--against",
        metavar="REV",
        default=None,
        help="also run each lecture as it is at this git revision, just before",
    )
    args = ap.parse_args()
    # the venv's own font cache, as the Makefile's test target (a shared one may lack fonts)
    os.environ.setdefault("MPLCONFIGDIR", str(REPO / ".venv" / "mplconfig"))
    names = args.lectures or sorted(p.stem for p in COURSE.glob("*.ipynb"))

    peer = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(PEER)])
    peer.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    _, peer_cells = execute(peer)
    floor = peer_cells[0][1]
    print(
        f"peer: the imports of a lecture's first cell, in a fresh kernel: {floor:.2f} s "
        f"(CPU {peer_cells[0][2]:.2f} s), load average {os.getloadavg()[0]:.1f}"
    )
    print("  heaviest imports (plain interpreter, cumulative):")
    for seconds, module in heaviest_imports():
        print(f"    {seconds:6.2f} s  {module.strip()}")
    print()
    print(
        f"{'lecture':32s} {'cells s':>8s} {'CPU s':>6s} {'x peer':>7s} {'wall s':>7s} "
        f"{'load':>5s}  slowest cells (wall, CPU)"
    )
    total = total_cpu = base_total = base_cpu = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        base_env = None if args.against is None else export_revision(args.against, Path(tmp))
        for name in names:
            nb = nbformat.read(COURSE / f"{name}.ipynb", as_version=4)
            base_file = Path(tmp) / "course" / f"{name}.ipynb"
            if base_env is not None and base_file.exists():
                base_wall, base_cells = execute(
                    nbformat.read(base_file, as_version=4), course=base_file.parent, env=base_env
                )
                base_s, base_c = _row(
                    f"{name[:24]} @{args.against[:7]}", base_cells, base_wall, floor
                )
                base_total += base_s
                base_cpu += base_c
            wall, cells = execute(nb)
            if args.save is not None:
                args.save.mkdir(parents=True, exist_ok=True)
                nbformat.write(nb, args.save / f"{name}.ipynb")
            seconds, cpu = _row(name, cells, wall, floor)
            total += seconds
            total_cpu += cpu
            if base_env is not None and base_file.exists():
                print(
                    f"{'':34s} against {args.against[:7]}: cell time x{seconds / base_s:.2f}, "
                    f"CPU x{cpu / base_c:.2f}"
                )
            slow = sorted(cells, key=lambda c: -c[1])[: args.slowest]
            for i, s, c, first in slow:
                print(f"{'':34s} cell {i:3d} {s:6.2f} s {c:6.2f} s  {first}")
    if base_env is not None:
        print(f"{'all @' + args.against[:7]:32s} {base_total:8.2f} {base_cpu:6.2f}")
    print(f"{'all':32s} {total:8.2f} {total_cpu:6.2f}")


if __name__ == "__main__":
    main()
