/* The cubic Hermite piece of pmsing's trajectories and phase-plane curves (trajectory/profile.py's
 * _terms, _cubic_w and _cubic_slope), shared by the compiled loops that evaluate it. On [s0, s1]
 * with node values w0, w1 (w = sdot^2) and s-accelerations u0, u1 (slopes dw/ds = 2u), at s:
 *
 *     h = s1 - s0, x = (s - s0) / h, x2 = x x, x3 = x2 x, m0 = (2 u0) h, m1 = (2 u1) h
 *     w = (((2 x3 - 3 x2) + 1) w0 + ((x3 - 2 x2) + x) m0) + (-2 x3 + 3 x2) w1 + (x3 - x2) m1
 *     u = 0.5 (((6 x2 - 6 x) w0 + ((3 x2 - 4 x) + 1) m0) + (-6 x2 + 6 x) w1 + (3 x2 - 2 x) m1) / h
 *
 * each product and sum in the order of the Python code; compiled with -ffp-contract=off, so that no
 * multiply-add is fused: the same bits. u may be NULL (w alone). */
#ifndef PMSING_CUBIC_H
#define PMSING_CUBIC_H

static inline void hermite_cubic(double s0, double s1, double w0, double w1, double u0, double u1, double s,
                                 double *w, double *u)
{
    const double h = s1 - s0;
    const double x = (s - s0) / h;
    const double x2 = x * x;
    const double x3 = x2 * x;
    const double m0 = 2.0 * u0 * h, m1 = 2.0 * u1 * h;
    *w = (2 * x3 - 3 * x2 + 1) * w0 + (x3 - 2 * x2 + x) * m0 + (-2 * x3 + 3 * x2) * w1 + (x3 - x2) * m1;
    if (u != NULL)
        *u = 0.5 * (((6 * x2 - 6 * x) * w0 + (3 * x2 - 4 * x + 1) * m0 + (-6 * x2 + 6 * x) * w1 + (3 * x2 - 2 * x) * m1) / h);
}

#endif
