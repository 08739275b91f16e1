/* Events inside a step: the turning point (v = 0), where the right-hand
 * side jumps because a cylinder fires, and the speed maximum (the
 * acceleration changes sign), for a fourth-order v_max.
 *
 * A turning point is located by Newton's method on the velocity of an RK4
 * sub-step of length theta*h from the step start (the derivative is h f_v at
 * the sub-step end), started from the root of the cubic Hermite interpolant
 * through (v0, h f_v0) and (v1, h f_v1).  The state is then that sub-step, so
 * the method keeps its order across the discontinuity (Hairer, Norsett and
 * Wanner, Solving ODEs I, section II.6, on dense output and
 * discontinuities). */
#include <float.h>
#include <math.h>

#include "engine/lanes.h"

/* Cubic Hermite interpolant of the velocity over the step, and the root
 * theta in (0, 1] of v(theta) = 0 (or of dv/dtheta = 0 when deriv != 0). */
static double hermite_root(double v0, double d0, double v1, double d1,
                           int deriv)
{
    /* v(t) = a + b t + c t^2 + e t^3 on [0, 1] */
    double a = v0, b = d0;
    double c = 3.0 * (v1 - v0) - 2.0 * d0 - d1;
    double e = 2.0 * (v0 - v1) + d0 + d1;
    double t = deriv ? 0.5 : (v0 != v1 ? v0 / (v0 - v1) : 1.0);
    for (int it = 0; it < 30; it++) {
        double f, df;
        if (deriv) {
            f = b + t * (2.0 * c + 3.0 * e * t);
            df = 2.0 * c + 6.0 * e * t;
        } else {
            f = a + t * (b + t * (c + e * t));
            df = b + t * (2.0 * c + 3.0 * e * t);
        }
        if (df == 0.0)
            break;
        double dt = f / df;
        t -= dt;
        if (t < 0.0)
            t = 0.0;
        if (t > 1.0)
            t = 1.0;
        if (fabs(dt) < 1e-15)
            break;
    }
    return t;
}

/* One safeguarded Newton step of an event's fraction theta of the step:
 * th - dth, or halfway to the end of [0, 1] that it would leave. */
static double newton_theta(double th, double dth)
{
    double nt = th - dth;
    if (nt < 0.0)
        nt = 0.5 * th;
    if (nt > 1.0)
        nt = 0.5 * (th + 1.0);
    return nt;
}

double fpeg_event_turning_point(const fpeg_lanes *L, int l, double *y,
                                double *xtp, double *ttp)
{
    double y0[NY], k0[NY], k[NY];
    double h = L->h[l];
    fpeg_lane_get_old(L, l, y0, k0);
    double th =
        hermite_root(y0[Y_v], h * k0[Y_v], L->y[Y_v][l], h * L->k1[Y_v][l], 0);
    if (!fpeg_lanes_split(L)) {
        /* Test-only: the firing switches at the step end, as a plain fixed
         * step would; the turning point is interpolated for the outputs. */
        double t2 = th * th, t3 = t2 * th;
        double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + th;
        double h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
        fpeg_lane_get(L, l, y, NULL);
        *xtp = h00 * y0[Y_x] + h10 * h * k0[Y_x] + h01 * y[Y_x] +
               h11 * h * L->k1[Y_x][l];
        *ttp = h00 * y0[Y_t] + h10 * h * k0[Y_t] + h01 * y[Y_t] +
               h11 * h * L->k1[Y_t][l];
        return 1.0;
    }
    double vscale = fabs(y0[Y_v]) + fabs(h * k0[Y_v]) + DBL_MIN;
    for (int it = 0; it < 8; it++) {
        L->kern->sub(L, l, y0, k0, th * h, y);
        L->kern->rhs(L, l, y, k);
        if (k[Y_v] == 0.0)
            break;
        double dth = y[Y_v] / (h * k[Y_v]);
        th = newton_theta(th, dth);
        if (fabs(dth) < 4.0 * DBL_EPSILON || fabs(y[Y_v]) < 1e-15 * vscale)
            break;
    }
    L->kern->sub(L, l, y0, k0, th * h, y);
    *xtp = y[Y_x];
    *ttp = y[Y_t];
    return th;
}

double fpeg_event_peak_theta(const fpeg_lanes *L, int l)
{
    double h = L->h[l];
    return hermite_root(L->y_old[Y_v][l], h * L->k1_old[Y_v][l], L->y[Y_v][l],
                        h * L->k1[Y_v][l], 1);
}

void fpeg_event_speed_peak(fpeg_lanes *L, int l)
{
    double y0[NY], k0[NY], ys[NY];
    double h = L->h[l];
    fpeg_lane_get_old(L, l, y0, k0);
    /* dv/ds at both ends; the Hermite cubic's derivative root */
    double a0 = h * k0[Y_v], a1 = h * L->k1[Y_v][l];
    double th = hermite_root(y0[Y_v], a0, L->y[Y_v][l], a1, 1);
    L->kern->sub(L, l, y0, k0, th * h, ys);
    double sp = fabs(ys[Y_v]);
    fpeg_lane_ctl *c = &L->ctl[l];
    if (sp > c->vmax)
        c->vmax = sp;
    if (sp > c->vk[c->dir > 0])
        c->vk[c->dir > 0] = sp;
}

double fpeg_event_turning_theta(const fpeg_lanes *L, int l)
{
    double h = L->h[l];
    return hermite_root(L->y_old[Y_v][l], h * L->k1_old[Y_v][l], L->y[Y_v][l],
                        h * L->k1[Y_v][l], 0);
}

/* sigma = ev_x x + ev_t t - ev_c and its derivative along the flow. */
static double sigma(const fpeg_lanes *L, int l, const double *y)
{
    return L->ev_x[l] * y[Y_x] + L->ev_t[l] * y[Y_t] - L->ev_c[l];
}

static double dsigma(const fpeg_lanes *L, int l, const double *k)
{
    return L->ev_x[l] * k[Y_x] + L->ev_t[l] * k[Y_t];
}

double fpeg_event_switch(const fpeg_lanes *L, int l, double *y)
{
    double y0[NY], k0[NY], y1[NY], k1[NY], k[NY];
    double h = L->h[l];
    fpeg_lane_get_old(L, l, y0, k0);
    fpeg_lane_get(L, l, y1, k1);
    double s0 = sigma(L, l, y0), s1 = sigma(L, l, y1);
    /* The Hermite cubic of sigma over the step gives the first guess;
     * Newton on sigma of the RK4 sub-step makes it exact to rounding. */
    double th = hermite_root(s0, h * dsigma(L, l, k0), s1, h * dsigma(L, l, k1),
                             0);
    double scale = fabs(s0) + fabs(s1) + DBL_MIN;
    for (int it = 0; it < 8; it++) {
        L->kern->sub(L, l, y0, k0, th * h, y);
        L->kern->rhs(L, l, y, k);
        double ds = h * dsigma(L, l, k), sv = sigma(L, l, y);
        if (ds == 0.0)
            break;
        double dth = sv / ds;
        th = newton_theta(th, dth);
        if (fabs(dth) < 4.0 * DBL_EPSILON || fabs(sv) < 1e-15 * scale)
            break;
    }
    L->kern->sub(L, l, y0, k0, th * h, y);
    return th;
}

double fpeg_event_switch_theta(const fpeg_lanes *L, int l)
{
    double y0[NY], k0[NY], y1[NY], k1[NY];
    double h = L->h[l];
    fpeg_lane_get_old(L, l, y0, k0);
    fpeg_lane_get(L, l, y1, k1);
    return hermite_root(sigma(L, l, y0), h * dsigma(L, l, k0), sigma(L, l, y1),
                        h * dsigma(L, l, k1), 0);
}
