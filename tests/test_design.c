/* The design module (src/design.h): result codes, GSL set-up owned by the
 * library (the process keeps GSL's default, aborting handler here: a GSL
 * error inside the library would kill this test), the caller's handler
 * restored, and the shifted Sobol sample of the optimizer. */
#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>

#include "design.h"
#include "fpeg/error.h"
#include "testutil.h"

static int fpeg_test_handler_calls = 0;

static void fpeg_test_handler(const char *reason, const char *file, int line,
                              int gsl_errno)
{
    (void)reason;
    (void)file;
    (void)line;
    (void)gsl_errno;
    fpeg_test_handler_calls++;
}

static void test_codes(void)
{
    double lo[41], hi[41], out[41 * 4];
    for (int j = 0; j < 41; j++) {
        lo[j] = -1.25;
        hi[j] = 2.385;
    }
    /* GSL's default handler is in place: a dimension GSL refuses must be
     * caught before GSL sees it. */
    CHECK(fpeg_design_fill("sobol", 4, 41, lo, hi, 1, out) == FPEG_EINVAL,
          "sobol d=41");
    CHECK(fpeg_design_fill("sobol", 4, 0, lo, hi, 1, out) == FPEG_EINVAL,
          "sobol d=0");
    CHECK(fpeg_design_fill("halton", 4, 2, lo, hi, 1, out) == FPEG_EINVAL,
          "unknown kind");
    CHECK(fpeg_design_fill("lhs", 0, 2, lo, hi, 1, out) == FPEG_EINVAL,
          "n = 0");
    CHECK(fpeg_design_sobol_shifted(4, 41, 1, out) == FPEG_EINVAL,
          "shifted d=41");
    CHECK(fpeg_design_kind_known("lhs") && fpeg_design_kind_known("sobol") &&
              fpeg_design_kind_known("random") &&
              !fpeg_design_kind_known("halton"),
          "kinds");
}

static void test_handler_restored(void)
{
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1}, out[3 * 8];
    gsl_error_handler_t *prev = gsl_set_error_handler(fpeg_test_handler);
    CHECK(fpeg_design_fill("sobol", 8, 3, lo, hi, 1, out) == FPEG_OK,
          "sobol 8x3");
    CHECK(gsl_set_error_handler(prev) == fpeg_test_handler,
          "the caller's GSL handler is restored");
    CHECK(fpeg_test_handler_calls == 0, "handler called %d times",
          fpeg_test_handler_calls);
    /* gsl_qrng_sobol skips the origin: (1/2, 1/2, 1/2) first. */
    CHECK(out[0] == 0.5 && out[1] == 0.5 && out[2] == 0.5, "first point");
}

static void test_shifted(void)
{
    enum { N = 64, D = 3 };
    double u[N * D], v[N * D], plain[N * D], lo[D] = {0, 0, 0},
                                             hi[D] = {1, 1, 1};
    fpeg_design_rng r;
    double shift[D];
    CHECK(fpeg_design_sobol_shifted(N, D, 7, u) == FPEG_OK, "shifted");
    CHECK(fpeg_design_sobol_shifted(N, D, 7, v) == FPEG_OK, "shifted again");
    CHECK(fpeg_design_fill("sobol", N, D, lo, hi, 7, plain) == FPEG_OK,
          "plain");
    fpeg_design_rng_seed(&r, 7);
    for (int j = 0; j < D; j++)
        shift[j] = fpeg_design_rng_uniform(&r);
    for (int i = 0; i < N * D; i++) {
        double want = plain[i] + shift[i % D];
        if (want >= 1.0)
            want -= 1.0;
        CHECK(u[i] == v[i], "deterministic at %d", i);
        CHECK(u[i] >= 0.0 && u[i] < 1.0, "u[%d] = %g in [0, 1)", i, u[i]);
        CHECK(u[i] == want, "u[%d] = %.17g, want %.17g", i, u[i], want);
    }
    /* A rotation keeps one point per dyadic interval of length 1/N per
     * dimension, shifted: each of N equal cells still holds one point. */
    for (int j = 0; j < D; j++) {
        int cells[N] = {0}, worst = 0;
        for (int i = 0; i < N; i++)
            cells[(int)floor(u[i * D + j] * N)]++;
        for (int k = 0; k < N; k++)
            worst = cells[k] > worst ? cells[k] : worst;
        CHECK(worst <= 2, "dimension %d: %d points in one cell", j, worst);
    }
}

int main(void)
{
    test_codes();
    test_handler_restored();
    test_shifted();
    return fpeg_test_finish("test_design");
}
