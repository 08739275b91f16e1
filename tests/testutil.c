#include "testutil.h"

#include <glob.h>
#include <math.h>
#include <string.h>

int fpeg_test_failures = 0;
int fpeg_test_checks = 0;

double fpeg_test_rel(double a, double b)
{
    double scale = fabs(b) > 1e-300 ? fabs(b) : 1e-300;
    if (isnan(a) || isnan(b))
        return (isnan(a) && isnan(b)) ? 0.0 : INFINITY;
    return fabs(a - b) / scale;
}

int fpeg_test_finish(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, fpeg_test_checks,
           fpeg_test_failures);
    return fpeg_test_failures ? 1 : 0;
}

int fpeg_test_tmp_files(const char *path)
{
    char pat[4200];
    glob_t g;
    int n;
    snprintf(pat, sizeof pat, "%s.tmp*", path);
    n = glob(pat, 0, NULL, &g) == 0 ? (int)g.gl_pathc : 0;
    if (n)
        globfree(&g);
    return n;
}

int fpeg_test_batch_1v2(fpeg_model model, const fpeg_integrator *in,
                        const fpeg_params *cases, fpeg_result *a,
                        fpeg_result *b, size_t n)
{
    int same = 1;
    fpeg_run_batch(model, in, cases, a, n, 1);
    fpeg_run_batch(model, in, cases, b, n, 2);
    for (size_t i = 0; i < n; i++)
        same &= !memcmp(a[i].v, b[i].v, sizeof a[i].v);
    return same;
}
