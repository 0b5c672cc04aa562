/* The controllable-set recursion (pmsing.analysis.reachability.controllable_sets), compiled.
 *
 * Per node, from the end backwards, two Fourier–Motzkin w-ranges of a handful of rows
 * (canonical.normalised_rows then canonical.w_range with clamp) — exactly the Python functions'
 * floating-point operations in the same order, so the sets are bit for bit the Python loop's (the
 * tests compare both; built with -ffp-contract=off). Where a combination gives NaN (an infinite
 * right-hand side) w_range hands the rows to numpy's w_interval; recurse() stops before such a node
 * and the Python loop takes it.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "_buffers.h"

typedef struct {
    double coefficient_tolerance, slack;
} Tolerances;

/* normalised_rows then w_range(clamp=True) on m rows; returns 0, or 1 when a delta is NaN (the
 * caller falls back to Python). gam/del: scratch of at least m + (m/2 + 1)^2 entries. */
static int w_range(const double *alpha, const double *beta, const double *q, int m, const Tolerances *t,
                   double *gam, double *del, int *pos, int *neg, double *a_n, double *b_n, double *q_n,
                   double *lo, double *hi)
{
    const double tol = t->coefficient_tolerance;
    int i, j, n_pos = 0, n_neg = 0, count = 0;
    double largest = 0.0, scale, w_max = INFINITY, w_min = -INFINITY, limit, lower;
    for (i = 0; i < m; i++) { /* normalised_rows */
        double norm = sqrt(alpha[i] * alpha[i] + beta[i] * beta[i]);
        if (!(norm > tol))
            norm = 1.0;
        a_n[i] = alpha[i] / norm;
        b_n[i] = beta[i] / norm;
        q_n[i] = q[i] / norm;
    }
    for (i = 0; i < m; i++) {
        if (a_n[i] > tol)
            pos[n_pos++] = i;
        else if (a_n[i] < -tol)
            neg[n_neg++] = i;
        else {
            gam[count] = b_n[i];
            del[count] = q_n[i];
            count++;
        }
    }
    if (n_pos && n_neg) {
        for (i = 0; i < n_pos; i++) {
            const double ai = a_n[pos[i]], bi = b_n[pos[i]], qi = q_n[pos[i]];
            for (j = 0; j < n_neg; j++) {
                const double aj = a_n[neg[j]], bj = b_n[neg[j]], qj = q_n[neg[j]];
                gam[count] = ai * bj - aj * bi;
                del[count] = ai * qj - aj * qi;
                count++;
            }
        }
    }
    for (i = 0; i < count; i++) {
        double magnitude;
        if (isnan(del[i]))
            return 1;
        magnitude = fabs(del[i]);
        if (magnitude > largest)
            largest = magnitude;
    }
    scale = 1.0 + largest;
    limit = -t->slack * scale;
    for (i = 0; i < count; i++) {
        const double g = gam[i], d = del[i];
        if (g > tol) {
            const double ratio = d / g;
            if (ratio < w_max)
                w_max = ratio;
        } else if (g < -tol) {
            const double ratio = d / g;
            if (ratio > w_min)
                w_min = ratio;
        } else if (d < limit) {
            *lo = NAN;
            *hi = NAN;
            return 0;
        }
    }
    if (w_min > w_max + t->slack * (1.0 + fabs(w_max)) || w_max < -t->slack * (1.0 + fabs(w_max))) {
        *lo = NAN;
        *hi = NAN;
        return 0;
    }
    lower = (0.0 > w_min) ? 0.0 : w_min;    /* max(w_min, 0.0) */
    *lo = lower;
    *hi = (lower > w_max) ? lower : w_max;  /* max(w_max, lower) */
    return 0;
}

/* recurse(P, q, offset, s, admissible, i, lo_next, hi_next, out_lo, out_hi, coefficient_tolerance, slack)
 *   -> (i, lo_next, hi_next, status)
 * Nodes i, i − 1, …: status 0 = done (i = −1), 1 = the Python loop breaks here (as it would), 2 = node i
 * needs the Python loop (a NaN combination). */
static PyObject *recurse(PyObject *self, PyObject *args)
{
    PyObject *objects[7];
    Py_buffer views[7];
    const char *formats[7] = {"d", "d", "i", "d", "b", "d", "d"};
    const Py_ssize_t sizes[7] = {8, 8, sizeof(int), 8, 1, 8, 8};
    const int writable[7] = {0, 0, 0, 0, 0, 1, 1};
    const char *names[7] = {"P", "q", "offset", "s", "admissible", "out_lo", "out_hi"};
    Py_ssize_t i, n, rows;
    double lo_next, hi_next;
    Tolerances t;
    int held, status = 0, max_m = 0, failed = 0;
    double *scratch = NULL;
    int *index = NULL;
    PyObject *result = NULL;
    (void)self;
    if (!PyArg_ParseTuple(args, "OOOOOnddOOdd", &objects[0], &objects[1], &objects[2], &objects[3], &objects[4], &i,
                          &lo_next, &hi_next, &objects[5], &objects[6], &t.coefficient_tolerance, &t.slack))
        return NULL;
    for (held = 0; held < 7; held++)
        if (get_buffer(objects[held], &views[held], formats[held], sizes[held], writable[held], names[held]) < 0)
            break;
    if (held < 7)
        goto done;
    {
        const double *P = (const double *)views[0].buf, *q = (const double *)views[1].buf;
        const int *offset = (const int *)views[2].buf;
        const double *S = (const double *)views[3].buf;
        const signed char *admissible = (const signed char *)views[4].buf;
        double *out_lo = (double *)views[5].buf, *out_hi = (double *)views[6].buf;
        Py_ssize_t k;
        n = views[3].len / 8;
        rows = views[1].len / 8;
        if (views[0].len / 16 != rows || views[2].len / (Py_ssize_t)sizeof(int) != n + 1 || views[4].len != n
            || views[5].len / 8 != n || views[6].len / 8 != n || i >= n - 1 || i < -1 || offset[0] != 0
            || offset[n] != rows) {
            PyErr_SetString(PyExc_ValueError, "recurse: inconsistent rows, nodes or start");
            goto done;
        }
        for (k = 0; k < n; k++) {
            const int m = offset[k + 1] - offset[k];
            if (m < 0) {
                PyErr_SetString(PyExc_ValueError, "recurse: offsets decrease");
                goto done;
            }
            if (m > max_m)
                max_m = m;
        }
        max_m += 2;
        {
            const Py_ssize_t pairs = (Py_ssize_t)max_m + (Py_ssize_t)(max_m / 2 + 1) * (max_m / 2 + 1);
            scratch = (double *)malloc(sizeof(double) * (size_t)(6 * max_m + 2 * pairs));
            index = (int *)malloc(sizeof(int) * (size_t)(2 * max_m));
            if (scratch == NULL || index == NULL) {
                PyErr_NoMemory();
                goto done;
            }
            {
                double *alpha = scratch, *beta = alpha + max_m, *rhs = beta + max_m, *a_n = rhs + max_m,
                       *b_n = a_n + max_m, *q_n = b_n + max_m, *gam = q_n + max_m, *del = gam + pairs;
                int *pos = index, *neg = index + max_m;
                for (; i >= 0; i--) {
                    const Py_ssize_t first_next = offset[i + 1], m_next = offset[i + 2] - offset[i + 1];
                    const Py_ssize_t first = offset[i], m_here = offset[i + 1] - offset[i];
                    const double h = S[i + 1] - S[i];
                    double v_lo, v_hi, lo_i, hi_i;
                    if (!admissible[i]) {
                        status = 1;
                        break;
                    }
                    /* V_{i+1}: rows of node i + 1 and the band lo_next <= w <= hi_next, in (u', v) */
                    for (k = 0; k < m_next; k++) {
                        beta[k] = P[2 * (first_next + k) + 1];
                        alpha[k] = P[2 * (first_next + k)] + h * beta[k];
                        rhs[k] = q[first_next + k];
                    }
                    beta[m_next] = 1.0;
                    beta[m_next + 1] = -1.0;
                    alpha[m_next] = 0.0 + h * 1.0;
                    alpha[m_next + 1] = 0.0 + h * -1.0;
                    rhs[m_next] = hi_next;
                    rhs[m_next + 1] = -lo_next;
                    if (w_range(alpha, beta, rhs, (int)m_next + 2, &t, gam, del, pos, neg, a_n, b_n, q_n, &v_lo, &v_hi)) {
                        status = 2;
                        break;
                    }
                    if (isnan(v_lo)) {
                        status = 1;
                        break;
                    }
                    /* K_i: rows of node i and v_lo <= w + h u <= v_hi */
                    for (k = 0; k < m_here; k++) {
                        alpha[k] = P[2 * (first + k)];
                        beta[k] = P[2 * (first + k) + 1];
                        rhs[k] = q[first + k];
                    }
                    alpha[m_here] = h;
                    alpha[m_here + 1] = -h;
                    beta[m_here] = 1.0;
                    beta[m_here + 1] = -1.0;
                    rhs[m_here] = v_hi;
                    rhs[m_here + 1] = -v_lo;
                    if (w_range(alpha, beta, rhs, (int)m_here + 2, &t, gam, del, pos, neg, a_n, b_n, q_n, &lo_i, &hi_i)) {
                        status = 2;
                        break;
                    }
                    out_lo[i] = lo_i;
                    out_hi[i] = hi_i;
                    if (isnan(lo_i)) {
                        status = 1;
                        break;
                    }
                    lo_next = lo_i;
                    hi_next = hi_i;
                }
            }
        }
    }
    if (!failed)
        result = Py_BuildValue("nddi", i, lo_next, hi_next, status);
done:
    free(scratch);
    free(index);
    for (int j = 0; j < held; j++)
        PyBuffer_Release(&views[j]);
    return result;
}

static PyMethodDef methods[] = {
    {"recurse", recurse, METH_VARARGS,
     "recurse(P, q, offset, s, admissible, i, lo_next, hi_next, out_lo, out_hi, coefficient_tolerance, slack)\n"
     "    -> (i, lo_next, hi_next, status)\n\n"
     "The controllable sets K_i, i = i, i-1, ..., 0, written into out_lo/out_hi; status 0: done, 1: the\n"
     "recursion ends at node i (as the Python loop breaks), 2: node i needs the Python loop."},
    {NULL, NULL, 0, NULL}};

PMSING_MODULE(_controllable, "Compiled controllable-set recursion (see reachability.py).", methods)
