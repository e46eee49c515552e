"""Benchmark: the reference package against scipy's Rotation, batch sizes 10^3 to 10^6.

Plain python, not a test (timings depend on the machine; no test asserts on them):

    .venv/bin/python benchmarks/bench_reference.py              # the sweep 1e3 ... 1e6
    .venv/bin/python benchmarks/bench_reference.py -n 100000 --repeat 9

Each conversion is timed beside its scipy equivalent in the same run, on the same inputs, both
with their input validation (ours checks shapes, NaN/inf and, for matrices, R^T R = I and
det R = +1; scipy's ``from_matrix`` checks and orthogonalises). The two are timed in alternation
(ours, scipy, ours, ...), so that a burst of load from elsewhere hits both, and the ratio is
best(ours) / best(scipy): below 1 we are faster. The median ratio is printed beside it as the
spread: on a quiet machine the two agree; when they differ, the machine was busy. Each result
is also checked against scipy's, so a fast wrong answer shows.

Kernels: quaternion -> matrix and exp_so3 run compiled loops (rotations/_kernels.c, built by
``pip install -e .`` where a C compiler is found) or, without them, numpy kernels; the header
says which were measured, and ``--kernels numpy`` measures the numpy ones on purpose.

OpenBLAS: on some processors this workplace sets OPENBLAS_CORETYPE (and OPENBLAS_L2_SIZE),
which slows a current numpy; benchmark with both unset in that command alone,
``env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE .venv/bin/python benchmarks/...``. The header
prints the kernel OpenBLAS chose, so a run can be checked.
"""

from __future__ import annotations

import argparse
import ctypes
import os
import statistics
import time
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from rotations import _compiled
from rotations.euler import GimbalLockWarning, euler_from_matrix, matrix_from_euler
from rotations.exponential import exp_so3, log_so3
from rotations.quaternion import matrix_from_quaternion, quaternion_from_matrix

SIZES = (1_000, 10_000, 100_000, 300_000, 1_000_000)


def timings(ours, theirs, samples: int) -> tuple[list[float], list[float], object, object]:
    """Wall times of ``samples`` calls each of ``ours()`` and ``theirs()``, in alternation."""
    t_ours, t_theirs, a, b = [], [], None, None
    for _ in range(samples):
        start = time.perf_counter()
        a = ours()
        t_ours.append(time.perf_counter() - start)
        start = time.perf_counter()
        b = theirs()
        t_theirs.append(time.perf_counter() - start)
    return t_ours, t_theirs, a, b


def openblas_kernel() -> str:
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


def cases(n: int, seed: int = 0):
    """(name, ours, scipy's, compare) for each conversion, on n random rotations."""
    rot = Rotation.random(n, rng=np.random.default_rng(seed))
    q = rot.as_quat()  # (x, y, z, w), as ours
    R = rot.as_matrix()
    zyz = rot.as_euler("ZYZ")  # upper case: intrinsic = about the moving axes
    w = rot.as_rotvec()

    def euler_diff(a, b):
        # Compare through the matrices they rebuild (angle sets are unique away from locks).
        ours = matrix_from_euler(a, "zyz", "moving")
        return float(np.abs(ours - Rotation.from_euler("ZYZ", b).as_matrix()).max())

    return [
        ("quaternion -> matrix",
         lambda: matrix_from_quaternion(q),
         lambda: Rotation.from_quat(q).as_matrix(),
         lambda a, b: float(np.abs(a - b).max())),
        ("matrix -> quaternion",
         lambda: quaternion_from_matrix(R),
         lambda: Rotation.from_matrix(R).as_quat(),
         max_diff_quaternions),
        ("matrix -> euler zyz moving",
         lambda: euler_from_matrix(R, "zyz", "moving"),
         lambda: Rotation.from_matrix(R).as_euler("ZYZ"),
         euler_diff),
        ("euler zyz moving -> matrix",
         lambda: matrix_from_euler(zyz, "zyz", "moving"),
         lambda: Rotation.from_euler("ZYZ", zyz).as_matrix(),
         lambda a, b: float(np.abs(a - b).max())),
        ("log_so3 (matrix -> rotvec)",
         lambda: log_so3(R),
         lambda: Rotation.from_matrix(R).as_rotvec(),
         max_diff_rotvecs),
        ("exp_so3 (rotvec -> matrix)",
         lambda: exp_so3(w),
         lambda: Rotation.from_rotvec(w).as_matrix(),
         lambda a, b: float(np.abs(a - b).max())),
    ]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, action="append",
                        help="batch size (repeatable); default the sweep 1e3 1e4 1e5 3e5 1e6")
    parser.add_argument("--repeat", type=int, default=5,
                        help="calls per timing at 10^6 (5); smaller batches get proportionally "
                             "more, up to 100x")
    parser.add_argument("--kernels", choices=["installed", "numpy"], default="installed",
                        help="installed: the compiled kernels where built (default); numpy: "
                             "the numpy kernels, as on an install without a C compiler")
    args = parser.parse_args(argv)
    if args.kernels == "numpy":
        _compiled.kernels = None
    sizes = tuple(args.n) if args.n else SIZES

    import scipy

    env = {k: os.environ.get(k, "unset") for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")}
    print(f"numpy {np.__version__}, scipy {scipy.__version__}; OpenBLAS kernel "
          f"{openblas_kernel()}; {', '.join(f'{k}={v}' for k, v in env.items())}; "
          f"load average {os.getloadavg()[0]:.2f}")
    print(f"kernels of quaternion -> matrix and exp_so3: {_compiled.which()}"
          + (" (rotations/_kernels.c)" if _compiled.which() == "compiled" else
             " (rotations._kernels not built, or --kernels numpy)"))
    print("ratio = best time ours / best time scipy (median ratio in brackets); "
          "below 1: ours is faster")
    head = f"{'conversion':<28}" + "".join(f"{n:>17,}" for n in sizes)
    print(head)
    print("-" * len(head))
    worst = 0.0
    results = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GimbalLockWarning)  # random data: locks are measure zero
        for n in sizes:
            samples = args.repeat * min(100, max(1, 10**6 // n))
            for name, ours, theirs, compare in cases(n):
                ours(), theirs()  # warm up (first-touch of caches, lazy imports)
                t_ours, t_scipy, a, b = timings(ours, theirs, samples)
                ratio = min(t_ours) / min(t_scipy)
                spread = statistics.median(t_ours) / statistics.median(t_scipy)
                results.setdefault(name, []).append((ratio, spread, min(t_scipy) / n,
                                                     compare(a, b)))
                worst = max(worst, ratio)
    for name, row in results.items():
        print(f"{name:<28}" + "".join(f"{r:>9.2f} ({m:4.2f})" for r, m, _, _ in row))
    columns = list(zip(*results.values(), strict=True))  # one per batch size
    print(f"{'  scipy ns per rotation (min)':<28}" + "".join(
        f"{1e9 * min(t for _, _, t, _ in column):>17.1f}" for column in columns))
    print(f"{'  max |ours - scipy|':<28}" + "".join(
        f"{max(d for _, _, _, d in column):>17.1e}" for column in columns))
    print(f"worst ratio: {worst:.2f} ({'no slower than scipy' if worst <= 1 else 'slower'})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
