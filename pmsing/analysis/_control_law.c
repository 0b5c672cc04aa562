/* The modified controller's scalar steps for many states (pmsing.control.controllers.modified_law_batch,
 * the deviation predictor's lockstep loop), compiled: the reference's ṡ_r² and s̈_r at each state's s
 * (HermiteCurve.__call__: the bisection, the repeated-sample rules and the Hermite cubic of
 * trajectory/profile.py, _terms, _cubic_w and _cubic_slope) and Algorithm II's s̈ interval of each
 * state (controllers._algorithm_two, with Python's max()/min() of two floats: the first unless the second
 * is larger/smaller). The Python loops' floating-point operations in the same order (build with
 * -ffp-contract=off), so the same bits; the tests compare both. */
#include "_buffers.h"
#include "_cubic.h"

#include <math.h>

static Py_ssize_t bisect_right(const double *a, Py_ssize_t n, double x)
{
    Py_ssize_t lo = 0, hi = n;
    while (lo < hi) {
        Py_ssize_t mid = (lo + hi) / 2;
        if (x < a[mid])
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo;
}

static Py_ssize_t bisect_left(const double *a, Py_ssize_t n, double x)
{
    Py_ssize_t lo = 0, hi = n;
    while (lo < hi) {
        Py_ssize_t mid = (lo + hi) / 2;
        if (a[mid] < x)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* HermiteCurve.__call__(s, side) on samples ss, ws, us (n of them, sorted). */
static void curve_at(const double *ss, const double *ws, const double *us, Py_ssize_t n, double s, int side,
                     double *w_out, double *u_out)
{
    Py_ssize_t k;
    if (n == 1) {
        *w_out = ws[0];
        *u_out = us[0];
        return;
    }
    if (side < 0) {
        k = bisect_left(ss, n, s) - 1;
        k = k < 0 ? 0 : (k > n - 2 ? n - 2 : k);
    } else {
        k = bisect_right(ss, n, s) - 1;
        k = k < 0 ? 0 : (k > n - 2 ? n - 2 : k);
        while (k < n - 2 && ss[k + 1] == ss[k])
            k++;
    }
    while (k > 0 && ss[k + 1] == ss[k])
        k--;
    if (ss[k + 1] == ss[k]) {
        *w_out = ws[k];
        *u_out = us[k];
        return;
    }
    hermite_cubic(ss[k], ss[k + 1], ws[k], ws[k + 1], us[k], us[k + 1], s, w_out, u_out);
}

/* reference_at(s, w, u, points, side, w_out, u_out) -> None */
static PyObject *reference_at(PyObject *self, PyObject *args)
{
    PyObject *s_obj, *w_obj, *u_obj, *p_obj, *wo_obj, *uo_obj;
    int side;
    (void)self;
    if (!PyArg_ParseTuple(args, "OOOOiOO", &s_obj, &w_obj, &u_obj, &p_obj, &side, &wo_obj, &uo_obj))
        return NULL;
    Py_buffer views[6];
    PyObject *const objects[6] = {s_obj, w_obj, u_obj, p_obj, wo_obj, uo_obj};
    const char *const formats[6] = {"d", "d", "d", "d", "d", "d"};
    const char *const names[6] = {"s", "w", "u", "points", "w_out", "u_out"};
    if (get_buffers(objects, views, formats, names, 6, 4) < 0)
        return NULL;
    PyObject *result = NULL;
    const Py_ssize_t n = views[0].len / 8, count = views[3].len / 8;
    if (n < 1 || views[1].len != views[0].len || views[2].len != views[0].len || views[4].len != views[3].len
        || views[5].len != views[3].len) {
        PyErr_SetString(PyExc_ValueError, "reference_at: s, w, u (n >= 1) and points, w_out, u_out of one size expected");
        goto done;
    }
    const double *ss = (const double *)views[0].buf, *ws = (const double *)views[1].buf;
    const double *us = (const double *)views[2].buf, *points = (const double *)views[3].buf;
    double *w_out = (double *)views[4].buf, *u_out = (double *)views[5].buf;
    for (Py_ssize_t j = 0; j < count; j++)
        curve_at(ss, ws, us, n, points[j], side, &w_out[j], &u_out[j]);
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release_buffers(views, 6);
    return result;
}

/* sddot_bounds(a_hat, b_hat, tau_min, tau_max, lower, upper) -> None: rows of a_hat, b_hat (K, n_a). */
static PyObject *sddot_bounds(PyObject *self, PyObject *args)
{
    PyObject *a_obj, *b_obj, *lo_obj, *hi_obj, *l_obj, *u_obj;
    (void)self;
    if (!PyArg_ParseTuple(args, "OOOOOO", &a_obj, &b_obj, &lo_obj, &hi_obj, &l_obj, &u_obj))
        return NULL;
    Py_buffer views[6];
    PyObject *const objects[6] = {a_obj, b_obj, lo_obj, hi_obj, l_obj, u_obj};
    const char *const formats[6] = {"d", "d", "d", "d", "d", "d"};
    const char *const names[6] = {"a_hat", "b_hat", "tau_min", "tau_max", "lower", "upper"};
    if (get_buffers(objects, views, formats, names, 6, 4) < 0)
        return NULL;
    PyObject *result = NULL;
    const Py_ssize_t na = views[2].len / 8, count = views[4].len / 8;
    if (na < 1 || views[3].len != views[2].len || views[5].len != views[4].len || views[0].len != count * na * 8
        || views[1].len != views[0].len) {
        PyErr_SetString(PyExc_ValueError, "sddot_bounds: a_hat, b_hat (K, n_a), tau_min, tau_max (n_a), lower, upper (K) expected");
        goto done;
    }
    const double *A = (const double *)views[0].buf, *B = (const double *)views[1].buf;
    const double *tmin = (const double *)views[2].buf, *tmax = (const double *)views[3].buf;
    double *lower_out = (double *)views[4].buf, *upper_out = (double *)views[5].buf;
    for (Py_ssize_t j = 0; j < count; j++) {
        double lower = -INFINITY, upper = INFINITY;
        int empty = 0;
        for (Py_ssize_t i = 0; i < na; i++) {
            const double a = A[j * na + i], b = B[j * na + i], lo = tmin[i], hi = tmax[i];
            if (a > 0.0) {
                const double v_lo = (lo - b) / a, v_hi = (hi - b) / a;
                lower = v_lo > lower ? v_lo : lower;
                upper = v_hi < upper ? v_hi : upper;
            } else if (a < 0.0) {
                const double v_lo = (hi - b) / a, v_hi = (lo - b) / a;
                lower = v_lo > lower ? v_lo : lower;
                upper = v_hi < upper ? v_hi : upper;
            } else if (!(lo <= b && b <= hi)) {
                empty = 1;
                break;
            }
        }
        if (empty || !(lower <= upper)) {
            lower_out[j] = NAN;
            upper_out[j] = NAN;
        } else {
            lower_out[j] = lower;
            upper_out[j] = upper;
        }
    }
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release_buffers(views, 6);
    return result;
}

static PyMethodDef methods[] = {
    {"reference_at", reference_at, METH_VARARGS,
     "reference_at(s, w, u, points, side, w_out, u_out) -> None\n\n"
     "HermiteCurve.__call__(p, side) at every point: w_out, u_out."},
    {"sddot_bounds", sddot_bounds, METH_VARARGS,
     "sddot_bounds(a_hat, b_hat, tau_min, tau_max, lower, upper) -> None\n\n"
     "Algorithm II's interval of s-ddot for each row of a_hat, b_hat (NaN, NaN when empty)."},
    {NULL, NULL, 0, NULL}};

PMSING_MODULE(_control_law, "Compiled scalar steps of the modified controller's law (see controllers.py).", methods)
