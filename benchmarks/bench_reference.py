"""Benchmark: the reference package against scipy's Rotation and pytransform3d, 10^3 to 10^6.

Plain python, not a test (timings depend on the machine; no test asserts on them):

    .venv/bin/python benchmarks/bench_reference.py              # the sweep 1e3 ... 1e6
    .venv/bin/python benchmarks/bench_reference.py -n 100000 --repeat 9

Each conversion is timed beside its equivalents in the same run, on the same inputs: scipy's
``Rotation`` (compiled) and pytransform3d's ``batch_rotations`` (plain numpy, as ours), each
with its own input validation (ours checks shapes, NaN/inf and, for matrices, R^T R = I and
det R = +1; scipy's ``from_matrix`` checks and orthogonalises). They are timed in alternation
(ours, scipy, pytransform3d, ours, ...), so that a burst of load from elsewhere hits all, and a
ratio is best(ours) / best(peer): below 1 we are faster. The median ratio is printed beside it
as the spread: on a quiet machine the two agree; when they differ, the machine was busy. Each
result is also checked against scipy's and pytransform3d's, so a fast wrong answer shows.

The goal (the package is written for reading, not for speed): not slower than pytransform3d,
and within 2x of scipy at 10^6 rotations. The last lines say whether it is met.

OpenBLAS: on some processors this workplace sets OPENBLAS_CORETYPE (and OPENBLAS_L2_SIZE),
which slows a current numpy; benchmark with both unset in that command alone,
``env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE .venv/bin/python benchmarks/...``. The header
prints the core type OpenBLAS chose, so a run can be checked.
"""

from __future__ import annotations

import argparse
import ctypes
import os
import statistics
import time
import warnings

import numpy as np
from pytransform3d import batch_rotations as pt3d
from scipy.spatial.transform import Rotation

from rotations.euler import GimbalLockWarning, euler_from_matrix, matrix_from_euler
from rotations.exponential import exp_so3, log_so3
from rotations.quaternion import matrix_from_quaternion, quaternion_from_matrix

SIZES = (1_000, 10_000, 100_000, 300_000, 1_000_000)


def timings(calls, samples: int) -> tuple[list[list[float]], list[object]]:
    """Wall times of ``samples`` rounds of each of ``calls``, in alternation, and their results."""
    times, results = [[] for _ in calls], [None] * len(calls)
    for _ in range(samples):
        for i, call in enumerate(calls):
            start = time.perf_counter()
            results[i] = call()
            times[i].append(time.perf_counter() - start)
    return times, results


def openblas_core() -> str:
    """The core type OpenBLAS runs (numpy's bundled scipy-openblas), or why it is unknown."""
    try:
        with open("/proc/self/maps") as maps:
            libs = sorted({line.split()[-1] for line in maps if "openblas" in line})
        for path in libs:
            lib = ctypes.CDLL(path)
            for name in ("scipy_openblas_get_corename64_", "openblas_get_corename"):
                if hasattr(lib, name):
                    getattr(lib, name).restype = ctypes.c_char_p
                    return getattr(lib, name)().decode()
    except OSError as exc:
        return f"unknown ({exc})"
    return "unknown"


def max_diff_quaternions(p, q) -> float:
    """max |p - q| up to the sign of each quaternion (q and -q are the same rotation)."""
    return float(np.minimum(np.abs(p - q).max(axis=-1), np.abs(p + q).max(axis=-1)).max())


def max_diff_rotvecs(v, w) -> float:
    """max |v - w|, except where |w| ~ pi (there v and -v are the same rotation)."""
    diff = np.abs(v - w).max(axis=-1)
    at_pi = np.linalg.norm(w, axis=-1) > np.pi - 1e-6
    diff[at_pi] = np.minimum(diff[at_pi], np.abs(v + w).max(axis=-1)[at_pi])
    return float(diff.max())


def max_diff(a, b) -> float:
    return float(np.abs(a - b).max())


def cases(n: int, seed: int = 0):
    """(name, ours, scipy's, pytransform3d's or None, compare) for each conversion, on n random
    rotations. pytransform3d's quaternions are (w, x, y, z) and its axis-angles (axis, angle):
    converted to ours outside the timed calls, before comparing."""
    rot = Rotation.random(n, rng=np.random.default_rng(seed))
    q = rot.as_quat()  # (x, y, z, w), as ours
    q_wxyz = np.ascontiguousarray(q[:, [3, 0, 1, 2]])
    R = rot.as_matrix()
    zyz = rot.as_euler("ZYZ")  # upper case: intrinsic = about the moving axes
    w = rot.as_rotvec()

    def euler_diff(a, b):
        # Compare through the matrices they rebuild (angle sets are unique away from locks).
        ours = matrix_from_euler(a, "zyz", "moving")
        return float(np.abs(ours - Rotation.from_euler("ZYZ", b).as_matrix()).max())

    def xyzw(p):
        return p[:, [1, 2, 3, 0]]

    def rotvec(axis_angle):
        return axis_angle[:, :3] * axis_angle[:, 3:]

    return [
        (
            "quaternion -> matrix",
            lambda: matrix_from_quaternion(q),
            lambda: Rotation.from_quat(q).as_matrix(),
            lambda: pt3d.matrices_from_quaternions(q_wxyz),
            max_diff,
            max_diff,
        ),
        (
            "matrix -> quaternion",
            lambda: quaternion_from_matrix(R),
            lambda: Rotation.from_matrix(R).as_quat(),
            lambda: pt3d.quaternions_from_matrices(R),
            max_diff_quaternions,
            lambda a, c: max_diff_quaternions(a, xyzw(c)),
        ),
        (
            "matrix -> euler zyz moving",
            lambda: euler_from_matrix(R, "zyz", "moving"),
            lambda: Rotation.from_matrix(R).as_euler("ZYZ"),
            None,  # pytransform3d converts one matrix at a time
            euler_diff,
            None,
        ),
        (
            "euler zyz moving -> matrix",
            lambda: matrix_from_euler(zyz, "zyz", "moving"),
            lambda: Rotation.from_euler("ZYZ", zyz).as_matrix(),
            lambda: pt3d.active_matrices_from_intrinsic_euler_angles(2, 1, 2, zyz),
            max_diff,
            max_diff,
        ),
        (
            "log_so3 (matrix -> rotvec)",
            lambda: log_so3(R),
            lambda: Rotation.from_matrix(R).as_rotvec(),
            lambda: pt3d.axis_angles_from_matrices(R),
            max_diff_rotvecs,
            lambda a, c: max_diff_rotvecs(a, rotvec(c)),
        ),
        (
            "exp_so3 (rotvec -> matrix)",
            lambda: exp_so3(w),
            lambda: Rotation.from_rotvec(w).as_matrix(),
            lambda: pt3d.matrices_from_compact_axis_angles(w),
            max_diff,
            max_diff,
        ),
    ]


def table(title, sizes, rows, cell) -> None:
    """One line per conversion, one column per batch size; ``cell(entry)`` formats an entry."""
    head = f"{title:<28}" + "".join(f"{n:>17,}" for n in sizes)
    print(head)
    print("-" * len(head))
    for name, row in rows.items():
        print(f"{name:<28}" + "".join(cell(entry) for entry in row))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "-n",
        type=int,
        action="append",
        help="batch size (repeatable); default the sweep 1e3 1e4 1e5 3e5 1e6",
    )
    parser.add_argument(
        "--repeat",
        type=int,
        default=5,
        help="calls per timing at 10^6 (5); smaller batches get proportionally more, up to 100x",
    )
    args = parser.parse_args(argv)
    sizes = tuple(args.n) if args.n else SIZES

    import pytransform3d
    import scipy

    env = {k: os.environ.get(k, "unset") for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")}
    print(
        f"numpy {np.__version__}, scipy {scipy.__version__}, pytransform3d "
        f"{pytransform3d.__version__}; OpenBLAS core {openblas_core()}; "
        f"{', '.join(f'{k}={v}' for k, v in env.items())}; "
        f"load average {os.getloadavg()[0]:.2f}"
    )
    print(
        "ratio = best time ours / best time of the peer (median ratio in brackets); "
        "below 1: ours is faster"
    )
    results = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GimbalLockWarning)  # random data: locks are measure zero
        for n in sizes:
            samples = args.repeat * min(100, max(1, 10**6 // n))
            for name, ours, theirs, peer, compare, compare_peer in cases(n):
                calls = [ours, theirs] + ([peer] if peer else [])
                for call in calls:
                    call()  # warm up (first-touch of caches, lazy imports)
                times, out = timings(calls, samples)
                entry = {
                    "n": n,
                    "scipy ns": min(times[1]) / n * 1e9,
                    "scipy": (
                        min(times[0]) / min(times[1]),
                        statistics.median(times[0]) / statistics.median(times[1]),
                    ),
                    "diff scipy": compare(out[0], out[1]),
                }
                if peer:
                    entry["pt3d"] = (
                        min(times[0]) / min(times[2]),
                        statistics.median(times[0]) / statistics.median(times[2]),
                    )
                    entry["diff pt3d"] = compare_peer(out[0], out[2])
                results.setdefault(name, []).append(entry)

    def ratio(key):
        def cell(entry):
            if key not in entry:
                return f"{'-':>17}"
            best, median = entry[key]
            return f"{best:>9.2f} ({median:4.2f})"

        return cell

    table("against scipy", sizes, results, ratio("scipy"))
    columns = list(zip(*results.values(), strict=True))  # one per batch size
    print(
        f"{'  scipy ns per rotation (min)':<28}"
        + "".join(f"{min(e['scipy ns'] for e in column):>17.1f}" for column in columns)
    )
    print(
        f"{'  max |ours - scipy|':<28}"
        + "".join(f"{max(e['diff scipy'] for e in column):>17.1e}" for column in columns)
    )
    print()
    table("against pytransform3d", sizes, results, ratio("pt3d"))
    print(
        f"{'  max |ours - pytransform3d|':<28}"
        + "".join(f"{max(e.get('diff pt3d', 0.0) for e in column):>17.1e}" for column in columns)
    )
    print()
    entries = [e for row in results.values() for e in row]
    worst_pt3d = max(e["pt3d"][0] for e in entries if "pt3d" in e)
    largest = max(sizes)
    worst_scipy = max(e["scipy"][0] for e in entries if e["n"] == largest)
    print(
        f"worst ratio against pytransform3d: {worst_pt3d:.2f} "
        f"({'met' if worst_pt3d <= 1 else 'NOT met'}: not slower than pytransform3d)"
    )
    print(
        f"worst ratio against scipy at {largest:,}: {worst_scipy:.2f} "
        f"({'met' if worst_scipy <= 2 else 'NOT met'}: within 2x of scipy)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
