/* The trajectories' cubic Hermite pieces at many points, and their timing quadrature
 * (pmsing/trajectory/profile.py), compiled: the piece of _cubic.h (the Python code's operations in
 * order, so the same bits) at each query, and the quadrature's sums in the order of its points. */
#include <math.h>

#include "_buffers.h"
#include "_cubic.h"

/* hermite(S, W, U, k, points, w_out, u_out, tolerance) -> first index with w below -tolerance (1 +
 * max(w0, w1)), or -1. With tolerance >= 0 every w is clipped at 0 (+0.0 for a w <= 0, nan kept);
 * with tolerance < 0 neither the test nor the clip. */
static PyObject *hermite(PyObject *self, PyObject *args)
{
    PyObject *objects[7];
    double tolerance;
    if (!PyArg_ParseTuple(args, "OOOOOOOd", &objects[0], &objects[1], &objects[2], &objects[3], &objects[4],
                          &objects[5], &objects[6], &tolerance))
        return NULL;
    Py_buffer views[7];
    const char *const formats[7] = {"d", "d", "d", "l", "d", "d", "d"};
    const char *const names[7] = {"S", "W", "U", "k", "points", "w_out", "u_out"};
    if (get_buffers(objects, views, formats, names, 7, 5) < 0)
        return NULL;
    PyObject *result = NULL;
    const Py_ssize_t nodes = views[0].len / (Py_ssize_t)sizeof(double);
    const Py_ssize_t count = views[4].len / (Py_ssize_t)sizeof(double);
    if (views[1].len != views[0].len || views[2].len != views[0].len || views[3].len != count * (Py_ssize_t)sizeof(long)
        || views[5].len != views[4].len || views[6].len != views[4].len) {
        PyErr_SetString(PyExc_ValueError, "hermite: S, W, U (N,) and k, points, w_out, u_out (M,) expected");
        goto done;
    }
    const double *S = views[0].buf, *W = views[1].buf, *U = views[2].buf, *p = views[4].buf;
    const long *k = views[3].buf;
    double *w_out = views[5].buf, *u_out = views[6].buf;
    for (Py_ssize_t i = 0; i < count; i++) {
        if (k[i] < 0 || k[i] + 1 >= nodes) {
            PyErr_SetString(PyExc_IndexError, "hermite: an interval index outside the nodes");
            goto done;
        }
    }
    Py_ssize_t first_bad = -1;
    for (Py_ssize_t i = 0; i < count; i++) {
        const long j = k[i];
        double w, u;
        hermite_cubic(S[j], S[j + 1], W[j], W[j + 1], U[j], U[j + 1], p[i], &w, &u);
        if (tolerance >= 0.0) {
            const double high = W[j] >= W[j + 1] ? W[j] : W[j + 1];
            if (first_bad < 0 && w < -tolerance * (1.0 + high))
                first_bad = i;
            if (w <= 0.0)
                w = 0.0;
        }
        w_out[i] = w;
        u_out[i] = u;
    }
    result = PyLong_FromSsize_t(first_bad);
done:
    release_buffers(views, 7);
    return result;
}

/* interval_times(S, W, U, k, offsets, factors, weights, tolerance, dt) -> (first negative, first
 * non-finite) positions in k, or -1 each. Per interval j = k[i] of length h and quadrature point p:
 * s_p = s0 + (0.5 h) offsets[p], w_p from the cubic (clipped at 0), f_p = ((0.5 h) factors[p]) /
 * sqrt(w_p), dt[i] = (pi / 2) sum_p f_p weights[p], summed in the order of p. The interval is
 * negative when some w_p < -tolerance (1 + max(w0, w1)); non-finite when some f_p is. */
static PyObject *interval_times(PyObject *self, PyObject *args)
{
    PyObject *objects[8];
    double tolerance;
    if (!PyArg_ParseTuple(args, "OOOOOOOdO", &objects[0], &objects[1], &objects[2], &objects[3], &objects[4],
                          &objects[5], &objects[6], &tolerance, &objects[7]))
        return NULL;
    Py_buffer views[8];
    const char *const formats[8] = {"d", "d", "d", "l", "d", "d", "d", "d"};
    const char *const names[8] = {"S", "W", "U", "k", "offsets", "factors", "weights", "dt"};
    if (get_buffers(objects, views, formats, names, 8, 7) < 0)
        return NULL;
    PyObject *result = NULL;
    const Py_ssize_t nodes = views[0].len / (Py_ssize_t)sizeof(double);
    const Py_ssize_t count = views[3].len / (Py_ssize_t)sizeof(long);
    const Py_ssize_t points = views[4].len / (Py_ssize_t)sizeof(double);
    if (views[1].len != views[0].len || views[2].len != views[0].len || views[5].len != views[4].len
        || views[6].len != views[4].len || views[7].len != count * (Py_ssize_t)sizeof(double)) {
        PyErr_SetString(PyExc_ValueError,
                        "interval_times: S, W, U (N,), k and dt (M,), offsets, factors, weights (P,) expected");
        goto done;
    }
    const double *S = views[0].buf, *W = views[1].buf, *U = views[2].buf;
    const double *offsets = views[4].buf, *factors = views[5].buf, *weights = views[6].buf;
    const long *k = views[3].buf;
    double *dt = views[7].buf;
    for (Py_ssize_t i = 0; i < count; i++) {
        if (k[i] < 0 || k[i] + 1 >= nodes) {
            PyErr_SetString(PyExc_IndexError, "interval_times: an interval index outside the nodes");
            goto done;
        }
    }
    Py_ssize_t negative = -1, infinite = -1;
    for (Py_ssize_t i = 0; i < count; i++) {
        const long j = k[i];
        const double s0 = S[j], s1 = S[j + 1], w0 = W[j], w1 = W[j + 1], u0 = U[j], u1 = U[j + 1];
        const double half = 0.5 * (s1 - s0);
        const double scale = tolerance * (1.0 + (w0 >= w1 ? w0 : w1));
        double sum = 0.0;
        int low = 0, finite = 1;
        for (Py_ssize_t q = 0; q < points; q++) {
            double w;
            hermite_cubic(s0, s1, w0, w1, u0, u1, s0 + half * offsets[q], &w, NULL);
            if (w < -scale)
                low = 1;
            const double f = half * factors[q] / sqrt(w <= 0.0 ? 0.0 : w);
            if (!isfinite(f))
                finite = 0;
            sum = q == 0 ? f * weights[0] : sum + f * weights[q];
        }
        if (low && negative < 0)
            negative = i;
        if (!finite && infinite < 0)
            infinite = i;
        dt[i] = 0.5 * M_PI * sum;
    }
    result = Py_BuildValue("(nn)", negative, infinite);
done:
    release_buffers(views, 8);
    return result;
}

static PyMethodDef methods[] = {
    {"hermite", hermite, METH_VARARGS,
     "hermite(S, W, U, k, points, w_out, u_out, tolerance) -> int\n\n"
     "w and u = w'/2 of the cubic Hermite piece k[i] (nodes S, W = sdot^2, U = sddot; float64 (N,)) at\n"
     "points[i] (k int64, points, w_out, u_out float64 (M,)), as profile.py's float code computes them;\n"
     "with tolerance >= 0 w is clipped at 0 and the first i with w < -tolerance (1 + max(w0, w1)) is\n"
     "returned (-1: none)."},
    {"interval_times", interval_times, METH_VARARGS,
     "interval_times(S, W, U, k, offsets, factors, weights, tolerance, dt) -> (negative, infinite)\n\n"
     "The timing quadrature of every interval k[i] (PhaseTrajectory._times) into dt (float64 (M,)); the\n"
     "first positions with a negative w or a non-finite integrand (-1: none)."},
    {NULL, NULL, 0, NULL}};

PMSING_MODULE(_hermite, "Compiled cubic Hermite pieces and timing quadrature of trajectories (see profile.py).",
              methods)
