/* fpeg: the parameter table, defaults, validation and derivation of a case
 * (MODEL.md "Geometry and charge" and "Names"), and name suggestions.
 *
 * Suggestions use the optimal-string-alignment (restricted Damerau-Levenshtein)
 * distance: Wagner & Fischer, JACM 21 (1974) 168, with Damerau's adjacent
 * transposition, CACM 7 (1964) 171. */
#include "fpeg/params.h"

#include "fail.h"
#include "fpeg/error.h"
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#define fpeg_fail(err, errlen, ...)                                            \
    fpeg_failf(err, errlen, FPEG_EINVAL, __VA_ARGS__)
/* The checks below return -1 as well: one code, invalid input. */
_Static_assert(FPEG_EINVAL == -1, "-1 is FPEG_EINVAL");

/* MODEL.md's clearance when neither it nor compression_ratio is given. */
#define FPEG_DEFAULT_CLEARANCE 0.0027
/* Relative tolerances for "both given" pairs that must agree. */
#define FPEG_CR_AGREE_TOL   1e-12
#define FPEG_COMB_AGREE_TOL 1e-9
#define FPEG_PI             3.14159265358979323846

static const fpeg_param_info fpeg_param_table[FPEG_PARAM_COUNT] = {
#define FPEG_X(id, name, dim, def, lname)                                      \
    {#name, FPEG_DIM_##dim, def, lname, offsetof(fpeg_params, name)},
    FPEG_PARAM_LIST(FPEG_X)
#undef FPEG_X
};

static const char *const fpeg_param_names[FPEG_PARAM_COUNT] = {
#define FPEG_X(id, name, dim, def, lname) #name,
    FPEG_PARAM_LIST(FPEG_X)
#undef FPEG_X
};

static const char *const fpeg_dim_si[FPEG_DIM_COUNT] = {
#define FPEG_X(id, si) si,
    FPEG_DIM_LIST(FPEG_X)
#undef FPEG_X
};

const char *fpeg_dim_si_unit(fpeg_dim dim)
{
    if ((int)dim < 0 || dim >= FPEG_DIM_COUNT)
        return "?";
    return fpeg_dim_si[dim];
}

const fpeg_param_info *fpeg_param_info_get(fpeg_param_id id)
{
    if ((int)id < 0 || id >= FPEG_PARAM_COUNT)
        return NULL;
    return &fpeg_param_table[id];
}

int fpeg_param_find(const char *name)
{
    if (!name)
        return -1;
    for (int i = 0; i < FPEG_PARAM_COUNT; i++)
        if (strcmp(name, fpeg_param_table[i].name) == 0)
            return i;
    return -1;
}

double *fpeg_param_ref(fpeg_params *p, fpeg_param_id id)
{
    const fpeg_param_info *info = fpeg_param_info_get(id);
    if (!p || !info)
        return NULL;
    return (double *)(void *)((char *)p + info->offset);
}

double fpeg_param_value(const fpeg_params *p, fpeg_param_id id)
{
    const fpeg_param_info *info = fpeg_param_info_get(id);
    double v;
    if (!p || !info)
        return NAN;
    memcpy(&v, (const char *)p + info->offset, sizeof v);
    return v;
}

void fpeg_params_default(fpeg_params *p)
{
    if (!p)
        return;
    for (int i = 0; i < FPEG_PARAM_COUNT; i++)
        *fpeg_param_ref(p, (fpeg_param_id)i) = fpeg_param_table[i].def;
}

/* ---- sub-model choices -------------------------------------------------- */

/* Each value's parameter and name, in FPEG_CHOICE_LIST order. */
static const fpeg_param_id fpeg_choice_param[] = {
#define FPEG_X(par, id, name) FPEG_PARAM_##par,
    FPEG_CHOICE_LIST(FPEG_X)
#undef FPEG_X
};

static const char *const fpeg_choice_names[] = {
#define FPEG_X(par, id, name) #name,
    FPEG_CHOICE_LIST(FPEG_X)
#undef FPEG_X
};

#define FPEG_NCHOICES                                                          \
    ((int)(sizeof fpeg_choice_param / sizeof fpeg_choice_param[0]))

/* The names of each choice parameter's values, gathered from the table (a
 * parameter's values are contiguous in FPEG_CHOICE_LIST). */
const char *const *fpeg_param_choices(fpeg_param_id id, int *n)
{
    int first = -1, count = 0;
    for (int i = 0; i < FPEG_NCHOICES; i++) {
        if (fpeg_choice_param[i] == id) {
            if (first < 0)
                first = i;
            count++;
        }
    }
    if (n)
        *n = count;
    return first < 0 ? NULL : &fpeg_choice_names[first];
}

const char *fpeg_param_choice_str(fpeg_param_id id, double v)
{
    int n;
    const char *const *names = fpeg_param_choices(id, &n);
    if (!names || !(v >= 0.0 && v < n) || v != floor(v))
        return NULL;
    return names[(int)v];
}

int fpeg_param_parse_value(fpeg_param_id id, const char *text, double *value,
                           char *err, size_t errlen)
{
    const fpeg_param_info *info = fpeg_param_info_get(id);
    if (!info)
        return fpeg_fail(err, errlen, "unknown parameter %d", (int)id);
    if (info->dim != FPEG_DIM_CHOICE)
        return fpeg_unit_parse(text, info->dim, value, err, errlen);
    int n;
    const char *const *names = fpeg_param_choices(id, &n);
    char list[256] = "";
    for (int i = 0; i < n; i++) {
        if (text && strcmp(text, names[i]) == 0) {
            *value = i;
            return 0;
        }
        size_t used = strlen(list);
        snprintf(list + used, sizeof list - used, "%s%s", i ? " | " : "",
                 names[i]);
    }
    const char *near = text ? fpeg_suggest(text, names, n) : NULL;
    if (near)
        return fpeg_fail(err, errlen,
                         "unknown choice '%s' (did you mean '%s'?; one of %s)",
                         text ? text : "", near, list);
    return fpeg_fail(err, errlen, "unknown choice '%s' (one of %s)",
                     text ? text : "", list);
}

/* ---- suggestions -------------------------------------------------------- */

/* Longest word compared; longer ones are never "close" to anything. */
#define FPEG_SUGGEST_MAXLEN 96

static int fpeg_min3(int a, int b, int c)
{
    int m = a < b ? a : b;
    return m < c ? m : c;
}

static int fpeg_lower(int c)
{
    return (c >= 'A' && c <= 'Z') ? c - 'A' + 'a' : c;
}

/* Optimal-string-alignment distance in half-edits: insertion, deletion,
 * transposition and substitution cost 2, a substitution that only changes
 * ASCII case costs 1 (so "kpa" is nearer "kPa" than "Pa").  -1 when a word is
 * longer than FPEG_SUGGEST_MAXLEN. */
static int fpeg_osa_distance2(const char *a, const char *b)
{
    int rows[3][FPEG_SUGGEST_MAXLEN + 1];
    size_t na = strlen(a), nb = strlen(b);
    if (na > FPEG_SUGGEST_MAXLEN || nb > FPEG_SUGGEST_MAXLEN)
        return -1;
    /* rows[i % 3][j] = distance between a[0..i) and b[0..j) */
    for (size_t j = 0; j <= nb; j++)
        rows[0][j] = 2 * (int)j;
    for (size_t i = 1; i <= na; i++) {
        int *cur = rows[i % 3], *prev = rows[(i - 1) % 3],
            *prev2 = rows[(i + 1) % 3];
        cur[0] = 2 * (int)i;
        for (size_t j = 1; j <= nb; j++) {
            int ca = (unsigned char)a[i - 1], cb = (unsigned char)b[j - 1];
            int sub = ca == cb ? 0 : (fpeg_lower(ca) == fpeg_lower(cb) ? 1 : 2);
            int d = fpeg_min3(prev[j] + 2, cur[j - 1] + 2, prev[j - 1] + sub);
            if (i > 1 && j > 1 && ca == (unsigned char)b[j - 2] &&
                (unsigned char)a[i - 2] == cb && prev2[j - 2] + 2 < d)
                d = prev2[j - 2] + 2;
            cur[j] = d;
        }
    }
    return rows[na % 3][nb];
}

const char *fpeg_suggest(const char *word, const char *const *names, int n)
{
    const char *best = NULL;
    int best_d = 0;
    size_t len;
    int limit;
    if (!word || !names || n <= 0)
        return NULL;
    len = strlen(word);
    if (len == 0)
        return NULL;
    /* Close means at most max(2, len/3) edits, and never a rewrite of the
     * whole word (fewer edits than it has characters).  In half-edits: */
    limit = 2 * (len / 3 > 2 ? (int)(len / 3) : 2);
    if (limit > 2 * (int)len - 1)
        limit = 2 * (int)len - 1;
    for (int i = 0; i < n; i++) {
        int d;
        if (!names[i])
            continue;
        d = fpeg_osa_distance2(word, names[i]);
        if (d < 0 || d > limit)
            continue;
        if (!best || d < best_d) {
            best = names[i];
            best_d = d;
        }
    }
    return best;
}

const char *fpeg_param_suggest(const char *word)
{
    return fpeg_suggest(word, fpeg_param_names, FPEG_PARAM_COUNT);
}

/* ---- validation and derivation ------------------------------------------ */

/* " m", " Pa", ... or "" for a dimensionless parameter. */
static const char *fpeg_unit_suffix(fpeg_param_id id, char *buf, size_t len)
{
    fpeg_dim dim = fpeg_param_table[id].dim;
    if (dim == FPEG_DIM_NONE)
        return "";
    snprintf(buf, len, " %s", fpeg_dim_si_unit(dim));
    return buf;
}

enum fpeg_rule { FPEG_RULE_POSITIVE, FPEG_RULE_NONNEG };

/* Checks one given value against a sign rule; 0 or -1 with a message. */
static int fpeg_check_sign(const fpeg_params *p, fpeg_param_id id,
                           enum fpeg_rule rule, char *err, size_t errlen)
{
    double v = fpeg_param_value(p, id);
    char ub[16];
    /* the unit is formatted only for a message: this runs for every case */
    if (rule == FPEG_RULE_POSITIVE && !(v > 0.0))
        return fpeg_fail(err, errlen, "%s must be positive (got %s%s)",
                         fpeg_param_table[id].name, fpeg_num(v).s,
                         fpeg_unit_suffix(id, ub, sizeof ub));
    if (rule == FPEG_RULE_NONNEG && !(v >= 0.0))
        return fpeg_fail(err, errlen, "%s must not be negative (got %s%s)",
                         fpeg_param_table[id].name, fpeg_num(v).s,
                         fpeg_unit_suffix(id, ub, sizeof ub));
    return 0;
}

/* The rule for each of n parameters; the first that breaks it fails. */
static int fpeg_check_signs(const fpeg_params *p, const fpeg_param_id *ids,
                            size_t n, enum fpeg_rule rule, char *err,
                            size_t errlen)
{
    for (size_t i = 0; i < n; i++)
        if (fpeg_check_sign(p, ids[i], rule, err, errlen))
            return -1;
    return 0;
}

/* +/-inf is never valid; NaN means "not given" only where the default is. */
static int fpeg_check_finite(const fpeg_params *p, char *err, size_t errlen)
{
    for (int i = 0; i < FPEG_PARAM_COUNT; i++) {
        double v = fpeg_param_value(p, (fpeg_param_id)i);
        if (isinf(v) || (isnan(v) && !isnan(fpeg_param_table[i].def)))
            return fpeg_fail(err, errlen, "%s is not finite (%s)",
                             fpeg_param_table[i].name,
                             isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf"));
    }
    return 0;
}

static int fpeg_check_ranges(const fpeg_params *p, char *err, size_t errlen)
{
    static const fpeg_param_id positive[] = {
        FPEG_PARAM_BORE,     FPEG_PARAM_STROKE,   FPEG_PARAM_MASS,
        FPEG_PARAM_P_INTAKE, FPEG_PARAM_T_INTAKE, FPEG_PARAM_AFR};
    static const fpeg_param_id nonneg[] = {FPEG_PARAM_LOAD, FPEG_PARAM_C_VISC,
                                           FPEG_PARAM_LHV,
                                           FPEG_PARAM_MIN_CLEARANCE};
    if (fpeg_check_signs(p, positive, sizeof positive / sizeof positive[0],
                         FPEG_RULE_POSITIVE, err, errlen) ||
        fpeg_check_signs(p, nonneg, sizeof nonneg / sizeof nonneg[0],
                         FPEG_RULE_NONNEG, err, errlen))
        return -1;
    if (!(p->gamma > 1.0))
        return fpeg_fail(err, errlen, "gamma must be greater than 1 (got %s)",
                         fpeg_num(p->gamma).s);
    if (!(p->eta_comb >= 0.0 && p->eta_comb <= 1.0))
        return fpeg_fail(err, errlen, "eta_comb must lie in [0, 1] (got %s)",
                         fpeg_num(p->eta_comb).s);
    if (!isnan(p->f_drive) &&
        fpeg_check_sign(p, FPEG_PARAM_F_DRIVE, FPEG_RULE_POSITIVE, err, errlen))
        return -1;
    if (!isnan(p->dp_comb) &&
        fpeg_check_sign(p, FPEG_PARAM_DP_COMB, FPEG_RULE_NONNEG, err, errlen))
        return -1;
    if (!isnan(p->q_comb) &&
        fpeg_check_sign(p, FPEG_PARAM_Q_COMB, FPEG_RULE_NONNEG, err, errlen))
        return -1;
    return 0;
}

/* clearance and compression_ratio: one given, the other derived. */
static int fpeg_resolve_clearance(fpeg_params *p, char *err, size_t errlen)
{
    int have_lc = !isnan(p->clearance), have_cr = !isnan(p->compression_ratio);
    const char *origin = "";
    if (have_cr && !(p->compression_ratio > 1.0))
        return fpeg_fail(err, errlen,
                         "compression_ratio must be greater than 1 (got %s)",
                         fpeg_num(p->compression_ratio).s);
    if (have_lc && !(p->clearance > 0.0))
        return fpeg_fail(err, errlen, "clearance must be positive (got %s m)",
                         fpeg_num(p->clearance).s);
    if (have_lc && have_cr) {
        double cr = p->stroke / p->clearance;
        if (!(fabs(cr - p->compression_ratio) <=
              FPEG_CR_AGREE_TOL * p->compression_ratio))
            return fpeg_fail(err, errlen,
                             "give clearance or compression_ratio, not both "
                             "(clearance = %g m means "
                             "compression_ratio = %.9g, "
                             "but compression_ratio = %.9g was given)",
                             p->clearance, cr, p->compression_ratio);
    } else if (have_cr) {
        p->clearance = p->stroke / p->compression_ratio;
        origin = " (from compression_ratio)";
    } else {
        if (!have_lc) {
            p->clearance = FPEG_DEFAULT_CLEARANCE;
            origin = " (the default)";
        }
        p->compression_ratio = p->stroke / p->clearance;
    }
    if (!(p->clearance < p->stroke))
        return fpeg_fail(err, errlen,
                         "clearance = %s m%s must be less than stroke = %s m",
                         fpeg_num(p->clearance).s, origin,
                         fpeg_num(p->stroke).s);
    return 0;
}

/* dp_comb and q_comb: from the charge when neither is given (MODEL.md),
 * otherwise the one given fixes the other through dp = (gamma-1) Q / Vc. */
static int fpeg_resolve_combustion(fpeg_params *p, char *err, size_t errlen)
{
    int have_dp = !isnan(p->dp_comb), have_q = !isnan(p->q_comb);
    double area = FPEG_PI * p->bore * p->bore / 4.0;
    double v0 = area * p->stroke, vc = area * p->clearance;
    double gm1 = p->gamma - 1.0;
    if (have_dp && have_q) {
        double q = p->dp_comb * vc / gm1;
        double scale = fmax(fabs(q), fabs(p->q_comb));
        if (!(fabs(q - p->q_comb) <= FPEG_COMB_AGREE_TOL * scale))
            return fpeg_fail(err, errlen,
                             "give dp_comb or q_comb, not both (dp_comb = %.9g "
                             "Pa means q_comb = %.9g J at this clearance "
                             "volume, but q_comb = %.9g J was given)",
                             p->dp_comb, q, p->q_comb);
    } else if (have_q) {
        p->dp_comb = gm1 * p->q_comb / vc;
    } else if (have_dp) {
        p->q_comb = p->dp_comb * vc / gm1;
    } else {
        double m_air = p->p_intake * v0 / (FPEG_R_AIR * p->T_intake);
        p->q_comb = p->eta_comb * p->lhv * m_air / p->afr;
        p->dp_comb = gm1 * p->q_comb / vc;
    }
    if (!isfinite(p->q_comb) || !isfinite(p->dp_comb))
        return fpeg_fail(err, errlen,
                         "%s derived from the inputs is not finite "
                         "(dp_comb = %g Pa, q_comb = %g J)",
                         !isfinite(p->q_comb) ? "q_comb" : "dp_comb",
                         p->dp_comb, p->q_comb);
    return 0;
}

/* The sub-model parameters (MODEL.md "Losses and the generator circuit"):
 * choices, signs, and the circuit's equivalent load. */
static int fpeg_resolve_submodels(fpeg_params *p, char *err, size_t errlen)
{
    static const fpeg_param_id choice[] = {
        FPEG_PARAM_COMBUSTION, FPEG_PARAM_HEAT_TRANSFER, FPEG_PARAM_GENERATOR};
    static const fpeg_param_id positive[] = {
        FPEG_PARAM_IGNITION_GAP, FPEG_PARAM_BURN_DURATION, FPEG_PARAM_WIEBE_A,
        FPEG_PARAM_T_WALL};
    static const fpeg_param_id nonneg[] = {
        FPEG_PARAM_WIEBE_M,   FPEG_PARAM_HT_SCALE, FPEG_PARAM_H_WALL,
        FPEG_PARAM_F_COULOMB, FPEG_PARAM_K_E,      FPEG_PARAM_R_COIL,
        FPEG_PARAM_L_COIL,    FPEG_PARAM_R_LOAD};
    for (size_t i = 0; i < sizeof choice / sizeof choice[0]; i++) {
        double v = fpeg_param_value(p, choice[i]);
        if (!fpeg_param_choice_str(choice[i], v))
            return fpeg_fail(err, errlen, "%s: %g names no choice",
                             fpeg_param_table[choice[i]].name, v);
    }
    if (fpeg_check_signs(p, positive, sizeof positive / sizeof positive[0],
                         FPEG_RULE_POSITIVE, err, errlen) ||
        fpeg_check_signs(p, nonneg, sizeof nonneg / sizeof nonneg[0],
                         FPEG_RULE_NONNEG, err, errlen))
        return -1;
    if (!(p->ignition_gap < p->stroke))
        return fpeg_fail(err, errlen,
                         "ignition_gap = %g m must be less than stroke = %g m",
                         p->ignition_gap, p->stroke);
    if (p->generator == FPEG_GENERATOR_CIRCUIT) {
        double r = p->r_coil + p->r_load;
        if (!(r > 0.0))
            return fpeg_fail(err, errlen,
                             "generator: circuit needs r_coil + r_load > 0 "
                             "(got %g ohm)",
                             r);
        /* the circuit's load: the damper it equals at l_coil = 0 (the
         * step's damping cap and zeta use it) */
        p->load = p->k_e * p->k_e / r;
    }
    return 0;
}

int fpeg_params_check_given(const fpeg_params *p,
                            const unsigned char given[FPEG_PARAM_COUNT],
                            char *err, size_t errlen)
{
    if (p->generator == FPEG_GENERATOR_CIRCUIT && given[FPEG_PARAM_LOAD])
        return fpeg_fail(err, errlen,
                         "load: not an input with generator: circuit (the "
                         "circuit's load is k_e^2 / (r_coil + r_load)); give "
                         "k_e, r_coil and r_load instead");
    return 0;
}

int fpeg_params_resolve(fpeg_params *p, char *err, size_t errlen)
{
    fpeg_params r;
    if (err && errlen > 0)
        err[0] = '\0';
    if (!p)
        return fpeg_fail(err, errlen, "no parameters given");
    r = *p; /* *p is only written on success */
    if (fpeg_check_finite(&r, err, errlen) ||
        fpeg_check_ranges(&r, err, errlen) ||
        fpeg_resolve_clearance(&r, err, errlen) ||
        fpeg_resolve_combustion(&r, err, errlen) ||
        fpeg_resolve_submodels(&r, err, errlen))
        return -1;
    if (isnan(r.x0))
        r.x0 = r.stroke - r.clearance;
    else if (!(fabs(r.x0) < r.stroke))
        return fpeg_fail(err, errlen,
                         "x0 = %g m lies outside the cylinders (|x0| must be < "
                         "stroke = %g m)",
                         r.x0, r.stroke);
    /* f_drive stays NaN when not given: the linear model then drives at f_n. */
    *p = r;
    return 0;
}
