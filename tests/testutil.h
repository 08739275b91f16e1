/* Tiny test harness: CHECK macros that count failures and print where. */
#ifndef FPEG_TESTUTIL_H
#define FPEG_TESTUTIL_H

#include <stddef.h>
#include <stdio.h>

#include "fpeg/engine.h"

extern int fpeg_test_failures;
extern int fpeg_test_checks;

/* Relative difference |a-b| / max(|b|, tiny). */
double fpeg_test_rel(double a, double b);
/* How many temporary files "<path>.tmp*" lie beside path. */
int fpeg_test_tmp_files(const char *path);
/* Runs the n cases through fpeg_run_batch on 1 thread into a and on 2
 * threads into b: 1 when every result's outputs agree bit for bit. */
int fpeg_test_batch_1v2(fpeg_model model, const fpeg_integrator *in,
                        const fpeg_params *cases, fpeg_result *a,
                        fpeg_result *b, size_t n);
/* Prints the summary line and returns the exit status for main(). */
int fpeg_test_finish(const char *name);

#define CHECK(cond, ...)                                                       \
    do {                                                                       \
        fpeg_test_checks++;                                                    \
        if (!(cond)) {                                                         \
            fpeg_test_failures++;                                              \
            fprintf(stderr, "%s:%d: FAILED %s: ", __FILE__, __LINE__, #cond);  \
            fprintf(stderr, __VA_ARGS__);                                      \
            fputc('\n', stderr);                                               \
        }                                                                      \
    } while (0)

#define CHECK_REL(a, b, tol)                                                   \
    do {                                                                       \
        double fpeg_a_ = (a), fpeg_b_ = (b);                                   \
        CHECK(fpeg_test_rel(fpeg_a_, fpeg_b_) <= (tol),                        \
              "%s = %.12g, expected %.12g (rel %.3g > %.3g)", #a, fpeg_a_,     \
              fpeg_b_, fpeg_test_rel(fpeg_a_, fpeg_b_), (double)(tol));        \
    } while (0)

#endif
