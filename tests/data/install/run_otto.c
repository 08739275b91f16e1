/* A program outside the fpeg tree, built against an installed libfpeg by
 * tests/test_install.sh: the otto model at the paper's prototype with
 * eta_comb = 0.5, read from a spec (libyaml) and run alone (fpeg_run_case)
 * and as a batch over OpenMP threads, which must agree bit for bit.  The
 * HDF5 and NLopt entry points are referenced too, so a static link has to
 * resolve every dependency.  Prints "STATUS F VERSION"; exit 0 when ok. */
#include <stdio.h>
#include <string.h>

#include "fpeg/engine.h"
#include "fpeg/h5out.h"
#include "fpeg/optimize.h"
#include "fpeg/params.h"
#include "fpeg/spec.h"

static const char spec_text[] = "model: otto\n"
                                "parameters:\n"
                                "  eta_comb: 0.5\n"
                                "axes:\n"
                                "  load: {from: 395, to: 395, num: 1}\n";

int main(void)
{
    char err[512];
    fpeg_spec *s = fpeg_spec_parse(spec_text, strlen(spec_text), NULL, 0, err,
                                   sizeof err);
    if (!s) {
        fprintf(stderr, "run_otto: %s\n", err);
        return 2;
    }
    fpeg_params p, batch[2];
    fpeg_spec_case_params(s, 0, &p);
    fpeg_spec_destroy(s);

    fpeg_integrator in;
    fpeg_integrator_default(&in);
    fpeg_result r, rb[2];
    fpeg_status st = fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &r);
    batch[0] = batch[1] = p;
    fpeg_run_batch(FPEG_MODEL_OTTO, &in, batch, rb, 2, 2);
    for (int i = 0; i < 2; i++)
        if (rb[i].status != st ||
            memcmp(&rb[i].v[FPEG_OUT_f], &r.v[FPEG_OUT_f], sizeof(double))) {
            fprintf(stderr, "run_otto: batch case %d differs\n", i);
            return 1;
        }

    /* Linked in, not called. */
    void (*volatile linked[])(void) = {(void (*)(void))fpeg_h5_write_sweep,
                                       (void (*)(void))fpeg_optimize};
    if (!linked[0] || !linked[1])
        return 1;

    printf("%s %.17g %s\n", fpeg_status_str(st), r.v[FPEG_OUT_f],
           fpeg_version());
    return st == FPEG_STATUS_OK ? 0 : 1;
}
