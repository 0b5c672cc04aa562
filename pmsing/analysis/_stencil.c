/* The interpolant's stencil sums (pmsing/path_dynamics/interpolation.py), compiled.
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
    Py_buffer w, n, t, o;
    if (get_buffer(w_obj, &w, "d", sizeof(double), 0, "weights") < 0)
        return NULL;
    if (get_buffer(n_obj, &n, "l", sizeof(long), 0, "nodes") < 0) {
        PyBuffer_Release(&w);
        return NULL;
    }
    if (get_buffer(t_obj, &t, "d", sizeof(double), 0, "table") < 0) {
        PyBuffer_Release(&w);
        PyBuffer_Release(&n);
        return NULL;
    }
    if (get_buffer(o_obj, &o, "d", sizeof(double), 1, "out") < 0) {
        PyBuffer_Release(&w);
        PyBuffer_Release(&n);
        PyBuffer_Release(&t);
        return NULL;
    }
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
    PyBuffer_Release(&w);
    PyBuffer_Release(&n);
    PyBuffer_Release(&t);
    PyBuffer_Release(&o);
    return result;
}

static PyMethodDef methods[] = {
    {"stencil_sum", stencil_sum, METH_VARARGS,
     "stencil_sum(weights, nodes, table, out, columns) -> None\n\n"
     "out[k] = ((w[k,0] t[n[k,0]] + w[k,1] t[n[k,1]]) + w[k,2] t[n[k,2]]) + w[k,3] t[n[k,3]] for the\n"
     "contiguous float64 weights (K, 4), int64 nodes (K, 4), table (N, columns) and out (K, columns)."},
    {NULL, NULL, 0, NULL}};

PMSING_MODULE(_stencil, "Compiled stencil sums of the coefficient interpolant (see interpolation.py).", methods)
