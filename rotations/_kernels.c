/*
 * rotations/_kernels.c: the compiled loops of two conversions, quaternion -> matrix and
 * exp_so3 (rotation vector -> matrix).
 *
 * Optional. `pip install -e .` compiles this file where a C compiler is found; where none is,
 * the package runs the numpy kernels of rotations/quaternion.py and rotations/exponential.py
 * instead, which compute the same formulas and are the ones to read. (numpy runs each formula
 * as a sequence of whole-array passes, one per operation, and for these two conversions the
 * passes cost more than scipy's single compiled loop; here each rotation is computed in one
 * go, in registers.) rotations/_compiled.py says which kernels are in use, and the tests run
 * both on the same inputs.
 *
 * The formulas, in the notation of the Python docstrings:
 *
 *   matrix of q = (x, y, z, w), any non-zero norm, with s = 2 / |q|^2:
 *       R = [[1 - s(y^2 + z^2),  s(xy - wz),        s(xz + wy)],
 *            [s(xy + wz),        1 - s(x^2 + z^2),  s(yz - wx)],
 *            [s(xz - wy),        s(yz + wx),        1 - s(x^2 + y^2)]]
 *
 *   exp_so3(w) = the matrix of the quaternion (k w, 1 - tau^2), with t = |w|, tau = tan(t/4)
 *       and k = 2 tau / t (1/2 at t = 0): that quaternion is (sin(t/2) w/t, cos(t/2)) times
 *       1 + tau^2, and Rodrigues' formula R = I + (sin t / t)[w] + ((1 - cos t)/t^2)[w]^2 is
 *       its matrix. The caller computes tau with numpy's tan, which is vectorised (SIMD):
 *       measured 2.4 ns per angle against 15 ns for the C library's tan.
 *
 * Norms are taken as in rotations/_validation.py: the plain sum of squares where it lies in
 * SQUARED_NORM_RANGE = [2^-900, 2^900], else of the item scaled (exactly) by the power of two
 * that puts its largest component in [1, 2), so that 1e-300 and 1e300 lose no digits.
 *
 * Only the Python C API (the buffer protocol) is used: no numpy headers. The callers in
 * rotations/ pass C-contiguous float64 arrays; the checks below guard against misuse.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#define LOW 0x1p-900  /* SQUARED_NORM_RANGE */
#define HIGH 0x1p900

/* What a kernel reports: every item done, or the first item it could not do and why. */
enum { DONE = 0, NOT_FINITE = 1, ZERO = 2 };

/* Scale v[0..n) by the power of two that puts its largest |component| in [1, 2).
 * Returns NOT_FINITE for NaN or inf, ZERO for an all-zero item, else DONE and the exponent
 * e such that v_original = 2^e v_scaled. */
static int rescale(double *v, int n, int *e)
{
    double m = 0.0;
    for (int i = 0; i < n; i++) {
        double a = fabs(v[i]);
        if (!isfinite(a))
            return NOT_FINITE;
        if (a > m)
            m = a;
    }
    if (m == 0.0)
        return ZERO;
    frexp(m, e);  /* m = f 2^e with f in [0.5, 1) */
    *e -= 1;
    for (int i = 0; i < n; i++)
        v[i] = ldexp(v[i], -*e);
    return DONE;
}

/* The rotation matrix (row by row) of (x, y, z, w) given s = 2 / |q|^2. */
static inline void matrix_of(double x, double y, double z, double w, double s, double *r)
{
    double sx = s * x, sy = s * y, sz = s * z;
    double xx = x * sx, yy = y * sy, zz = z * sz;
    double xy = x * sy, xz = x * sz, yz = y * sz;
    double wx = w * sx, wy = w * sy, wz = w * sz;
    r[0] = 1.0 - (yy + zz); r[1] = xy - wz;          r[2] = xz + wy;
    r[3] = xy + wz;         r[4] = 1.0 - (xx + zz);  r[5] = yz - wx;
    r[6] = xz - wy;         r[7] = yz + wx;          r[8] = 1.0 - (xx + yy);
}

/* R (n, 3, 3) from q (n, 4), (x, y, z, w). Stops at the first zero or non-finite q. */
static int quaternion_kernel(const double *q, double *R, Py_ssize_t n, Py_ssize_t *bad)
{
    for (Py_ssize_t i = 0; i < n; i++, q += 4, R += 9) {
        double v[4] = {q[0], q[1], q[2], q[3]};
        double n2 = ((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]) + v[3] * v[3];
        if (!(n2 >= LOW && n2 <= HIGH)) {  /* also NaN */
            int e, status = rescale(v, 4, &e);
            if (status != DONE) {
                *bad = i;
                return status;
            }
            n2 = ((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]) + v[3] * v[3];
        }
        matrix_of(v[0], v[1], v[2], v[3], 2.0 / n2, R);
    }
    return DONE;
}

/* t (n) = |w| for w (n, 3). Stops at the first |w| beyond the largest float. */
static int angle_kernel(const double *w, double *t, Py_ssize_t n, Py_ssize_t *bad)
{
    for (Py_ssize_t i = 0; i < n; i++, w += 3) {
        double n2 = (w[0] * w[0] + w[1] * w[1]) + w[2] * w[2];
        if (n2 >= LOW && n2 <= HIGH) {
            t[i] = sqrt(n2);
            continue;
        }
        /* zero, tiny, huge, or NaN (which the callers exclude beforehand) */
        double v[3] = {w[0], w[1], w[2]};
        int e, status = rescale(v, 3, &e);
        if (status == ZERO) {
            t[i] = 0.0;
            continue;
        }
        if (status == DONE)
            t[i] = ldexp(sqrt((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]), e);
        if (status != DONE || isinf(t[i])) {  /* |w| > 1.8e308: no angle */
            *bad = i;
            return NOT_FINITE;
        }
    }
    return DONE;
}

/* R (n, 3, 3) = e^[w] for w (n, 3), given t = |w| and tau = tan(t/4) (numpy's vectorised tan
 * is several times faster than the C library's). */
static void exp_so3_kernel(const double *w, const double *t, const double *tau, double *R,
                           Py_ssize_t n)
{
    for (Py_ssize_t i = 0; i < n; i++, w += 3, R += 9) {
        double k = t[i] > 0.0 ? (tau[i] + tau[i]) / t[i] : 0.5;
        double x = k * w[0], y = k * w[1], z = k * w[2], qw = 1.0 - tau[i] * tau[i];
        /* |q|^2 = (1 + tau^2)^2 with |tau| < 1e17 for every float t: always in range */
        double q2 = ((x * x + y * y) + z * z) + qw * qw;
        matrix_of(x, y, z, qw, 2.0 / q2, R);
    }
}

/* Borrow obj as a C-contiguous float64 buffer: of exactly `exact` doubles, or (exact < 0) of
 * any multiple of `per`; the number of doubles goes to *count. */
static int borrow(PyObject *obj, Py_buffer *view, int writable, Py_ssize_t per,
                  Py_ssize_t exact, Py_ssize_t *count)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0)
        return -1;
    Py_ssize_t doubles = view->len / 8;
    int ok = view->itemsize == 8 && view->format && strcmp(view->format, "d") == 0
             && view->len == doubles * 8
             && (exact < 0 ? doubles % per == 0 : doubles == exact);
    if (!ok) {
        PyErr_Format(PyExc_ValueError,
                     "expected a C-contiguous float64 array of %s%zd numbers, got %zd bytes "
                     "of format %s", exact < 0 ? "a multiple of " : "", exact < 0 ? per : exact,
                     view->len, view->format ? view->format : "?");
        PyBuffer_Release(view);
        return -1;
    }
    *count = doubles;
    return 0;
}

static void release(Py_buffer *views, int n)
{
    for (int i = 0; i < n; i++)
        PyBuffer_Release(&views[i]);
}

/* kernel(in, out, n) for in of n items of per_in doubles and out of n items of per_out;
 * returns (status, item) as the kernel reports them. */
static PyObject *run(PyObject *args, Py_ssize_t per_in, Py_ssize_t per_out,
                     int (*kernel)(const double *, double *, Py_ssize_t, Py_ssize_t *))
{
    PyObject *a, *b;
    Py_buffer v[2];
    Py_ssize_t count, bad = -1;
    int status;
    if (!PyArg_ParseTuple(args, "OO", &a, &b) || borrow(a, &v[0], 0, per_in, -1, &count) < 0)
        return NULL;
    Py_ssize_t n = count / per_in;
    if (borrow(b, &v[1], 1, per_out, per_out * n, &count) < 0) {
        release(v, 1);
        return NULL;
    }
    Py_BEGIN_ALLOW_THREADS
    status = kernel((const double *)v[0].buf, (double *)v[1].buf, n, &bad);
    Py_END_ALLOW_THREADS
    release(v, 2);
    return Py_BuildValue("(in)", status, bad);
}

/* matrix_from_quaternion(q, R) -> (status, item) */
static PyObject *matrix_from_quaternion(PyObject *self, PyObject *args)
{
    return run(args, 4, 9, quaternion_kernel);
}

/* angles(w, t) -> (status, item) */
static PyObject *angles(PyObject *self, PyObject *args)
{
    return run(args, 3, 1, angle_kernel);
}

/* exp_so3(w, t, tau, R) -> None */
static PyObject *exp_so3(PyObject *self, PyObject *args)
{
    PyObject *o[4];
    Py_buffer v[4];
    Py_ssize_t count;
    if (!PyArg_ParseTuple(args, "OOOO", &o[0], &o[1], &o[2], &o[3])
        || borrow(o[0], &v[0], 0, 3, -1, &count) < 0)
        return NULL;
    Py_ssize_t n = count / 3, sizes[4] = {3 * n, n, n, 9 * n};
    for (int i = 1; i < 4; i++) {
        if (borrow(o[i], &v[i], i == 3, 1, sizes[i], &count) < 0) {
            release(v, i);
            return NULL;
        }
    }
    Py_BEGIN_ALLOW_THREADS
    exp_so3_kernel((const double *)v[0].buf, (const double *)v[1].buf,
                   (const double *)v[2].buf, (double *)v[3].buf, n);
    Py_END_ALLOW_THREADS
    release(v, 4);
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"matrix_from_quaternion", matrix_from_quaternion, METH_VARARGS,
     "matrix_from_quaternion(q, R) -> (status, item): R (n, 3, 3) of q (n, 4), (x, y, z, w).\n"
     "status 0: done; 1: q[item] holds NaN or inf; 2: q[item] is zero."},
    {"angles", angles, METH_VARARGS,
     "angles(w, t) -> (status, item): t (n) = |w| for w (n, 3), at any scale.\n"
     "status 0: done; 1: |w[item]| exceeds the largest float (or w[item] holds NaN)."},
    {"exp_so3", exp_so3, METH_VARARGS,
     "exp_so3(w, t, tau, R): R (n, 3, 3) = e^[w] for w (n, 3), t = |w|, tau = tan(t/4)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "rotations._kernels",
    "Compiled loops of quaternion -> matrix and exp_so3 (see rotations/_kernels.c).", -1,
    methods,
};

PyMODINIT_FUNC PyInit__kernels(void)
{
    return PyModule_Create(&module);
}
