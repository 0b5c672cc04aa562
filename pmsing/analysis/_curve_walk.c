/* Ordinary Heun steps of a boundary curve (pmsing.analysis.boundary_curves._integrate), compiled.
 *
 * A boundary curve spends almost all its steps away from any event: the feasible s̈ interval at the
 * node is non-empty, the next node exists, and the corrected w stays between the velocity limit
 * curves. walk() takes exactly those steps, with exactly the Python loop's floating-point operations
 * in the same order (SddotTable's query; Heun's predictor and corrector), and returns at the first
 * step that is not ordinary, which the Python loop then takes itself from the same state. The
 * results are therefore bit for bit those of the pure-Python loop (the tests compare both; build with
 * -ffp-contract=off so that no multiply-add is fused).
 *
 * Rows per node (SddotTable.native_layout): entries (q, β, α, γ) sorted α > 0, α < 0, α = 0, with
 * counts per class; γ (the √w term) is used only at nodes flagged exact.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#include "_buffers.h"

typedef struct {
    const double *E;      /* (rows, 4): q, beta, alpha, gamma */
    const int *offset;    /* first row of each node */
    const int *counts;    /* (nodes, 3): alpha > 0, alpha < 0, alpha = 0 */
    const signed char *exact;
    double slack_factor;  /* FEASIBILITY_SLACK */
} Table;

/* SddotTable.__call__ / _exact_query: [s̈_min, s̈_max] at node k and w (NaN, NaN when none). */
static void query(const Table *t, Py_ssize_t k, double w, double *lo, double *hi)
{
    const double *r = t->E + 4 * (Py_ssize_t)t->offset[k];
    const int n_pos = t->counts[3 * k], n_neg = t->counts[3 * k + 1], n_zero = t->counts[3 * k + 2];
    const int exact = t->exact[k] != 0;
    const double root = exact ? sqrt(w < 0.0 ? 0.0 : w) : 0.0; /* max(w, 0.0) */
    const double slack = t->slack_factor * (1.0 + fabs(w));
    double upper = INFINITY, lower = -INFINITY;
    int i;
    for (i = n_pos + n_neg; i < n_pos + n_neg + n_zero; i++) {
        const double *e = r + 4 * i;
        const double rhs = exact ? (e[0] - e[3] * root) - e[1] * w : e[0] - e[1] * w;
        if (rhs < -slack) {
            *lo = NAN;
            *hi = NAN;
            return;
        }
    }
    for (i = 0; i < n_pos; i++) { /* Python's min(): the first value, replaced by any smaller one */
        const double *e = r + 4 * i;
        const double v = (exact ? (e[0] - e[3] * root) - e[1] * w : e[0] - e[1] * w) / e[2];
        if (i == 0 || v < upper)
            upper = v;
    }
    for (i = n_pos; i < n_pos + n_neg; i++) { /* max() */
        const double *e = r + 4 * i;
        const double v = (exact ? (e[0] - e[3] * root) - e[1] * w : e[0] - e[1] * w) / e[2];
        if (i == n_pos || v > lower)
            lower = v;
    }
    /* _interval(lower, upper, slack) */
    if (lower > upper) {
        if (lower - upper <= slack * (1.0 + fabs(upper))) {
            const double middle = 0.5 * (lower + upper);
            *lo = middle;
            *hi = middle;
        } else {
            *lo = NAN;
            *hi = NAN;
        }
        return;
    }
    *lo = lower;
    *hi = upper;
}

/* The table's four buffers (SddotTable.native_layout: entries, offset, counts, exact) into views[0..3]
 * and t, checked once: offset and counts sized for the n nodes of exact, every node's rows inside the
 * entries. On failure a ValueError naming the caller, the views released, -1. */
static int open_table(PyObject *const *objects, Py_buffer *views, double slack_factor, Table *t, Py_ssize_t *n,
                      const char *caller)
{
    const char *const formats[4] = {"d", "i", "i", "b"};
    const char *const names[4] = {"entries", "offset", "counts", "exact"};
    if (get_buffers(objects, views, formats, names, 4, 4) < 0)
        return -1;
    const Py_ssize_t nodes = views[3].len, rows = views[0].len / 32;
    t->E = (const double *)views[0].buf;
    t->offset = (const int *)views[1].buf;
    t->counts = (const int *)views[2].buf;
    t->exact = (const signed char *)views[3].buf;
    t->slack_factor = slack_factor;
    int ok = views[1].len / (Py_ssize_t)sizeof(int) == nodes && views[2].len / (Py_ssize_t)sizeof(int) == 3 * nodes;
    for (Py_ssize_t j = 0; ok && j < nodes; j++) {
        const int *c = t->counts + 3 * j;
        ok = t->offset[j] >= 0 && c[0] >= 0 && c[1] >= 0 && c[2] >= 0
             && (Py_ssize_t)t->offset[j] + c[0] + c[1] + c[2] <= rows;
    }
    if (!ok) {
        PyErr_Format(PyExc_ValueError, "%s: inconsistent table (sizes, or a node's rows outside the entries)", caller);
        release_buffers(views, 4);
        return -1;
    }
    *n = nodes;
    return 0;
}

static int append_float(PyObject *list, double value)
{
    PyObject *item = PyFloat_FromDouble(value);
    int status;
    if (item == NULL)
        return -1;
    status = PyList_Append(list, item);
    Py_DECREF(item);
    return status;
}

static PyObject *walk(PyObject *self, PyObject *args)
{
    PyObject *objects[7];
    PyObject *out_s, *out_w, *out_key, *out_u;
    Py_ssize_t k, steps, min_steps;
    double w, slack_factor, crossing_tolerance;
    int direction, side;
    Py_buffer views[7];
    int failed = 0;
    Table t;
    const double *S, *W_lo, *W_hi;
    Py_ssize_t n;
    (void)self;

    if (!PyArg_ParseTuple(args, "OOOOOOOndnniiddO!O!O!O!", &objects[0], &objects[1], &objects[2], &objects[3],
                          &objects[4], &objects[5], &objects[6], &k, &w, &steps, &min_steps, &direction, &side,
                          &slack_factor, &crossing_tolerance, &PyList_Type, &out_s, &PyList_Type, &out_w, &PyList_Type,
                          &out_key, &PyList_Type, &out_u))
        return NULL;
    if (open_table(objects, views, slack_factor, &t, &n, "walk") < 0)
        return NULL;
    {
        const char *const formats[3] = {"d", "d", "d"};
        const char *const names[3] = {"s", "w_min", "w_max"};
        if (get_buffers(objects + 4, views + 4, formats, names, 3, 3) < 0) {
            release_buffers(views, 4);
            return NULL;
        }
    }
    if (views[4].len / 8 != n || views[5].len / 8 != n || views[6].len / 8 != n || k < 0 || k >= n
        || (direction != 1 && direction != -1) || (side != 0 && side != 1)) {
        PyErr_SetString(PyExc_ValueError, "walk: inconsistent table, nodes or state");
        goto done;
    }
    S = (const double *)views[4].buf;
    W_lo = (const double *)views[5].buf;
    W_hi = (const double *)views[6].buf;

    /* The loop of _integrate, for ordinary steps only (see the file's comment). */
    while (steps >= min_steps) {
        double lo, hi, u, h, w_pred, w_new, tol;
        Py_ssize_t k_next;
        if (isnan(W_hi[k]))
            break;
        query(&t, k, w, &lo, &hi);
        if (isnan(lo))
            break;
        u = side ? hi : lo;
        k_next = k + direction;
        if (k_next < 0 || k_next >= n)
            break;
        h = S[k_next] - S[k];
        w_pred = w + 2.0 * h * u;
        w_new = w_pred;
        if (w_pred >= 0 && !isnan(W_hi[k_next])) {
            double c_lo, c_hi;
            query(&t, k_next, w_pred, &c_lo, &c_hi);
            if (!isnan(c_lo))
                w_new = w + h * (u + (side ? c_hi : c_lo));
        }
        if (w_new < 0.0 || isnan(W_hi[k_next]))
            break;
        tol = crossing_tolerance * (1.0 + W_hi[k_next]);
        if (w_new > W_hi[k_next] + tol)
            break;
        if (W_lo[k_next] > 0 && w_new < W_lo[k_next] - tol)
            break;
        if (append_float(out_s, S[k]) < 0 || append_float(out_w, w) < 0 || append_float(out_key, (double)k) < 0
            || append_float(out_u, u) < 0) {
            failed = 1;
            break;
        }
        k = k_next;
        w = w_new;
        steps += 1;
    }
    if (!failed) {
        release_buffers(views, 7);
        return Py_BuildValue("ndn", k, w, steps);
    }
done:
    release_buffers(views, 7);
    return NULL;
}

/* interval(entries, offset, counts, exact, k, w, slack) -> (lo, hi): one query (for the tests). */
static PyObject *interval(PyObject *self, PyObject *args)
{
    PyObject *objects[4];
    Py_buffer views[4];
    Py_ssize_t k, n;
    double w, slack_factor, lo = NAN, hi = NAN;
    Table t;
    (void)self;
    if (!PyArg_ParseTuple(args, "OOOOndd", &objects[0], &objects[1], &objects[2], &objects[3], &k, &w, &slack_factor))
        return NULL;
    if (open_table(objects, views, slack_factor, &t, &n, "interval") < 0)
        return NULL;
    const int ok = k >= 0 && k < n;
    if (!ok)
        PyErr_SetString(PyExc_ValueError, "interval: the node is not in the table");
    else
        query(&t, k, w, &lo, &hi);
    release_buffers(views, 4);
    return ok ? Py_BuildValue("dd", lo, hi) : NULL;
}

/* intervals(entries, offset, counts, exact, nodes, w, slack, lower, upper) -> None: the query at every
 * (nodes[j], w[j]) into lower[j], upper[j] (SddotTable.many). */
static PyObject *intervals(PyObject *self, PyObject *args)
{
    PyObject *objects[8];
    Py_buffer views[8];
    Py_ssize_t n, count, j;
    double slack_factor;
    int ok;
    Table t;
    (void)self;
    if (!PyArg_ParseTuple(args, "OOOOOOdOO", &objects[0], &objects[1], &objects[2], &objects[3], &objects[4],
                          &objects[5], &slack_factor, &objects[6], &objects[7]))
        return NULL;
    if (open_table(objects, views, slack_factor, &t, &n, "intervals") < 0)
        return NULL;
    {
        const char *const formats[4] = {"l", "d", "d", "d"};
        const char *const names[4] = {"nodes", "w", "lower", "upper"};
        if (get_buffers(objects + 4, views + 4, formats, names, 4, 2) < 0) {
            release_buffers(views, 4);
            return NULL;
        }
    }
    count = views[4].len / (Py_ssize_t)sizeof(long);
    const long *nodes = (const long *)views[4].buf;
    const double *w = (const double *)views[5].buf;
    double *lower = (double *)views[6].buf, *upper = (double *)views[7].buf;
    ok = views[5].len / 8 == count && views[6].len / 8 == count && views[7].len / 8 == count;
    for (j = 0; ok && j < count; j++)
        ok = nodes[j] >= 0 && nodes[j] < n;
    if (!ok)
        PyErr_SetString(PyExc_ValueError, "intervals: nodes outside the table, or w, lower, upper of other sizes");
    else
        for (j = 0; j < count; j++)
            query(&t, (Py_ssize_t)nodes[j], w[j], &lower[j], &upper[j]);
    release_buffers(views, 8);
    if (!ok)
        return NULL;
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"intervals", intervals, METH_VARARGS,
     "intervals(entries, offset, counts, exact, nodes, w, slack, lower, upper) -> None: the query at every\n"
     "(nodes[j], w[j]) into lower[j], upper[j], as SddotTable.many."},
    {"interval", interval, METH_VARARGS,
     "interval(entries, offset, counts, exact, k, w, slack) -> (lo, hi): the feasible sddot interval at\n"
     "node k and w = sdot^2 (NaN, NaN when empty), as SddotTable's query."},
    {"walk", walk, METH_VARARGS,
     "walk(entries, offset, counts, exact, s, w_min, w_max, k, w, steps, min_steps, direction, side, slack,\n"
     "     crossing_tolerance, out_s, out_w, out_key, out_u) -> (k, w, steps)\n\n"
     "Take a boundary curve's ordinary Heun steps from node k at w = sdot^2, appending each node's\n"
     "(s, w, key, sddot) to the lists; stop before the first step that is not ordinary."},
    {NULL, NULL, 0, NULL}};

PMSING_MODULE(_curve_walk, "Compiled ordinary steps of boundary curves (see boundary_curves.py).", methods)
