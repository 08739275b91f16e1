/* Unit tests of the dry-air thermodynamics (src/thermo_air.c,
 * include/fpeg/thermo.h): MODEL.md's gamma values, continuity at the
 * 1000 K range switch, the calculus relations between cp, h, u, s0 and
 * dcv/dT, both solves against their defining equations and against an
 * independent RK4 integration of the adiabat, and bit-identity of the
 * inline and out-of-line functions. */
#include "fpeg/thermo.h"
#include "testutil.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#define R FPEG_R_AIR

/* splitmix64 (Steele, Lea and Flood 2014): deterministic, seeded here. */
typedef struct {
    uint64_t s;
} rng;

static uint64_t rng_next(rng *g)
{
    uint64_t z = (g->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* Uniform in [a, b). */
static double rng_uniform(rng *g, double a, double b)
{
    return a + (b - a) * ((double)(rng_next(g) >> 11) * 0x1.0p-53);
}

static void test_gamma_targets(void)
{
    /* MODEL.md model 4: 1.4000 at 300 K, 1.3538 at 800 K, 1.3116 at
     * 1500 K, 1.2895 at 2500 K. */
    static const double T[4] = {300.0, 800.0, 1500.0, 2500.0};
    static const double g[4] = {1.4000, 1.3538, 1.3116, 1.2895};
    int i;
    for (i = 0; i < 4; i++) {
        double gam = fpeg_air_gamma(T[i]);
        printf("gamma(%g K) = %.6f (MODEL.md %.4f)\n", T[i], gam, g[i]);
        CHECK(fabs(gam - g[i]) < 5e-5, "gamma(%g) = %.8f, MODEL.md %.4f", T[i],
              gam, g[i]);
        CHECK_REL(fpeg_air_gamma(T[i]), fpeg_air_cp(T[i]) / fpeg_air_cv(T[i]),
                  1e-15);
        CHECK_REL(fpeg_air_cv(T[i]), fpeg_air_cp(T[i]) - R, 1e-15);
        CHECK_REL(fpeg_air_cp(T[i]), R * fpeg_air_cp_R(T[i]), 1e-15);
    }
    /* Room-temperature cp of air, about 1005 J/(kg K) with this R. */
    CHECK(fabs(fpeg_air_cp(300.0) - 1004.74) < 0.01, "cp(300) = %.6f",
          fpeg_air_cp(300.0));
}

/* Reference values of the NASA convention: h = 0 at 298.15 K for the
 * reference elements N2, O2, Ar; standard entropies at 298.15 K (CODATA /
 * JANAF) N2 191.609, O2 205.147, Ar 154.846 J/(mol K), mole-weighted (no
 * entropy of mixing in s0), over Ru = 8.314462618 J/(mol K), times R. */
static void test_reference_values(void)
{
    const double Ru = 8.314462618;
    double s_mol = FPEG_AIR_X_N2 * 191.609 + FPEG_AIR_X_O2 * 205.147 +
                   FPEG_AIR_X_AR * 154.846;
    CHECK(fabs(fpeg_air_h(298.15)) < 0.5, "h(298.15) = %.6g J/kg",
          fpeg_air_h(298.15));
    CHECK_REL(fpeg_air_s0(298.15), R * s_mol / Ru, 1e-4);
    CHECK_REL(fpeg_air_u(298.15), fpeg_air_h(298.15) - R * 298.15, 1e-15);
    CHECK_REL(FPEG_AIR_X_N2 + FPEG_AIR_X_O2 + FPEG_AIR_X_AR, 1.0, 1e-15);
}

/* Jumps at the 1000 K switch.  cp keeps the data's own: measured 9.31e-11
 * relative, bound 1e-10.  h and s0 are made continuous by shifting the high
 * set's a6, a7 (published data: jumps 7.0e-10 and 2.2e-10); measured 0,
 * bound 1e-14.  The shifts must stay at the level of the published digits
 * (+1.82e-6 and -6.19e-9), or a coefficient was mistyped. */
static void test_continuity(void)
{
    const double below = nextafter(FPEG_AIR_T_MID, 0.0), at = FPEG_AIR_T_MID;
    double jcp = fabs(fpeg_air_cp(below) - fpeg_air_cp(at)) / fpeg_air_cp(at);
    double jh = fabs(fpeg_air_h(below) - fpeg_air_h(at)) / fpeg_air_h(at);
    double js = fabs(fpeg_air_s0(below) - fpeg_air_s0(at)) / fpeg_air_s0(at);
    double d6 = FPEG_AIR_HI_A6 - FPEG_AIR_HI_A6_NASA;
    double d7 = FPEG_AIR_HI_A7 - FPEG_AIR_HI_A7_NASA;
    printf("jumps at 1000 K: cp %.3g, h %.3g, s0 %.3g (relative); "
           "a6, a7 shifts %.3g, %.3g\n",
           jcp, jh, js, d6, d7);
    CHECK(jcp < 1e-10, "cp jump %.3g", jcp);
    CHECK(jh < 1e-14, "h jump %.3g", jh);
    CHECK(js < 1e-14, "s0 jump %.3g", js);
    CHECK(fabs(d6) < 3e-6 && fabs(d7) < 1e-8, "a6 shift %.3g, a7 shift %.3g",
          d6, d7);
    /* The switch really happens at 1000 K (the two sets differ): dcv/dT has
     * a visible kink there (0.159 vs 0.167 J/(kg K^2)). */
    CHECK(fabs(fpeg_air_dcv_dT(below) - fpeg_air_dcv_dT(at)) > 1e-3,
          "dcv/dT %.6g vs %.6g", fpeg_air_dcv_dT(below), fpeg_air_dcv_dT(at));
}

static void test_derivatives(void)
{
    double T;
    for (T = 203.7; T < 5990.0; T += 37.3) {
        double d = 1e-5 * T, ddcv = 1e-2;
        double dh, du, ds, dcv, ref;
        if (fabs(T - FPEG_AIR_T_MID) < 1.0)
            continue; /* stencils must not straddle the range switch */
        dh = (fpeg_air_h(T + d) - fpeg_air_h(T - d)) / (2.0 * d);
        du = (fpeg_air_u(T + d) - fpeg_air_u(T - d)) / (2.0 * d);
        ds = (fpeg_air_s0(T + d) - fpeg_air_s0(T - d)) / (2.0 * d);
        CHECK_REL(dh, fpeg_air_cp(T), 1e-7);
        CHECK_REL(du, fpeg_air_cv(T), 1e-7);
        CHECK_REL(ds, fpeg_air_cp(T) / T, 1e-7);
        dcv = (fpeg_air_cv(T + ddcv) - fpeg_air_cv(T - ddcv)) / (2.0 * ddcv);
        ref = fpeg_air_dcv_dT(T);
        /* dcv/dT passes through zero near 220 K: absolute floor 1e-8. */
        CHECK(fabs(dcv - ref) <= 1e-6 * fabs(ref) + 1e-8,
              "dcv/dT(%g) = %.10g, difference %.10g", T, ref, dcv);
        CHECK(fpeg_air_cv(T) > 1.5 * R, "cv(%g) = %g", T, fpeg_air_cv(T));
    }
}

static void test_solve_u(void)
{
    rng g = {0x5eed0f1a2b3c4d5eull};
    int i, n_ok = 0, n_out = 0;
    double worst = 0.0, Tp;
    for (i = 0; i < 4000; i++) {
        double Tm = rng_uniform(&g, 250.0, 3000.0);
        double q = rng_uniform(&g, 0.0, 3e6);
        double target = fpeg_air_u(Tm) + q;
        int rc;
        Tp = -1.0;
        rc = fpeg_air_solve_u(Tm, q, &Tp);
        if (rc == 0) {
            double du = fpeg_air_u(Tp) - fpeg_air_u(Tm);
            /* 1e-10 of q, plus the rounding floor of the difference of two
             * evaluated energies (a few ulp of |u|, ~1e-9 J/kg). */
            double tol =
                1e-10 * q +
                8.0 * 0x1.0p-52 * (fabs(fpeg_air_u(Tp)) + fabs(fpeg_air_u(Tm)));
            double rel = q > 0.0 ? fabs(du - q) / q : fabs(du - q);
            n_ok++;
            if (rel > worst)
                worst = rel;
            CHECK(fabs(du - q) <= tol, "T- %.17g q %.17g: du %.17g", Tm, q, du);
            CHECK(Tp >= FPEG_AIR_T_MIN && Tp <= FPEG_AIR_T_MAX, "T+ %g", Tp);
            CHECK(Tp >= Tm, "heating lowered T: %g -> %g", Tm, Tp);
        } else {
            /* Only when the answer really lies above 6000 K. */
            n_out++;
            CHECK(rc == -1, "rc %d", rc);
            CHECK(fpeg_air_u(FPEG_AIR_T_MAX) < target,
                  "T- %.17g q %.17g: -1 but u(6000) %.17g >= target %.17g", Tm,
                  q, fpeg_air_u(FPEG_AIR_T_MAX), target);
            CHECK(Tp == -1.0, "T+ written on error");
        }
    }
    printf("solve_u: %d solved (worst |du-q|/q %.3g), %d out of range\n", n_ok,
           worst, n_out);
    CHECK(n_ok >= 2000, "only %d in-range cases", n_ok);

    /* Larger heats, part of them past 6000 K: -1 exactly for those. */
    n_ok = n_out = 0;
    for (i = 0; i < 1000; i++) {
        double Tm = rng_uniform(&g, 250.0, 3000.0);
        double q = rng_uniform(&g, 0.0, 1.2e7);
        double target = fpeg_air_u(Tm) + q;
        int rc = fpeg_air_solve_u(Tm, q, &Tp);
        if (fpeg_air_u(FPEG_AIR_T_MAX) < target) {
            n_out++;
            CHECK(rc == -1, "T- %.17g q %.17g: rc %d past 6000 K", Tm, q, rc);
        } else {
            n_ok++;
            CHECK(rc == 0, "T- %.17g q %.17g: rc %d in range", Tm, q, rc);
            CHECK_REL(fpeg_air_u(Tp) - fpeg_air_u(Tm), q, 1e-10);
        }
    }
    CHECK(n_ok > 100 && n_out > 100, "large heats: %d in, %d out", n_ok, n_out);

    /* No heat: the same state, exactly. */
    CHECK(fpeg_air_solve_u(876.54321, 0.0, &Tp) == 0 && Tp == 876.54321,
          "q = 0 gave %.17g", Tp);
    /* Heat removal works too, and crossing 1000 K either way. */
    CHECK(fpeg_air_solve_u(1234.5, -2.5e5, &Tp) == 0, "cooling");
    CHECK_REL(fpeg_air_u(Tp) - fpeg_air_u(1234.5), -2.5e5, 1e-10);
    CHECK(Tp < FPEG_AIR_T_MID, "cooling from 1234.5 K ended at %g", Tp);
    /* Out of range: above 6000 K, below 200 K, bad start, bad input. */
    Tp = 42.0;
    CHECK(fpeg_air_solve_u(2500.0, 1e8, &Tp) == -1, "above 6000 K");
    CHECK(fpeg_air_solve_u(300.0, -1e6, &Tp) == -1, "below 200 K");
    CHECK(fpeg_air_solve_u(150.0, 1e5, &Tp) == -1, "start below 200 K");
    CHECK(fpeg_air_solve_u(6500.0, -1e5, &Tp) == -1, "start above 6000 K");
    CHECK(fpeg_air_solve_u(NAN, 1e5, &Tp) == -1, "NaN start");
    CHECK(fpeg_air_solve_u(300.0, INFINITY, &Tp) == -1, "infinite q");
    CHECK(fpeg_air_solve_u(300.0, 1e5, NULL) == -1, "NULL out");
    CHECK(Tp == 42.0, "T+ written on error: %g", Tp);
    /* The range ends are reachable exactly. */
    CHECK(fpeg_air_solve_u(300.0,
                           fpeg_air_u(FPEG_AIR_T_MIN) - fpeg_air_u(300.0),
                           &Tp) == 0 &&
              fabs(Tp - FPEG_AIR_T_MIN) < 1e-9,
          "down to 200 K: %.17g", Tp);
}

/* Reference adiabat: dT/d(ln V) = -R T / cv(T), RK4 with n equal steps in
 * ln V.  cv is fpeg_air_cv, or the constant cv_fixed when that is positive,
 * so the integrator itself can be checked against the closed form. */
static double adiabat_cv(double T, double cv_fixed)
{
    return cv_fixed > 0.0 ? cv_fixed : fpeg_air_cv(T);
}

static double rk4_adiabat(double cv_fixed, double Ta, double Va, double V,
                          int n)
{
    double h = log(V / Va) / n, T = Ta;
    int i;
    for (i = 0; i < n; i++) {
        double k1 = -R * T / adiabat_cv(T, cv_fixed);
        double t2 = T + 0.5 * h * k1;
        double k2 = -R * t2 / adiabat_cv(t2, cv_fixed);
        double t3 = T + 0.5 * h * k2;
        double k3 = -R * t3 / adiabat_cv(t3, cv_fixed);
        double t4 = T + h * k3;
        double k4 = -R * t4 / adiabat_cv(t4, cv_fixed);
        T += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    return T;
}

static double isen_g(double T)
{
    return fpeg_air_s0(T) - R * log(T);
}

static void test_solve_isentrope(void)
{
    rng g = {0x1badb002c0ffee11ull};
    int i, n_ok = 0, n_out = 0, n_rk = 0;
    double worst_res = 0.0, worst_rk = 0.0, T;

    /* The reference integrator against the constant-cv closed form
     * T = Ta (Va/V)^(R/cv). */
    for (i = 0; i < 20; i++) {
        double Ta = rng_uniform(&g, 250.0, 2000.0);
        double Va = rng_uniform(&g, 1e-5, 1e-3);
        double V = Va * exp(rng_uniform(&g, -log(30.0), log(30.0)));
        double cv = rng_uniform(&g, 1.5, 4.5) * R;
        CHECK_REL(rk4_adiabat(cv, Ta, Va, V, 4000), Ta * pow(Va / V, R / cv),
                  1e-12);
    }

    for (i = 0; i < 1000; i++) {
        double Ta = rng_uniform(&g, 250.0, 2500.0);
        double Va = rng_uniform(&g, 1e-5, 1e-3);
        double V = Va * exp(rng_uniform(&g, -log(30.0), log(30.0)));
        double target = isen_g(Ta) - R * log(V / Va);
        int rc;
        T = -1.0;
        rc = fpeg_air_solve_isentrope(Ta, Va, V, &T);
        if (rc == 0) {
            double res = fabs(isen_g(T) - target) / fabs(fpeg_air_s0(T));
            n_ok++;
            if (res > worst_res)
                worst_res = res;
            CHECK(res < 1e-12, "Ta %.17g V/Va %.17g: residual %.3g", Ta, V / Va,
                  res);
            CHECK(T >= FPEG_AIR_T_MIN && T <= FPEG_AIR_T_MAX, "T %g", T);
            CHECK((V < Va) ? T > Ta : T < Ta, "compression must heat");
            if (i % 8 == 0) {
                /* 20000 steps: the step across the dcv/dT kink at 1000 K
                 * costs O(h^2), about 1e-11 here. */
                double Trk = rk4_adiabat(0.0, Ta, Va, V, 20000);
                double d = fabs(Trk - T) / T;
                n_rk++;
                if (d > worst_rk)
                    worst_rk = d;
                CHECK(d < 1e-9, "Ta %.17g V/Va %.17g: solve %.17g RK4 %.17g",
                      Ta, V / Va, T, Trk);
            }
            {
                /* Back along the same adiabat to Va. */
                double Tb = -1.0;
                CHECK(fpeg_air_solve_isentrope(T, V, Va, &Tb) == 0, "return");
                CHECK_REL(Tb, Ta, 1e-11);
            }
        } else {
            n_out++;
            CHECK(rc == -1, "rc %d", rc);
            CHECK(isen_g(FPEG_AIR_T_MAX) < target ||
                      isen_g(FPEG_AIR_T_MIN) > target,
                  "Ta %.17g V/Va %.17g: -1 with the answer in range", Ta,
                  V / Va);
            CHECK(T == -1.0, "T written on error");
        }
    }
    printf("solve_isentrope: %d solved (worst residual %.3g, worst RK4 "
           "difference %.3g over %d), %d out of range\n",
           n_ok, worst_res, worst_rk, n_rk, n_out);
    CHECK(n_ok >= 900, "only %d in range", n_ok);
    CHECK(n_rk >= 100, "only %d RK4 comparisons", n_rk);

    /* Unchanged volume, unchanged temperature. */
    CHECK(fpeg_air_solve_isentrope(654.321, 3.3e-4, 3.3e-4, &T) == 0, "V = Va");
    CHECK_REL(T, 654.321, 1e-14);
    /* Out of range and invalid inputs. */
    T = 42.0;
    CHECK(fpeg_air_solve_isentrope(3000.0, 1e-3, 1e-3 / 30.0, &T) == -1,
          "3000 K compressed 30x exceeds 6000 K");
    CHECK(fpeg_air_solve_isentrope(250.0, 1e-4, 3e-3, &T) == -1,
          "250 K expanded 30x falls below 200 K");
    CHECK(fpeg_air_solve_isentrope(100.0, 1e-4, 1e-5, &T) == -1, "Ta < 200 K");
    CHECK(fpeg_air_solve_isentrope(300.0, 0.0, 1e-5, &T) == -1, "Va = 0");
    CHECK(fpeg_air_solve_isentrope(300.0, 1e-4, -1e-5, &T) == -1, "V < 0");
    CHECK(fpeg_air_solve_isentrope(300.0, 1e-4, NAN, &T) == -1, "NaN V");
    CHECK(fpeg_air_solve_isentrope(300.0, 1e-4, 1e-5, NULL) == -1, "NULL out");
    CHECK(T == 42.0, "T written on error: %g", T);
}

static int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static void test_inline_identical(void)
{
    double T;
    int n = 0, bad = 0;
    static const double extra[] = {999.9999999999999,
                                   1000.0,
                                   1000.0000000000001,
                                   200.0,
                                   6000.0,
                                   150.0,
                                   7000.0};
    unsigned k;
    for (k = 0; k < sizeof extra / sizeof extra[0] + 6000; k++) {
        T = k < sizeof extra / sizeof extra[0]
                ? extra[k]
                : 190.0 + 1.0137 * (double)(k - sizeof extra / sizeof extra[0]);
        bad += !same_bits(fpeg_air_cp_R(T), fpeg_air_cp_R_inline(T));
        bad += !same_bits(fpeg_air_cp(T), fpeg_air_cp_inline(T));
        bad += !same_bits(fpeg_air_cv(T), fpeg_air_cv_inline(T));
        bad += !same_bits(fpeg_air_gamma(T), fpeg_air_gamma_inline(T));
        bad += !same_bits(fpeg_air_dcv_dT(T), fpeg_air_dcv_dT_inline(T));
        bad += !same_bits(fpeg_air_h(T), fpeg_air_h_inline(T));
        bad += !same_bits(fpeg_air_u(T), fpeg_air_u_inline(T));
        bad += !same_bits(fpeg_air_s0(T), fpeg_air_s0_inline(T));
        n += 8;
    }
    CHECK(bad == 0, "%d of %d inline values differ", bad, n);

    {
        /* The same in a vectorised loop, as the kernel uses them (s0 left
         * out: a vector log need not round like the scalar one). */
        enum { N = 4096 };
        static double t[N], cv[N], u[N], dc[N], ga[N];
        int i;
        for (i = 0; i < N; i++)
            t[i] = 195.0 + 1.4629 * i;
        t[100] = FPEG_AIR_T_MID;
        t[101] = nextafter(FPEG_AIR_T_MID, 0.0);
#pragma omp simd
        for (i = 0; i < N; i++) {
            cv[i] = fpeg_air_cv_inline(t[i]);
            u[i] = fpeg_air_u_inline(t[i]);
            dc[i] = fpeg_air_dcv_dT_inline(t[i]);
            ga[i] = fpeg_air_gamma_inline(t[i]);
        }
        bad = 0;
        for (i = 0; i < N; i++)
            bad += !same_bits(cv[i], fpeg_air_cv(t[i])) +
                   !same_bits(u[i], fpeg_air_u(t[i])) +
                   !same_bits(dc[i], fpeg_air_dcv_dT(t[i])) +
                   !same_bits(ga[i], fpeg_air_gamma(t[i]));
        CHECK(bad == 0, "%d of %d simd-loop values differ", bad, 4 * N);
    }
    /* Outside 200-6000 K the polynomial value is still returned. */
    CHECK(isfinite(fpeg_air_cv(150.0)) && isfinite(fpeg_air_cv(7000.0)),
          "extrapolated cv");
}

int main(void)
{
    test_gamma_targets();
    test_reference_values();
    test_continuity();
    test_derivatives();
    test_solve_u();
    test_solve_isentrope();
    test_inline_identical();
    return fpeg_test_finish("test_thermo");
}
