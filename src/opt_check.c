/* fpeg: the optimizer's names, options and the checks of what the spec
 * leaves to it: the algorithm (NLopt's derivative-free ones), objective
 * and constraints usable for the model (optimize.h). */
#define _POSIX_C_SOURCE 200809L

#include "fpeg/optimize.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "opt_impl.h"
#include <ctype.h>
#include <strings.h>

/* ------------------------------------------------------------------ names */

const char *fpeg_opt_stop_str(fpeg_opt_stop s)
{
    static const char *const names[] = {
#define FPEG_X(id, name) name,
        FPEG_OPT_STOP_LIST(FPEG_X)
#undef FPEG_X
    };
    if ((int)s < 0 || s >= FPEG_OPT_STOP_COUNT)
        return "unknown";
    return names[s];
}

const char *fpeg_opt_origin_str(fpeg_opt_origin o)
{
    static const char *const names[] = {
#define FPEG_X(id, name) name,
        FPEG_OPT_ORIGIN_LIST(FPEG_X)
#undef FPEG_X
    };
    if ((int)o < 0 || o >= FPEG_OPT_ORIGIN_COUNT)
        return "unknown";
    return names[o];
}

const char *fpeg_opt_nlopt_str(int code)
{
    const char *t = nlopt_result_to_string((nlopt_result)code);
    return t ? t : "UNKNOWN";
}

void fpeg_opt_options_default(fpeg_opt_options *o)
{
    if (!o)
        return;
    o->threads = 0;
    o->interrupt = NULL;
    o->refine_factor = 4;
    o->refine_rtol = 1e-6;
    o->global_fraction = 0.25;
    o->active_rtol = 0.01;
    o->batch = NULL;
    o->batch_user = NULL;
    o->searches = NULL;
    o->searches_user = NULL;
}

const char *fpeg_opt_format(char *buf, size_t len, fpeg_dim dim, double si)
{
    return fpeg_display_format(buf, len, dim, NULL, si);
}

/* ------------------------------------------------------------- algorithms */

static int fpeg_opt_algo_takes_local(nlopt_algorithm a)
{
    return a == NLOPT_AUGLAG || a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS;
}

/* Upper-cases and strips a leading "NLOPT_" into out. */
static void fpeg_opt_algo_norm(const char *in, size_t n, char *out,
                               size_t outlen)
{
    size_t i, k = 0;
    if (n >= 6 && strncasecmp(in, "NLOPT_", 6) == 0) {
        in += 6;
        n -= 6;
    }
    for (i = 0; i < n && k + 1 < outlen; i++)
        out[k++] = (char)toupper((unsigned char)in[i]);
    out[k] = '\0';
}

#define FPEG_OPT_ALGO_HINT                                                     \
    "auto, LN_COBYLA, LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, AUGLAG+LN_SBPLX, "   \
    "GN_DIRECT_L, GN_CRS2_LM, GN_ISRES, G_MLSL_LDS+LN_COBYLA"

/* One NLopt name (already normalised): known, compiled in, derivative-free. */
static int fpeg_opt_algo_one(const char *name, const char *written,
                             nlopt_algorithm *a, char *err, size_t errlen)
{
    int id = (int)nlopt_algorithm_from_string(name);
    if (id < 0 || id >= NLOPT_NUM_ALGORITHMS) {
        const char *names[NLOPT_NUM_ALGORITHMS + 1];
        const char *near;
        int k;
        for (k = 0; k < NLOPT_NUM_ALGORITHMS; k++)
            names[k] = nlopt_algorithm_to_string((nlopt_algorithm)k);
        names[k] = "auto";
        near = fpeg_suggest(name, names, NLOPT_NUM_ALGORITHMS + 1);
        if (near)
            return fpeg_opt_fail(err, errlen,
                                 "unknown algorithm '%s' (did you mean "
                                 "'%s'?)",
                                 written, near);
        return fpeg_opt_fail(err, errlen,
                             "unknown algorithm '%s' (use " FPEG_OPT_ALGO_HINT
                             ", or another derivative-free NLopt name)",
                             written);
    }
    if (strstr(nlopt_algorithm_name((nlopt_algorithm)id), "NOT COMPILED"))
        return fpeg_opt_fail(err, errlen,
                             "algorithm '%s' is not compiled into this "
                             "NLopt",
                             written);
    if (name[0] && name[1] == 'D' && (name[0] == 'L' || name[0] == 'G'))
        return fpeg_opt_fail(err, errlen,
                             "algorithm '%s' needs gradients, which a "
                             "simulated case does not give; use a "
                             "derivative-free one (" FPEG_OPT_ALGO_HINT ")",
                             written);
    if (id == NLOPT_AUGLAG_EQ || id == NLOPT_LN_AUGLAG_EQ)
        return fpeg_opt_fail(err, errlen,
                             "algorithm '%s' is for equality "
                             "constraints, which an optimize spec does "
                             "not have; use AUGLAG",
                             written);
    if (id == NLOPT_LN_NEWUOA)
        return fpeg_opt_fail(err, errlen,
                             "algorithm '%s' takes no bounds; use "
                             "LN_NEWUOA_BOUND or LN_BOBYQA",
                             written);
    *a = (nlopt_algorithm)id;
    return 0;
}

/* Parses "auto", "NAME" or "NAME+LOCAL". */
int fpeg_opt_algo_parse(const char *text, fpeg_opt_algo *al, char *err,
                        size_t errlen)
{
    char head[80], tail[80];
    const char *plus = strchr(text, '+');
    size_t hn = plus ? (size_t)(plus - text) : strlen(text);
    nlopt_algorithm a;
    int rc;

    al->local = (nlopt_algorithm)-1;
    if (strcasecmp(text, "auto") == 0) {
        al->strategy = FPEG_OPT_AUTO;
        al->main = NLOPT_LN_COBYLA;
        return 0;
    }
    fpeg_opt_algo_norm(text, hn, head, sizeof head);
    if ((rc = fpeg_opt_algo_one(head, text, &a, err, errlen)) != 0)
        return rc;
    /* Old spellings with an implied sub-algorithm. */
    if (a == NLOPT_LN_AUGLAG)
        a = NLOPT_AUGLAG;
    else if (a == NLOPT_GN_MLSL)
        a = NLOPT_G_MLSL;
    else if (a == NLOPT_GN_MLSL_LDS)
        a = NLOPT_G_MLSL_LDS;
    al->main = a;
    if (plus) {
        nlopt_algorithm loc;
        if (!fpeg_opt_algo_takes_local(a))
            return fpeg_opt_fail(
                err, errlen,
                "algorithm '%s': '%.*s' takes no sub-algorithm; only AUGLAG, "
                "G_MLSL and G_MLSL_LDS do (e.g. AUGLAG+LN_SBPLX)",
                text, (int)hn, text);
        fpeg_opt_algo_norm(plus + 1, strlen(plus + 1), tail, sizeof tail);
        if ((rc = fpeg_opt_algo_one(tail, plus + 1, &loc, err, errlen)) != 0)
            return rc;
        if (strncmp(tail, "LN_", 3) != 0 || loc == NLOPT_LN_AUGLAG)
            return fpeg_opt_fail(err, errlen,
                                 "algorithm '%s': the sub-algorithm must "
                                 "be a local derivative-free one (LN_*, "
                                 "not AUGLAG), found '%s'",
                                 text, plus + 1);
        al->local = loc;
    } else if (a == NLOPT_AUGLAG) {
        al->local = NLOPT_LN_SBPLX;
    } else if (a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS) {
        al->local = NLOPT_LN_COBYLA;
    }
    if (a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS || head[0] == 'G')
        al->strategy = FPEG_OPT_GLOBAL;
    else
        al->strategy = FPEG_OPT_MULTISTART;
    return 0;
}

/* ---------------------------------------------------------------- checks */

/* msg at the node the spec keeps for path (its key when at_key), or
 * "FILE: optimize: msg" where the spec has no such node (one built in
 * code). */
static int fpeg_opt_check_fail(const fpeg_spec *s, const char *path, int at_key,
                               char *err, size_t errlen, const char *msg)
{
    fpeg_spec_pos pos, key;
    if (fpeg_spec_where(s, path, &pos, &key)) {
        if (at_key)
            pos = key;
        return fpeg_failf_at(err, errlen, FPEG_EINVAL, s->path, pos.line,
                             pos.col, "%s", msg);
    }
    return fpeg_failf(err, errlen, FPEG_EINVAL, "%s: optimize: %s", s->path,
                      msg);
}

/* Defined for the model and not NaN by construction: the linear model
 * reports no pressure (MODEL.md), so p_max is NaN in every linear case. */
static int fpeg_opt_output_usable(fpeg_model m, int id)
{
    if (!fpeg_output_defined(m, (fpeg_output_id)id))
        return 0;
    return !(m == FPEG_MODEL_LINEAR && id == FPEG_OUT_p_max);
}

int fpeg_opt_check(const fpeg_spec *s, char *err, size_t errlen)
{
    const fpeg_spec_opt *o;
    fpeg_opt_algo al;
    char msg[512], path[128];
    int j;
    if (err && errlen)
        err[0] = '\0';
    if (!s)
        return fpeg_opt_fail(err, errlen, "no spec");
    o = &s->opt;
    if (s->kind != FPEG_SPEC_OPTIMIZE)
        return fpeg_opt_fail(err, errlen,
                             "%s: not an optimize spec (no 'optimize:' "
                             "section)",
                             s->path);
    if (fpeg_opt_algo_parse(o->algorithm, &al, msg, sizeof msg))
        return fpeg_opt_check_fail(s, "optimize/algorithm", 0, err, errlen,
                                   msg);
    if (o->objective == FPEG_OPT_FIT
            ? o->nfit < 1
            : (o->objective < 0 || o->objective >= FPEG_OUT_COUNT))
        return fpeg_opt_fail(err, errlen, "%s: optimize: no objective",
                             s->path);
    if (o->objective != FPEG_OPT_FIT &&
        !fpeg_opt_output_usable(s->model, o->objective)) {
        const char *name =
            fpeg_output_info_get((fpeg_output_id)o->objective)->name;
        snprintf(msg, sizeof msg,
                 "%s: output '%s' is not defined for model '%s'",
                 o->sense > 0 ? "maximize" : "minimize", name,
                 fpeg_model_str(s->model));
        return fpeg_opt_check_fail(
            s, o->sense > 0 ? "optimize/maximize" : "optimize/minimize", 0, err,
            errlen, msg);
    }
    for (j = 0; j < o->ncons; j++) {
        const char *name =
            fpeg_output_info_get((fpeg_output_id)o->con_output[j])->name;
        if (fpeg_opt_output_usable(s->model, o->con_output[j]))
            continue;
        int fit = fpeg_opt_is_fit_entry(o, j);
        snprintf(msg, sizeof msg, "%s '%s': output not defined for model '%s'",
                 fit ? "fit output" : "constraint", name,
                 fpeg_model_str(s->model));
        snprintf(path, sizeof path, "optimize/%s/%s",
                 fit ? "fit" : "constraints", name);
        return fpeg_opt_check_fail(s, path, 1, err, errlen, msg);
    }
    if (o->nvars < 1 || o->nvars > FPEG_SPEC_SOBOL_MAX_DIM) {
        snprintf(msg, sizeof msg, "variables: 1 to %d are allowed, found %d",
                 FPEG_SPEC_SOBOL_MAX_DIM, o->nvars);
        return fpeg_opt_check_fail(s, "optimize/variables", 1, err, errlen,
                                   msg);
    }
    return 0;
}
