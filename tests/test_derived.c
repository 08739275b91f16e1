/* Closed-form quantities of MODEL.md against independent evaluation of the
 * formulas and against the prototype values MODEL.md prints. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "fpeg/params.h"

#define PI 3.14159265358979323846

/* |a - b| <= half a unit in the last printed digit. */
#define CHECK_PRINTED(a, printed, ulp)                                         \
    CHECK(fabs((a) - (printed)) <= 0.5 * (ulp), "%s = %.10g, printed %.10g",   \
          #a, (double)(a), (double)(printed))

static void resolve_or_fail(fpeg_params *p)
{
    char err[256];
    int rc = fpeg_params_resolve(p, err, sizeof err);
    CHECK(rc == 0, "resolve failed: %s", err);
}

static void test_prototype(void)
{
    fpeg_params p;
    fpeg_derived d;
    fpeg_params_default(&p);
    resolve_or_fail(&p);
    fpeg_derived_compute(&p, &d);

    /* Independent evaluation of MODEL.md's formulas. */
    double D = 0.0525, Ls = 0.035, Lc = 0.0027, m = 5.0, c = 395.0;
    double p0 = 101325.0, T0 = 298.15, g = 1.3;
    double A = PI * D * D / 4.0;
    double V0 = A * Ls, Vc = A * Lc;
    double m_air = p0 * V0 / (287.05 * T0);
    double Q = 1.0 * 44e6 * m_air / 14.7;
    double dp = (g - 1.0) * Q / Vc;
    double k =
        2.0 * g * p0 * A / Ls + dp * A * g * pow(Lc, g) / pow(Ls, g + 1.0);
    double fn = sqrt(k / m) / (2.0 * PI);
    double fair = sqrt(2.0 * g * p0 * A / (Ls * m)) / (2.0 * PI);
    double zeta = c / (2.0 * sqrt(k * m));
    double fd = fn * sqrt(1.0 - zeta * zeta);
    double F0 = 4.0 / PI * dp * A * pow(Lc / Ls, g);
    double wn = 2.0 * PI * fn;
    double X = F0 / sqrt(pow(k - m * wn * wn, 2) + pow(c * wn, 2));

    CHECK_REL(d.area, A, 1e-14);
    CHECK_REL(d.v0, V0, 1e-14);
    CHECK_REL(d.vc, Vc, 1e-14);
    CHECK_REL(d.m_air, m_air, 1e-14);
    CHECK_REL(d.q, Q, 1e-13);
    CHECK_REL(d.dp, dp, 1e-13);
    CHECK_REL(d.c, c, 1e-15);
    CHECK_REL(d.k, k, 1e-13);
    CHECK_REL(d.f_n, fn, 1e-13);
    CHECK_REL(d.f_air, fair, 1e-13);
    CHECK_REL(d.zeta, zeta, 1e-13);
    CHECK_REL(d.f_d, fd, 1e-13);
    CHECK_REL(d.f0, F0, 1e-13);
    CHECK_REL(d.f_drive, fn, 1e-15);
    CHECK_REL(d.x_lin, X, 1e-12);
    /* At resonance the phase lag is a quarter period. */
    CHECK(fabs(d.phase_lin - PI / 2.0) < 1e-9, "phase_lin = %.12g",
          d.phase_lin);

    /* MODEL.md's printed prototype values, to their printed digits. */
    CHECK_PRINTED(d.area, 2.1648e-3, 1e-7);
    CHECK_PRINTED(d.q, 268.5, 0.1);
    CHECK_PRINTED(d.dp, 13.8e6, 0.1e6);
    CHECK_PRINTED(d.f_n, 16.83, 0.01);
    CHECK_PRINTED(d.f_air, 9.09, 0.01);
    CHECK_PRINTED(d.f_d, 15.61, 0.01);
    CHECK_PRINTED(d.x_lin, 32.5e-3, 0.1e-3);
    CHECK_PRINTED(p.compression_ratio, 13.0, 1.0); /* "13" (12.96) */

    /* x_lin at f_n is F0 / (c w_n): the stiffness and inertia cancel. */
    CHECK_REL(d.x_lin, d.f0 / (d.c * 2.0 * PI * d.f_n), 1e-10);
    /* zeta and f_d are consistent with k, c, m. */
    CHECK_REL(d.zeta * 2.0 * sqrt(d.k * m), d.c, 1e-13);
    CHECK_REL(d.f_d * d.f_d, d.f_n * d.f_n * (1.0 - d.zeta * d.zeta), 1e-13);
}

static void test_amplitude_curve(void)
{
    fpeg_params p;
    fpeg_derived d;
    fpeg_params_default(&p);
    p.bore = 0.04385;
    p.mass = 3.715;
    p.load = 237.5;
    p.c_visc = 12.85;
    p.gamma = 1.345;
    resolve_or_fail(&p);
    fpeg_derived_compute(&p, &d);
    CHECK_REL(d.c, 237.5 + 12.85, 1e-15);

    const double fs[] = {0.37, 4.815, 11.3, 17.925, 23.47, 61.2, 240.5};
    for (size_t i = 0; i < sizeof fs / sizeof fs[0]; i++) {
        double w = 2.0 * PI * fs[i];
        double re = d.k - p.mass * w * w, im = d.c * w;
        double X = d.f0 / sqrt(re * re + im * im);
        CHECK_REL(fpeg_linear_amplitude(&d, p.mass, fs[i]), X, 1e-12);
    }
    /* The static limit is F0/k. */
    CHECK_REL(fpeg_linear_amplitude(&d, p.mass, 0.0), d.f0 / d.k, 1e-15);
    /* The amplitude peaks below f_n for a damped oscillator (at
     * f_n sqrt(1 - 2 zeta^2)), and falls off on both sides. */
    {
        double fpk = d.f_n * sqrt(1.0 - 2.0 * d.zeta * d.zeta);
        double xpk = fpeg_linear_amplitude(&d, p.mass, fpk);
        CHECK(xpk > fpeg_linear_amplitude(&d, p.mass, fpk * 0.99), "peak %.6g",
              xpk);
        CHECK(xpk > fpeg_linear_amplitude(&d, p.mass, fpk * 1.01), "peak %.6g",
              xpk);
        CHECK(xpk >= d.x_lin, "peak %.6g < x_lin %.6g", xpk, d.x_lin);
    }

    /* An undamped system at resonance has an infinite amplitude. */
    {
        fpeg_derived u = d;
        u.c = 0.0;
        double fn = sqrt(u.k / p.mass) / (2.0 * PI);
        double x = fpeg_linear_amplitude(&u, p.mass, fn);
        /* exactly zero denominator only when k - m w^2 rounds to 0 */
        double w = 2.0 * PI * fn;
        if (u.k - p.mass * w * w == 0.0)
            CHECK(isinf(x) && x > 0, "x = %g", x);
        else
            CHECK(x > 1e6 * d.x_lin, "x = %g", x);
    }
    CHECK(isnan(fpeg_linear_amplitude(NULL, p.mass, 10.0)), "NULL");
}

static void test_f_drive(void)
{
    fpeg_params p;
    fpeg_derived d;
    fpeg_params_default(&p);
    p.f_drive = 14.275;
    resolve_or_fail(&p);
    fpeg_derived_compute(&p, &d);
    CHECK_REL(d.f_drive, 14.275, 1e-15);
    double w = 2.0 * PI * 14.275;
    double re = d.k - p.mass * w * w, im = d.c * w;
    CHECK_REL(d.x_lin, d.f0 / sqrt(re * re + im * im), 1e-12);
    CHECK_REL(d.x_lin, fpeg_linear_amplitude(&d, p.mass, 14.275), 1e-15);
    CHECK_REL(d.phase_lin, atan2(im, re), 1e-12);
    /* Below resonance the lag is less than a quarter period. */
    CHECK(d.phase_lin > 0.0 && d.phase_lin < PI / 2.0, "phase %.6g",
          d.phase_lin);
}

static void test_overdamped(void)
{
    fpeg_params p;
    fpeg_derived d;
    fpeg_params_default(&p);
    p.load = 2385.0; /* zeta = 2385 / (2 sqrt(k m)), about 2.26 */
    resolve_or_fail(&p);
    fpeg_derived_compute(&p, &d);
    CHECK(d.zeta >= 1.0, "zeta = %.6g", d.zeta);
    CHECK(isnan(d.f_d), "f_d = %.6g", d.f_d);
    CHECK(isfinite(d.f_n) && isfinite(d.x_lin), "f_n %.6g x_lin %.6g", d.f_n,
          d.x_lin);

    /* Critical damping exactly: c = 2 sqrt(k m) gives zeta = 1, f_d NaN. */
    fpeg_derived_compute(&p, &d);
    p.load = 2.0 * sqrt(d.k * p.mass);
    fpeg_derived_compute(&p, &d);
    if (d.zeta >= 1.0)
        CHECK(isnan(d.f_d), "f_d = %.6g at zeta = %.17g", d.f_d, d.zeta);
    else
        CHECK(d.f_d < 1e-6 * d.f_n, "f_d = %.6g at zeta = %.17g", d.f_d,
              d.zeta);

    /* Lightly damped: f_d finite and just below f_n. */
    p.load = 23.85;
    fpeg_derived_compute(&p, &d);
    CHECK(d.f_d < d.f_n && d.f_d > 0.999 * d.f_n, "f_d %.6g f_n %.6g", d.f_d,
          d.f_n);
}

static void test_dp_override(void)
{
    /* A given dp_comb enters k and F0 directly. */
    fpeg_params p;
    fpeg_derived d;
    fpeg_params_default(&p);
    p.dp_comb = 7.385e6;
    resolve_or_fail(&p);
    fpeg_derived_compute(&p, &d);
    CHECK_REL(d.dp, 7.385e6, 1e-15);
    double A = d.area;
    CHECK_REL(d.f0, 4.0 / PI * 7.385e6 * A * pow(p.clearance / p.stroke, 1.3),
              1e-13);
    CHECK_REL(d.k,
              2.0 * 1.3 * 101325.0 * A / 0.035 +
                  7.385e6 * A * 1.3 * pow(p.clearance, 1.3) / pow(0.035, 2.3),
              1e-13);
    /* Motoring frequency does not depend on the combustion. */
    fpeg_params q;
    fpeg_derived e;
    fpeg_params_default(&q);
    resolve_or_fail(&q);
    fpeg_derived_compute(&q, &e);
    CHECK_REL(d.f_air, e.f_air, 1e-15);
    CHECK(d.f_n < e.f_n, "smaller dp, smaller stiffness");
}

int main(void)
{
    test_prototype();
    test_amplitude_curve();
    test_f_drive();
    test_overdamped();
    test_dp_override();
    return fpeg_test_finish("test_derived");
}
