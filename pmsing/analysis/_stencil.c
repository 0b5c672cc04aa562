/* The interpolant's stencils and stencil sums (pmsing/path_dynamics/interpolation.py), compiled.
 *
 * stencil_weights: per query point, the four nodes of its piece around it and their Lagrange weights
 *
 *     w_j = prod_{m != j, m = 0..3 in order} (x - x_m) / (x_j - x_m)
 *
 * each factor one subtraction, one division and one product in numpy's order, for pieces of four
 * nodes or more with distinct s (the caller's numpy code handles the others).
 *
 * out[k, c] = ((w[k,0] t[n[k,0], c] + w[k,1] t[n[k,1], c]) + w[k,2] t[n[k,2], c]) + w[k,3] t[n[k,3], c]
 *
 * the very operations, in the very order, of the numpy fallback (a product per term, then the sums
 * left to right), compiled with -ffp-contract=off so that no multiply-add is fused: the same bits.
 */
#include "_buffers.h"

static PyObject *stencil_sum(PyObject *self, PyObject *args)
{
    PyObject *w_obj, *n_obj, *t_obj, *o_obj;
    Py_ssize_t columns;
    if (!PyArg_ParseTuple(args, "OOOOn", &w_obj, &n_obj, &t_obj, &o_obj, &columns))
        return NULL;
    Py_buffer views[4];
    PyObject *const objects[4] = {w_obj, n_obj, t_obj, o_obj};
    const char *const formats[4] = {"d", "l", "d", "d"}, *const names[4] = {"weights", "nodes", "table", "out"};
    if (get_buffers(objects, views, formats, names, 4, 3) < 0)
        return NULL;
    Py_buffer w = views[0], n = views[1], t = views[2], o = views[3];
    PyObject *result = NULL;
    Py_ssize_t count = w.len / (Py_ssize_t)(4 * sizeof(double));
    Py_ssize_t rows = columns > 0 ? t.len / (Py_ssize_t)(columns * sizeof(double)) : 0;
    if (columns <= 0 || w.len != count * 4 * (Py_ssize_t)sizeof(double) || n.len != count * 4 * (Py_ssize_t)sizeof(long)
        || t.len != rows * columns * (Py_ssize_t)sizeof(double) || o.len != count * columns * (Py_ssize_t)sizeof(double)) {
        PyErr_SetString(PyExc_ValueError, "stencil_sum: weights and nodes (K, 4), table (N, C), out (K, C) expected");
        goto done;
    }
    const double *wv = (const double *)w.buf, *tv = (const double *)t.buf;
    const long *nv = (const long *)n.buf;
    double *ov = (double *)o.buf;
    for (Py_ssize_t k = 0; k < 4 * count; k++) {
        if (nv[k] < 0 || nv[k] >= rows) {
            PyErr_SetString(PyExc_IndexError, "stencil_sum: a node index outside the table");
            goto done;
        }
    }
    for (Py_ssize_t k = 0; k < count; k++) {
        const double w0 = wv[4 * k], w1 = wv[4 * k + 1], w2 = wv[4 * k + 2], w3 = wv[4 * k + 3];
        const double *t0 = tv + nv[4 * k] * columns, *t1 = tv + nv[4 * k + 1] * columns;
        const double *t2 = tv + nv[4 * k + 2] * columns, *t3 = tv + nv[4 * k + 3] * columns;
        double *row = ov + k * columns;
        for (Py_ssize_t c = 0; c < columns; c++) {
            double value = w0 * t0[c];
            value = value + w1 * t1[c];
            value = value + w2 * t2[c];
            row[c] = value + w3 * t3[c];
        }
    }
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release_buffers(views, 4);
    return result;
}

/* numpy's searchsorted(s[lo..hi], x, side="right"): how many nodes are <= x (a nan x: all of them,
 * as numpy sorts nan last). */
static Py_ssize_t count_not_above(const double *s, Py_ssize_t lo, Py_ssize_t hi, double x)
{
    if (x != x)
        return hi - lo + 1;
    Py_ssize_t a = lo, b = hi + 1; /* answer in [a, b] */
    while (a < b) {
        Py_ssize_t m = a + (b - a) / 2;
        if (x < s[m])
            b = m;
        else
            a = m + 1;
    }
    return a - lo;
}

static PyObject *stencil_weights(PyObject *self, PyObject *args)
{
    PyObject *p_obj, *f_obj, *l_obj, *s_obj, *n_obj, *w_obj;
    if (!PyArg_ParseTuple(args, "OOOOOO", &p_obj, &f_obj, &l_obj, &s_obj, &n_obj, &w_obj))
        return NULL;
    Py_buffer views[6];
    PyObject *const objects[6] = {p_obj, f_obj, l_obj, s_obj, n_obj, w_obj};
    const char *const formats[6] = {"d", "l", "l", "d", "l", "d"};
    const char *const names[6] = {"points", "first", "last", "s", "nodes", "weights"};
    if (get_buffers(objects, views, formats, names, 6, 4) < 0)
        return NULL;
    Py_buffer p = views[0], f = views[1], l = views[2], s = views[3], n = views[4], w = views[5];
    PyObject *result = NULL;
    Py_ssize_t count = p.len / (Py_ssize_t)sizeof(double), nodes_total = s.len / (Py_ssize_t)sizeof(double);
    if (f.len != count * (Py_ssize_t)sizeof(long) || l.len != f.len || n.len != 4 * f.len
        || w.len != 4 * p.len) {
        PyErr_SetString(PyExc_ValueError,
                        "stencil_weights: points, first, last (K,), s (N,), nodes and weights (K, 4) expected");
        goto done;
    }
    const double *pv = (const double *)p.buf, *sv = (const double *)s.buf;
    const long *fv = (const long *)f.buf, *lv = (const long *)l.buf;
    long *nv = (long *)n.buf;
    double *wv = (double *)w.buf;
    for (Py_ssize_t k = 0; k < count; k++) {
        if (fv[k] < 0 || lv[k] >= nodes_total || lv[k] - fv[k] < 3) {
            PyErr_SetString(PyExc_ValueError, "stencil_weights: a piece of fewer than four nodes or outside s");
            goto done;
        }
    }
    for (Py_ssize_t k = 0; k < count; k++) {
        const double x = pv[k];
        const long first = fv[k], last = lv[k];
        long index = first + (long)count_not_above(sv, first, last, x) - 1;
        long start = index - 1; /* clip(index - 1, first, max(last - 3, first)) */
        if (start < first)
            start = first;
        if (start > last - 3)
            start = last - 3;
        double xs[4], offsets[4];
        for (int j = 0; j < 4; j++) {
            nv[4 * k + j] = start + j;
            xs[j] = sv[start + j];
            offsets[j] = x - xs[j];
        }
        for (int j = 0; j < 4; j++) {
            double weight = 1.0;
            for (int m = 0; m < 4; m++)
                if (m != j)
                    weight = weight * (offsets[m] / (xs[j] - xs[m]));
            wv[4 * k + j] = weight;
        }
    }
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release_buffers(views, 6);
    return result;
}

static PyMethodDef methods[] = {
    {"stencil_weights", stencil_weights, METH_VARARGS,
     "stencil_weights(points, first, last, s, nodes, weights) -> None\n\n"
     "For each point (float64, K) on a piece of nodes s[first[k]..last[k]] (int64; four or more nodes,\n"
     "distinct s): its four stencil nodes (int64 (K, 4), written) and Lagrange weights (float64 (K, 4),\n"
     "written), as CoefficientInterpolant._stencils computes them in numpy."},
    {"stencil_sum", stencil_sum, METH_VARARGS,
     "stencil_sum(weights, nodes, table, out, columns) -> None\n\n"
     "out[k] = ((w[k,0] t[n[k,0]] + w[k,1] t[n[k,1]]) + w[k,2] t[n[k,2]]) + w[k,3] t[n[k,3]] for the\n"
     "contiguous float64 weights (K, 4), int64 nodes (K, 4), table (N, columns) and out (K, columns)."},
    {NULL, NULL, 0, NULL}};

PMSING_MODULE(_stencil, "Compiled stencils and stencil sums of the coefficient interpolant (see interpolation.py).", methods)
