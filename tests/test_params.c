/* Parameter table, defaults, validation rules, derivation and suggestions. */
#include "testutil.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "fpeg/params.h"

#define PI 3.14159265358979323846

static int contains(const char *s, const char *sub)
{
    return s && sub && strstr(s, sub) != NULL;
}

/* Resolving p must fail, leave p untouched and name `name` (and `rule`). */
static void expect_invalid(const fpeg_params *in, const char *name,
                           const char *rule, int line)
{
    fpeg_params p = *in;
    char err[256];
    memset(err, 0, sizeof err);
    int rc = fpeg_params_resolve(&p, err, sizeof err);
    CHECK(rc == -1, "line %d: %s accepted", line, name);
    CHECK(contains(err, name), "line %d: message '%s' lacks '%s'", line, err,
          name);
    if (rule)
        CHECK(contains(err, rule), "line %d: message '%s' lacks '%s'", line,
              err, rule);
    CHECK(memcmp(&p, in, sizeof p) == 0, "line %d: p changed on error", line);
}

#define INVALID(p, name, rule) expect_invalid(&(p), name, rule, __LINE__)

static void test_table(void)
{
    static const char *const names[] = {
        "bore",          "stroke",       "clearance",     "compression_ratio",
        "mass",          "load",         "c_visc",        "p_intake",
        "T_intake",      "gamma",        "afr",           "lhv",
        "eta_comb",      "dp_comb",      "q_comb",        "x0",
        "min_clearance", "f_drive",      "combustion",    "heat_transfer",
        "generator",     "ignition_gap", "burn_duration", "wiebe_a",
        "wiebe_m",       "T_wall",       "ht_scale",      "h_wall",
        "f_coulomb",     "k_e",          "r_coil",        "l_coil",
        "r_load",        "gamma_model"};
    CHECK(sizeof names / sizeof names[0] == FPEG_PARAM_COUNT, "count %d",
          (int)FPEG_PARAM_COUNT);
    for (int i = 0; i < FPEG_PARAM_COUNT; i++) {
        const fpeg_param_info *info = fpeg_param_info_get((fpeg_param_id)i);
        CHECK(info != NULL, "info %d", i);
        if (!info)
            continue;
        CHECK(strcmp(info->name, names[i]) == 0, "name %d: %s", i, info->name);
        CHECK(fpeg_param_find(names[i]) == i, "find %s", names[i]);
        CHECK(info->long_name && info->long_name[0], "long name %d", i);
        CHECK(info->offset == (size_t)i * sizeof(double), "offset %d", i);
    }
    CHECK(fpeg_param_info_get(FPEG_PARAM_COUNT) == NULL, "out of range");
    CHECK(fpeg_param_info_get((fpeg_param_id)-1) == NULL, "negative");
    CHECK(fpeg_param_find("strok") == -1, "unknown");
    CHECK(fpeg_param_find("") == -1, "empty");
    CHECK(fpeg_param_find(NULL) == -1, "NULL");
    CHECK(fpeg_param_find("Stroke") == -1, "case-sensitive");

    CHECK(offsetof(fpeg_params, x0) ==
              fpeg_param_info_get(FPEG_PARAM_X0)->offset,
          "x0 offset");
    CHECK(fpeg_param_info_get(FPEG_PARAM_STROKE)->dim == FPEG_DIM_LENGTH,
          "dim");
    CHECK(fpeg_param_info_get(FPEG_PARAM_LOAD)->dim == FPEG_DIM_DAMPING, "dim");
    CHECK(fpeg_param_info_get(FPEG_PARAM_T_INTAKE)->dim == FPEG_DIM_TEMPERATURE,
          "dim");
    CHECK(strcmp(fpeg_dim_si_unit(FPEG_DIM_DAMPING), "N s/m") == 0, "si");
    CHECK(strcmp(fpeg_dim_si_unit(FPEG_DIM_PRESSURE), "Pa") == 0, "si");
    CHECK(strcmp(fpeg_dim_si_unit(FPEG_DIM_SPECIFIC_ENERGY), "J/kg") == 0,
          "si");

    /* ref and value address the same field as the struct member. */
    fpeg_params p;
    fpeg_params_default(&p);
    *fpeg_param_ref(&p, FPEG_PARAM_MASS) = 4.615;
    CHECK(p.mass == 4.615, "ref writes mass");
    p.gamma = 1.2385;
    CHECK(fpeg_param_value(&p, FPEG_PARAM_GAMMA) == 1.2385, "value");
    CHECK(fpeg_param_ref(&p, FPEG_PARAM_COUNT) == NULL, "ref range");
    CHECK(isnan(fpeg_param_value(&p, FPEG_PARAM_COUNT)), "value range");
    CHECK(fpeg_param_ref(NULL, FPEG_PARAM_BORE) == NULL, "ref NULL");
}

static void test_defaults(void)
{
    fpeg_params p;
    fpeg_params_default(&p);
    CHECK(p.bore == 0.0525 && p.stroke == 0.035 && p.mass == 5.0, "geometry");
    CHECK(p.load == 395.0 && p.c_visc == 0.0, "damping");
    CHECK(p.p_intake == 101325.0 && p.T_intake == 298.15, "charge");
    CHECK(p.gamma == 1.3 && p.afr == 14.7 && p.lhv == 44e6 && p.eta_comb == 1.0,
          "fuel");
    CHECK(p.min_clearance == 0.0005, "min_clearance");
    CHECK(isnan(p.clearance) && isnan(p.compression_ratio) &&
              isnan(p.dp_comb) && isnan(p.q_comb) && isnan(p.x0) &&
              isnan(p.f_drive),
          "derived fields not given");
    for (int i = 0; i < FPEG_PARAM_COUNT; i++) {
        const fpeg_param_info *info = fpeg_param_info_get((fpeg_param_id)i);
        double v = fpeg_param_value(&p, (fpeg_param_id)i);
        CHECK((isnan(v) && isnan(info->def)) || v == info->def, "default %s",
              info->name);
    }

    char err[256];
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    CHECK(p.clearance == 0.0027, "clearance %.17g", p.clearance);
    CHECK_REL(p.compression_ratio, 0.035 / 0.0027, 1e-15);
    CHECK_REL(p.x0, 0.035 - 0.0027, 1e-15);
    CHECK(isnan(p.f_drive), "f_drive stays NaN");
    double A = PI * 0.0525 * 0.0525 / 4.0;
    double m_air = 101325.0 * A * 0.035 / (287.05 * 298.15);
    double Q = 44e6 * m_air / 14.7;
    CHECK_REL(p.q_comb, Q, 1e-13);
    CHECK_REL(p.dp_comb, 0.3 * Q / (A * 0.0027), 1e-13);
}

static void test_invalid(void)
{
    fpeg_params d, p;
    fpeg_params_default(&d);

    p = d;
    p.clearance = 0.04;
    INVALID(p, "clearance", "less than stroke");
    {
        char err[256];
        fpeg_params q = p;
        fpeg_params_resolve(&q, err, sizeof err);
        CHECK(contains(err, "clearance = 0.04 m") &&
                  contains(err, "stroke = 0.035 m"),
              "message '%s'", err);
    }
    p = d;
    p.clearance = 0.035;
    INVALID(p, "clearance", "stroke");
    p = d;
    p.clearance = 0.0;
    INVALID(p, "clearance", "positive");
    p = d;
    p.clearance = -0.0012;
    INVALID(p, "clearance", "positive");
    p = d;
    p.stroke = 0.0021;
    INVALID(p, "clearance", "stroke");
    p = d;
    p.bore = -0.01;
    INVALID(p, "bore", "positive");
    {
        char err[256];
        fpeg_params q = p;
        fpeg_params_resolve(&q, err, sizeof err);
        CHECK(contains(err, "-0.01 m"), "message '%s'", err);
    }
    p = d;
    p.bore = 0.0;
    INVALID(p, "bore", "positive");
    p = d;
    p.stroke = 0.0;
    INVALID(p, "stroke", "positive");
    p = d;
    p.stroke = -0.035;
    INVALID(p, "stroke", "positive");
    p = d;
    p.mass = 0.0;
    INVALID(p, "mass", "positive");
    p = d;
    p.mass = -2.385;
    INVALID(p, "mass", "positive");
    p = d;
    p.gamma = 0.9;
    INVALID(p, "gamma", "greater than 1");
    p = d;
    p.gamma = 1.0;
    INVALID(p, "gamma", "greater than 1");
    p = d;
    p.load = -3.85;
    INVALID(p, "load", "negative");
    p = d;
    p.c_visc = -0.125;
    INVALID(p, "c_visc", "negative");
    p = d;
    p.p_intake = 0.0;
    INVALID(p, "p_intake", "positive");
    p = d;
    p.T_intake = -12.5;
    INVALID(p, "T_intake", "positive");
    p = d;
    p.afr = 0.0;
    INVALID(p, "afr", "positive");
    p = d;
    p.lhv = -44e6;
    INVALID(p, "lhv", "negative");
    p = d;
    p.eta_comb = 1.0385;
    INVALID(p, "eta_comb", "[0, 1]");
    p = d;
    p.eta_comb = -0.25;
    INVALID(p, "eta_comb", "[0, 1]");
    p = d;
    p.min_clearance = -0.0005;
    INVALID(p, "min_clearance", "negative");
    p = d;
    p.f_drive = 0.0;
    INVALID(p, "f_drive", "positive");
    p = d;
    p.f_drive = -16.5;
    INVALID(p, "f_drive", "positive");
    p = d;
    p.dp_comb = -1.25e6;
    INVALID(p, "dp_comb", "negative");
    p = d;
    p.q_comb = -26.85;
    INVALID(p, "q_comb", "negative");
    p = d;
    p.compression_ratio = 0.85;
    INVALID(p, "compression_ratio", "greater than 1");
    p = d;
    p.compression_ratio = 1.0;
    INVALID(p, "compression_ratio", "greater than 1");

    p = d;
    p.x0 = 0.04;
    INVALID(p, "x0", "outside");
    {
        char err[256];
        fpeg_params q = p;
        fpeg_params_resolve(&q, err, sizeof err);
        CHECK(contains(err, "x0 = 0.04 m") && contains(err, "stroke = 0.035 m"),
              "message '%s'", err);
    }
    p = d;
    p.x0 = -0.035;
    INVALID(p, "x0", "outside");
    p = d;
    p.x0 = 0.035;
    INVALID(p, "x0", "outside");

    /* Non-finite values: inf anywhere, NaN where the default is a number. */
    p = d;
    p.mass = NAN;
    INVALID(p, "mass", "not finite (nan)");
    p = d;
    p.bore = INFINITY;
    INVALID(p, "bore", "not finite (inf)");
    p = d;
    p.stroke = -INFINITY;
    INVALID(p, "stroke", "not finite (-inf)");
    p = d;
    p.gamma = NAN;
    INVALID(p, "gamma", "not finite");
    p = d;
    p.T_intake = NAN;
    INVALID(p, "T_intake", "not finite");
    p = d;
    p.eta_comb = NAN;
    INVALID(p, "eta_comb", "not finite");
    p = d;
    p.load = INFINITY;
    INVALID(p, "load", "not finite");
    p = d;
    p.clearance = INFINITY;
    INVALID(p, "clearance", "not finite");
    p = d;
    p.compression_ratio = -INFINITY;
    INVALID(p, "compression_ratio", "not finite");
    p = d;
    p.q_comb = INFINITY;
    INVALID(p, "q_comb", "not finite");
    p = d;
    p.dp_comb = INFINITY;
    INVALID(p, "dp_comb", "not finite");
    p = d;
    p.x0 = -INFINITY;
    INVALID(p, "x0", "not finite");
    p = d;
    p.f_drive = INFINITY;
    INVALID(p, "f_drive", "not finite");
    p = d;
    p.min_clearance = NAN;
    INVALID(p, "min_clearance", "not finite");

    /* clearance and compression_ratio both given and disagreeing. */
    p = d;
    p.clearance = 0.0031;
    p.compression_ratio = 13.0;
    INVALID(p, "clearance", "not both");
    INVALID(p, "compression_ratio", NULL);
    /* ... and dp_comb with q_comb. */
    p = d;
    p.dp_comb = 12.5e6;
    p.q_comb = 268.5;
    INVALID(p, "dp_comb", "not both");
    INVALID(p, "q_comb", NULL);

    /* Derived values that overflow are refused, not passed on. */
    p = d;
    p.lhv = 1e308;
    p.p_intake = 1e300;
    INVALID(p, "q_comb", "not finite");

    /* A short buffer gets a truncated, terminated message; NULL is allowed. */
    {
        char small[8];
        p = d;
        p.mass = -1.5;
        memset(small, 'x', sizeof small);
        CHECK(fpeg_params_resolve(&p, small, sizeof small) == -1, "small");
        CHECK(small[7] == '\0' && strncmp(small, "mass mu", 7) == 0,
              "small '%.8s'", small);
        CHECK(fpeg_params_resolve(&p, NULL, 0) == -1, "NULL err");
        CHECK(fpeg_params_resolve(NULL, small, sizeof small) == -1, "NULL p");
    }
}

static void test_alternatives(void)
{
    fpeg_params d, p;
    char err[256];
    fpeg_params_default(&d);

    /* compression_ratio given: clearance = stroke / CR. */
    p = d;
    p.compression_ratio = 11.385;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    CHECK_REL(p.clearance, 0.035 / 11.385, 1e-15);
    CHECK(p.compression_ratio == 11.385, "CR kept");
    CHECK_REL(p.x0, 0.035 - 0.035 / 11.385, 1e-15);

    /* clearance given: CR = stroke / clearance. */
    p = d;
    p.clearance = 0.002385;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    CHECK_REL(p.compression_ratio, 0.035 / 0.002385, 1e-15);

    /* Both, consistent: accepted unchanged. */
    p = d;
    p.clearance = 0.0025;
    p.compression_ratio = 0.035 / 0.0025;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    CHECK(p.clearance == 0.0025, "clearance kept");
    /* Agreement to 1e-12 relative, not more. */
    p = d;
    p.clearance = 0.0025;
    p.compression_ratio = 14.0 * (1.0 + 3e-13);
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    p = d;
    p.clearance = 0.0025;
    p.compression_ratio = 14.0 * (1.0 + 3e-11);
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == -1, "3e-11 off");

    /* q_comb given overrides the charge derivation. */
    p = d;
    p.q_comb = 187.25;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    double A = PI * 0.0525 * 0.0525 / 4.0, Vc = A * 0.0027;
    CHECK(p.q_comb == 187.25, "q kept");
    CHECK_REL(p.dp_comb, 0.3 * 187.25 / Vc, 1e-13);

    /* dp_comb given: q = dp Vc / (gamma - 1). */
    p = d;
    p.dp_comb = 9.615e6;
    p.gamma = 1.385;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    CHECK(p.dp_comb == 9.615e6, "dp kept");
    CHECK_REL(p.q_comb, 9.615e6 * Vc / 0.385, 1e-13);

    /* Both, consistent to 1e-9: accepted. */
    p = d;
    p.q_comb = 187.25;
    p.dp_comb = 0.3 * 187.25 / Vc * (1.0 + 2e-10);
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    /* Zero heat is allowed (a motored case). */
    p = d;
    p.q_comb = 0.0;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    CHECK(p.dp_comb == 0.0, "dp %.6g", p.dp_comb);
    p = d;
    p.eta_comb = 0.0;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    CHECK(p.q_comb == 0.0 && p.dp_comb == 0.0, "eta 0");

    /* Charge derivation with non-default inputs. */
    p = d;
    p.p_intake = 1.385e5;
    p.T_intake = 312.5;
    p.afr = 15.25;
    p.lhv = 42.5e6;
    p.eta_comb = 0.925;
    p.bore = 0.04815;
    p.gamma = 1.3385;
    p.compression_ratio = 9.75;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    {
        double a = PI * 0.04815 * 0.04815 / 4.0, lc = 0.035 / 9.75;
        double m_air = 1.385e5 * a * 0.035 / (287.05 * 312.5);
        double q = 0.925 * 42.5e6 * m_air / 15.25;
        CHECK_REL(p.q_comb, q, 1e-13);
        CHECK_REL(p.dp_comb, 0.3385 * q / (a * lc), 1e-13);
    }

    /* x0 given, inside: kept. */
    p = d;
    p.x0 = -0.02385;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    CHECK(p.x0 == -0.02385, "x0 kept");
    p = d;
    p.f_drive = 17.25;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    CHECK(p.f_drive == 17.25, "f_drive kept");
}

static void test_idempotent(void)
{
    fpeg_params cases[5];
    char err[256];
    for (int i = 0; i < 5; i++)
        fpeg_params_default(&cases[i]);
    cases[1].compression_ratio = 11.385;
    cases[2].clearance = 0.002385;
    cases[2].q_comb = 187.25;
    cases[3].compression_ratio = 7.3;
    cases[3].dp_comb = 9.615e6;
    cases[3].x0 = 0.0125;
    cases[3].f_drive = 12.5;
    cases[4].bore = 0.0615;
    cases[4].gamma = 1.385;
    cases[4].p_intake = 1.5e5;
    for (int i = 0; i < 5; i++) {
        fpeg_params once = cases[i], twice;
        CHECK(fpeg_params_resolve(&once, err, sizeof err) == 0, "case %d: %s",
              i, err);
        twice = once;
        CHECK(fpeg_params_resolve(&twice, err, sizeof err) == 0, "case %d: %s",
              i, err);
        CHECK(memcmp(&once, &twice, sizeof once) == 0, "case %d not idempotent",
              i);
        fpeg_params thrice = twice;
        CHECK(fpeg_params_resolve(&thrice, err, sizeof err) == 0, "case %d", i);
        CHECK(memcmp(&once, &thrice, sizeof once) == 0, "case %d third", i);
    }
}

static void test_suggest(void)
{
    const char *s;
    s = fpeg_param_suggest("strok");
    CHECK(s && strcmp(s, "stroke") == 0, "strok -> %s", s ? s : "NULL");
    s = fpeg_param_suggest("p_intak");
    CHECK(s && strcmp(s, "p_intake") == 0, "p_intak -> %s", s ? s : "NULL");
    s = fpeg_param_suggest("xyzzyq");
    CHECK(s == NULL, "xyzzyq -> %s", s ? s : "NULL");
    s = fpeg_param_suggest("t_intake");
    CHECK(s && strcmp(s, "T_intake") == 0, "t_intake -> %s", s ? s : "NULL");
    s = fpeg_param_suggest("compresion_ratio");
    CHECK(s && strcmp(s, "compression_ratio") == 0, "-> %s", s ? s : "NULL");
    s = fpeg_param_suggest("gmama"); /* a transposition */
    CHECK(s && strcmp(s, "gamma") == 0, "gmama -> %s", s ? s : "NULL");
    s = fpeg_param_suggest("mas");
    CHECK(s && strcmp(s, "mass") == 0, "mas -> %s", s ? s : "NULL");
    s = fpeg_param_suggest("cvisc");
    CHECK(s && strcmp(s, "c_visc") == 0, "cvisc -> %s", s ? s : "NULL");
    CHECK(fpeg_param_suggest("") == NULL, "empty");
    CHECK(fpeg_param_suggest(NULL) == NULL, "NULL");
    CHECK(fpeg_param_suggest("q") == NULL, "single letter");
    CHECK(fpeg_param_suggest("temperature") == NULL, "far word");
    /* three edits from "mass" is too far for a four-letter word */
    CHECK(fpeg_param_suggest("mxxx") == NULL, "mxxx");

    static const char *const words[] = {"linear", "ideal", "otto", "realgas"};
    s = fpeg_suggest("idael", words, 4);
    CHECK(s && strcmp(s, "ideal") == 0, "idael -> %s", s ? s : "NULL");
    s = fpeg_suggest("real_gas", words, 4);
    CHECK(s && strcmp(s, "realgas") == 0, "real_gas -> %s", s ? s : "NULL");
    CHECK(fpeg_suggest("xyz", words, 4) == NULL, "xyz");
    CHECK(fpeg_suggest("otto", words, 0) == NULL, "n = 0");
    /* An adjacent transposition is one edit (Damerau), so "bacd" (1) beats
     * "abxy" (2 substitutions), which would tie with it under Levenshtein. */
    static const char *const pair[] = {"abxy", "bacd"};
    s = fpeg_suggest("abcd", pair, 2);
    CHECK(s && strcmp(s, "bacd") == 0, "abcd -> %s", s ? s : "NULL");
    /* A case-only change is the nearest of all ("kpa" -> "kPa", not "Pa"). */
    static const char *const pres[] = {"Pa", "kPa", "hPa"};
    s = fpeg_suggest("kpa", pres, 3);
    CHECK(s && strcmp(s, "kPa") == 0, "kpa -> %s", s ? s : "NULL");
}

int main(void)
{
    test_table();
    test_defaults();
    test_invalid();
    test_alternatives();
    test_idempotent();
    test_suggest();
    return fpeg_test_finish("test_params");
}
