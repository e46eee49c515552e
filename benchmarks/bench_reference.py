"""Benchmark: the reference package against scipy's Rotation on a batch of 10^6 rotations.

Plain python, not a test (timings depend on the machine; no test asserts on them):

    .venv/bin/python benchmarks/bench_reference.py            # 10^6 rotations, best of 3
    .venv/bin/python benchmarks/bench_reference.py -n 100000 --repeat 5

Each conversion is timed beside its scipy equivalent in the same run, on the same inputs, both
with their input validation (ours checks shapes, NaN/inf and, for matrices, R^T R = I and
det R = +1; scipy's ``from_matrix`` checks and orthogonalises). The ratio is ours / scipy: below
1 we are faster. Each result is also checked against scipy's, so a fast wrong answer shows.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from rotations.euler import GimbalLockWarning, euler_from_matrix, matrix_from_euler
from rotations.exponential import exp_so3, log_so3
from rotations.quaternion import matrix_from_quaternion, quaternion_from_matrix


def best_time(func, repeat: int) -> tuple[float, object]:
    """The shortest wall time of ``repeat`` calls of ``func()``, and the last result."""
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        result = func()
        best = min(best, time.perf_counter() - start)
    return best, result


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
    parser.add_argument("-n", type=int, default=10**6, help="number of rotations (10^6)")
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs (3)")
    args = parser.parse_args(argv)

    import scipy

    print(f"{args.n:,} random rotations, best of {args.repeat}; numpy {np.__version__}, "
          f"scipy {scipy.__version__}")
    header = (f"{'conversion':<28} {'ours [s]':>9} {'scipy [s]':>10} {'ours/scipy':>11} "
              f"{'max diff':>9}")
    print(header)
    print("-" * len(header))
    worst = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GimbalLockWarning)  # random data: locks are measure zero
        for name, ours, theirs, compare in cases(args.n):
            t_ours, a = best_time(ours, args.repeat)
            t_scipy, b = best_time(theirs, args.repeat)
            ratio = t_ours / t_scipy
            worst = max(worst, ratio)
            print(f"{name:<28} {t_ours:9.3f} {t_scipy:10.3f} {ratio:11.2f} {compare(a, b):9.1e}")
    print(f"worst ratio: {worst:.2f} ({'no slower than scipy' if worst <= 1 else 'slower'})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
