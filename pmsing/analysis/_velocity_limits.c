/* The nodes' ṡ² limits [w_min, w_max] from their half-plane rows α u + β w ≤ q (Fourier–Motzkin on
 * u), the loop of pmsing.feasibility.canonical.w_intervals: per node the α = 0 rows (γ = β, δ = q) and
 * every pair of a row with α > tol and one with α < −tol (γ = α_i β_j − α_j β_i, δ = α_i q_j − α_j q_i,
 * each product rounded alone), the scale 1 + max |δ|, the flat rows' slack test, the ratios δ/γ and the
 * emptiness tests — numpy's operations on each value, in the same order. Minimum and maximum are exact
 * and propagate nan as numpy's do; which zero or which nan they return is left to the caller's
 * canonical form (+0.0, numpy's nan), as the numpy loop does for its own. */
#include "_buffers.h"

#include <math.h>

/* numpy's minimum / maximum: nan if either operand is nan. */
static double min_nan(double a, double b) { return (a != a || b != b) ? NAN : (b < a ? b : a); }
static double max_nan(double a, double b) { return (a != a || b != b) ? NAN : (b > a ? b : a); }

/* One candidate (γ, δ) of a part: the ratio into that part's minimum (γ > tol) or maximum (γ < −tol),
 * or the flat rows' slack test. */
static void candidate(double gamma, double delta, double tol, double limit, double *part_min, double *part_max,
                      int *bad)
{
    if (gamma > tol)
        *part_min = min_nan(*part_min, delta / gamma);
    else if (gamma < -tol)
        *part_max = max_nan(*part_max, delta / gamma);
    else if (delta < limit)
        *bad = 1;
}

static PyObject *w_limits(PyObject *self, PyObject *args)
{
    PyObject *a_obj, *b_obj, *q_obj, *n_obj, *o_obj;
    double tol, slack;
    if (!PyArg_ParseTuple(args, "OOOOOdd", &a_obj, &b_obj, &q_obj, &n_obj, &o_obj, &tol, &slack))
        return NULL;
    Py_buffer views[5];
    PyObject *const objects[5] = {a_obj, b_obj, q_obj, n_obj, o_obj};
    const char *const formats[5] = {"d", "d", "d", "l", "d"};
    const char *const names[5] = {"alpha", "beta", "q", "sizes", "out"};
    if (get_buffers(objects, views, formats, names, 5, 4) < 0)
        return NULL;
    Py_buffer a = views[0], b = views[1], q = views[2], n = views[3], o = views[4];
    PyObject *result = NULL;
    Py_ssize_t count = n.len / (Py_ssize_t)sizeof(long);
    Py_ssize_t width = count > 0 ? a.len / (Py_ssize_t)(count * sizeof(double)) : 0;
    if (a.len != count * width * (Py_ssize_t)sizeof(double) || b.len != a.len || q.len != a.len
        || o.len != count * 2 * (Py_ssize_t)sizeof(double)) {
        PyErr_SetString(PyExc_ValueError, "w_limits: alpha, beta, q (N, m), sizes (N), out (N, 2) expected");
        goto done;
    }
    const double *av = (const double *)a.buf, *bv = (const double *)b.buf, *qv = (const double *)q.buf;
    const long *sizes = (const long *)n.buf;
    double *out = (double *)o.buf;
    for (Py_ssize_t i = 0; i < count; i++) {
        if (sizes[i] < 0 || sizes[i] > width) {
            PyErr_SetString(PyExc_ValueError, "w_limits: a node's row count outside [0, m]");
            goto done;
        }
    }
    /* Each node's pairs (γ, δ), formed once: the scale needs all δ before the slack tests read it. */
    double *pairs = width > 0 ? PyMem_Malloc((size_t)(width * width) * 2 * sizeof(double)) : NULL;
    if (width > 0 && pairs == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    for (Py_ssize_t i = 0; i < count; i++) {
        const double *al = av + i * width, *be = bv + i * width, *qq = qv + i * width;
        const long m = sizes[i];
        /* The scale: 1 + the larger of max |δ| over the α = 0 rows and over the pairs (each from 0). */
        double scale_zero = 0.0, scale_pair = 0.0;
        Py_ssize_t n_pairs = 0;
        for (long k = 0; k < m; k++) {
            if (!(al[k] > tol) && !(al[k] < -tol))
                scale_zero = max_nan(scale_zero, fabs(qq[k]));
            if (!(al[k] > tol))
                continue;
            for (long j = 0; j < m; j++) {
                if (al[j] < -tol) {
                    const double delta = al[k] * qq[j] - al[j] * qq[k];
                    pairs[2 * n_pairs] = al[k] * be[j] - al[j] * be[k];
                    pairs[2 * n_pairs + 1] = delta;
                    n_pairs++;
                    scale_pair = max_nan(scale_pair, fabs(delta));
                }
            }
        }
        const double scale = 1.0 + max_nan(scale_zero, scale_pair);
        const double limit = -slack * scale;
        double w_max = INFINITY, w_min = -INFINITY;
        int bad = 0;
        /* The α = 0 rows, then the pairs: each part reduced alone, then combined (numpy's order). */
        double part_min = INFINITY, part_max = -INFINITY;
        for (long k = 0; k < m; k++) {
            if (!(al[k] > tol) && !(al[k] < -tol))
                candidate(be[k], qq[k], tol, limit, &part_min, &part_max, &bad);
        }
        w_max = min_nan(w_max, part_min);
        w_min = max_nan(w_min, part_max);
        part_min = INFINITY, part_max = -INFINITY;
        for (Py_ssize_t p = 0; p < n_pairs; p++)
            candidate(pairs[2 * p], pairs[2 * p + 1], tol, limit, &part_min, &part_max, &bad);
        w_max = min_nan(w_max, part_min);
        w_min = max_nan(w_min, part_max);
        if (w_min > w_max + slack * (1.0 + fabs(w_max)))
            bad = 1;
        if (w_max < -slack * (1.0 + fabs(w_max)))
            bad = 1; /* entirely below w = 0: empty */
        const double lower = max_nan(w_min, 0.0);
        out[2 * i] = bad ? NAN : lower;
        out[2 * i + 1] = bad ? NAN : max_nan(w_max, lower);
    }
    PyMem_Free(pairs);
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release_buffers(views, 5);
    return result;
}

static PyMethodDef methods[] = {
    {"w_limits", w_limits, METH_VARARGS,
     "w_limits(alpha, beta, q, sizes, out, tol, slack): each node's [w_min, w_max] into out (N, 2); node i "
     "uses its first sizes[i] rows of alpha, beta, q (N, m)."},
    {NULL, NULL, 0, NULL}};

PMSING_MODULE(_velocity_limits, "The nodes' ṡ² limits from their rows (canonical.w_intervals's loop).", methods)
