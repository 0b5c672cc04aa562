/* The self-check's force arithmetic at many samples (pmsing/trajectory/check.py), compiled.
 *
 * task_forces:      f[i, j] = (a[i, j] u[i] + c[i, j] w[i]) + g[i, j]          (2.5)
 * signed_violation: out[i]  = max over j in order of max(tau[i, j] - hi[j], lo[j] - tau[i, j])
 *
 * the operations of forces_from_arrays and signed_violation in their order, with numpy's maximum
 * (nan if either is nan, else the second operand unless the first is larger), compiled with
 * -ffp-contract=off so that no multiply-add is fused: the same bits as the numpy code.
 */
#include "_buffers.h"

static inline double numpy_maximum(double a, double b)
{
    if (a != a)
        return a;
    if (b != b)
        return b;
    return a > b ? a : b;
}

/* task_forces(a, c, g, u, w, f) -> None: a, c, g, f (N, M) and u, w (N,), float64. */
static PyObject *task_forces(PyObject *self, PyObject *args)
{
    PyObject *objects[6];
    if (!PyArg_ParseTuple(args, "OOOOOO", &objects[0], &objects[1], &objects[2], &objects[3], &objects[4], &objects[5]))
        return NULL;
    Py_buffer views[6];
    const char *const formats[6] = {"d", "d", "d", "d", "d", "d"};
    const char *const names[6] = {"a", "c", "g", "u", "w", "f"};
    if (get_buffers(objects, views, formats, names, 6, 5) < 0)
        return NULL;
    PyObject *result = NULL;
    const Py_ssize_t rows = views[3].len / (Py_ssize_t)sizeof(double);
    const Py_ssize_t columns = rows > 0 ? views[0].len / (rows * (Py_ssize_t)sizeof(double)) : 0;
    if (rows <= 0 || views[4].len != views[3].len || views[0].len != rows * columns * (Py_ssize_t)sizeof(double)
        || views[1].len != views[0].len || views[2].len != views[0].len || views[5].len != views[0].len) {
        PyErr_SetString(PyExc_ValueError, "task_forces: a, c, g, f (N, M) and u, w (N,) with N >= 1 expected");
        goto done;
    }
    const double *a = views[0].buf, *c = views[1].buf, *g = views[2].buf, *u = views[3].buf, *w = views[4].buf;
    double *f = views[5].buf;
    for (Py_ssize_t i = 0; i < rows; i++) {
        const double ui = u[i], wi = w[i];
        for (Py_ssize_t j = i * columns; j < (i + 1) * columns; j++)
            f[j] = a[j] * ui + c[j] * wi + g[j];
    }
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release_buffers(views, 6);
    return result;
}

/* signed_violation(tau, lo, hi, out) -> None: tau (N, M), lo, hi (M,), out (N,), float64. */
static PyObject *signed_violation(PyObject *self, PyObject *args)
{
    PyObject *objects[4];
    if (!PyArg_ParseTuple(args, "OOOO", &objects[0], &objects[1], &objects[2], &objects[3]))
        return NULL;
    Py_buffer views[4];
    const char *const formats[4] = {"d", "d", "d", "d"};
    const char *const names[4] = {"tau", "lo", "hi", "out"};
    if (get_buffers(objects, views, formats, names, 4, 3) < 0)
        return NULL;
    PyObject *result = NULL;
    const Py_ssize_t columns = views[1].len / (Py_ssize_t)sizeof(double);
    const Py_ssize_t rows = views[3].len / (Py_ssize_t)sizeof(double);
    if (columns <= 0 || views[2].len != views[1].len || views[0].len != rows * columns * (Py_ssize_t)sizeof(double)) {
        PyErr_SetString(PyExc_ValueError, "signed_violation: tau (N, M), lo and hi (M,) with M >= 1, out (N,) expected");
        goto done;
    }
    const double *tau = views[0].buf, *lo = views[1].buf, *hi = views[2].buf;
    double *out = views[3].buf;
    for (Py_ssize_t i = 0; i < rows; i++) {
        const double *row = tau + i * columns;
        double worst = numpy_maximum(row[0] - hi[0], lo[0] - row[0]);
        for (Py_ssize_t j = 1; j < columns; j++)
            worst = numpy_maximum(worst, numpy_maximum(row[j] - hi[j], lo[j] - row[j]));
        out[i] = worst;
    }
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release_buffers(views, 4);
    return result;
}

static PyMethodDef methods[] = {
    {"task_forces", task_forces, METH_VARARGS,
     "task_forces(a, c, g, u, w, f) -> None\n\n"
     "f = (a u + c w) + g row by row (a, c, g, f float64 (N, M); u, w float64 (N,)), as\n"
     "check.forces_from_arrays computes it in numpy."},
    {"signed_violation", signed_violation, METH_VARARGS,
     "signed_violation(tau, lo, hi, out) -> None\n\n"
     "out[i] = max over j of max(tau[i, j] - hi[j], lo[j] - tau[i, j]) with numpy's maximum (tau float64\n"
     "(N, M); lo, hi (M,); out (N,)), as check.signed_violation computes it."},
    {NULL, NULL, 0, NULL}};

PMSING_MODULE(_forces, "Compiled force arithmetic of the planner's self-check (see check.py).", methods)
