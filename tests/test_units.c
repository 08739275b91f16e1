/* Unit parsing: every unit, spacing variants, dimension errors, suggestions,
 * malformed numbers, and *value untouched on error. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "fpeg/params.h"

#define SENTINEL -7.77e77

static int contains(const char *s, const char *sub)
{
    return strstr(s, sub) != NULL;
}

static void ok_at(const char *text, fpeg_dim dim, double expect, int line)
{
    double v = SENTINEL;
    char err[256] = "";
    int rc = fpeg_unit_parse(text, dim, &v, err, sizeof err);
    CHECK(rc == 0, "line %d: '%s' refused: %s", line, text, err);
    CHECK(fpeg_test_rel(v, expect) <= 1e-14,
          "line %d: '%s' -> %.17g, expected %.17g", line, text, v, expect);
}

/* Must fail with a message containing each of up to two fragments. */
static void bad_at(const char *text, fpeg_dim dim, const char *frag1,
                   const char *frag2, int line)
{
    double v = SENTINEL;
    char err[256] = "";
    int rc = fpeg_unit_parse(text, dim, &v, err, sizeof err);
    CHECK(rc == -1, "line %d: '%s' accepted (%.17g)", line, text, v);
    CHECK(v == SENTINEL, "line %d: '%s' wrote the value", line, text);
    CHECK(err[0] != '\0', "line %d: '%s' gave no message", line, text);
    if (frag1)
        CHECK(contains(err, frag1), "line %d: '%s': message '%s' lacks '%s'",
              line, text, err, frag1);
    if (frag2)
        CHECK(contains(err, frag2), "line %d: '%s': message '%s' lacks '%s'",
              line, text, err, frag2);
}

#define OK(text, dim, expect)  ok_at(text, FPEG_DIM_##dim, expect, __LINE__)
#define BAD(text, dim, f1, f2) bad_at(text, FPEG_DIM_##dim, f1, f2, __LINE__)

static void test_units_each(void)
{
    OK("2.385 m", LENGTH, 2.385);
    OK("2.385 cm", LENGTH, 2.385e-2);
    OK("35mm", LENGTH, 0.035);
    OK("35 mm", LENGTH, 0.035);
    OK("23.85 um", LENGTH, 23.85e-6);
    OK("23.85 \xc2\xb5m", LENGTH, 23.85e-6); /* micro sign */
    OK("23.85 \xce\xbcm", LENGTH, 23.85e-6); /* Greek mu */
    OK("2.385 in", LENGTH, 2.385 * 0.0254);

    OK("2.385 Pa", PRESSURE, 2.385);
    OK("120kPa", PRESSURE, 1.2e5);
    OK("2.385 MPa", PRESSURE, 2.385e6);
    OK("1.2bar", PRESSURE, 1.2e5);
    OK("238.5 mbar", PRESSURE, 238.5e2);
    OK("1.385 atm", PRESSURE, 1.385 * 101325.0);
    OK("23.85 psi", PRESSURE, 23.85 * 6894.757293168);

    OK("298.15 K", TEMPERATURE, 298.15);
    OK("25degC", TEMPERATURE, 298.15);
    OK("23.85 degC", TEMPERATURE, 23.85 + 273.15);
    OK("23.85 \xc2\xb0"
       "C",
       TEMPERATURE, 23.85 + 273.15);
    OK("-40 degF", TEMPERATURE, 233.15);
    OK("77.9 degF", TEMPERATURE, (77.9 - 32.0) * 5.0 / 9.0 + 273.15);

    OK("5kg", MASS, 5.0);
    OK("500 g", MASS, 0.5);
    OK("2.385 kg", MASS, 2.385);

    OK("395 N s/m", DAMPING, 395.0);
    OK("395 N  s/m", DAMPING, 395.0);
    OK("395 Ns/m", DAMPING, 395.0);
    OK("395 N*s/m", DAMPING, 395.0);
    OK("395 N.s/m", DAMPING, 395.0);
    OK("238.5 kg/s", DAMPING, 238.5);
    OK("0.2385 kN s/m", DAMPING, 238.5);

    OK("2.385 J", ENERGY, 2.385);
    OK("2.385 kJ", ENERGY, 2385.0);
    OK("2.385 MJ", ENERGY, 2.385e6);

    OK("2.385 J/kg", SPECIFIC_ENERGY, 2.385);
    OK("43.85 kJ/kg", SPECIFIC_ENERGY, 43850.0);
    OK("44 MJ/kg", SPECIFIC_ENERGY, 44e6);

    OK("16.83 Hz", FREQUENCY, 16.83);
    OK("2.385 kHz", FREQUENCY, 2385.0);

    OK("2.385 s", TIME, 2.385);
    OK("23.85 ms", TIME, 0.02385);
    OK("23.85 us", TIME, 23.85e-6);

    OK("2.385 m/s", VELOCITY, 2.385);
    OK("23.85 km/h", VELOCITY, 23.85 / 3.6);

    OK("2.385 W", POWER, 2.385);
    OK("2.385 kW", POWER, 2385.0);
    OK("2.385 MW", POWER, 2.385e6);

    OK("23.85 %", NONE, 0.2385);
    OK("23.85%", NONE, 0.2385);
    OK("1.385", NONE, 1.385);
}

static void test_numbers_and_spaces(void)
{
    OK("0.0525", LENGTH, 0.0525); /* bare number = SI */
    OK("1e-3", LENGTH, 1e-3);
    OK("-2", LENGTH, -2.0);
    OK(".5", MASS, 0.5);
    OK("+2.385", MASS, 2.385);
    OK("2.385E2 g", MASS, 0.2385);
    OK("  35 mm  ", LENGTH, 0.035);
    OK("\t35\tmm\n", LENGTH, 0.035);
    OK("35   mm", LENGTH, 0.035);
    OK("  1.2 bar", PRESSURE, 1.2e5);
    OK("395   N   s/m  ", DAMPING, 395.0);
    OK("101325", PRESSURE, 101325.0);
}

static void test_errors(void)
{
    /* Wrong dimension: says which dimension the unit has and which is needed.
     */
    BAD("35 bar", LENGTH, "unit 'bar' is a pressure", "a length is needed");
    BAD("35 bar", LENGTH, "(m, mm, cm, um)", NULL);
    BAD("5 kg", LENGTH, "a mass", "a length");
    BAD("25 mm", TEMPERATURE, "a length", "a temperature");
    BAD("395 kg/s", MASS, "damping", "a mass");
    BAD("44 MJ", SPECIFIC_ENERGY, "an energy", "a specific energy");
    BAD("20 ms", FREQUENCY, "a time", "a frequency");
    BAD("13 %", LENGTH, "dimensionless", "a length");
    BAD("13 mm", NONE, "a length", "dimensionless");

    /* Unknown unit, with a suggestion where one is close. */
    BAD("35 mmm", LENGTH, "unknown unit 'mmm'", "(did you mean 'mm'?)");
    BAD("1.2 kpa", PRESSURE, "unknown unit 'kpa'", "did you mean 'kPa'?");
    BAD("1.2 barr", PRESSURE, "unknown unit 'barr'", "did you mean 'bar'?");
    BAD("25 C", TEMPERATURE, "unknown unit 'C'", "did you mean 'degC'?");
    BAD("395 N s/mm", DAMPING, "unknown unit 'N s/mm'",
        "did you mean 'N s/m'?");
    BAD("35 parsecs", LENGTH, "unknown unit 'parsecs'", "(m, mm, cm, um)");
    {
        double v = SENTINEL;
        char err[256];
        fpeg_unit_parse("35 furlongs", FPEG_DIM_LENGTH, &v, err, sizeof err);
        CHECK(!contains(err, "did you mean"), "no suggestion: '%s'", err);
    }

    /* Garbage and non-finite numbers. */
    BAD("abc", LENGTH, "not a number", NULL);
    BAD("", LENGTH, NULL, NULL);
    BAD("   ", LENGTH, NULL, NULL);
    BAD("3..5", LENGTH, "not a number", NULL);
    BAD("3..5 mm", LENGTH, "not a number", NULL);
    BAD("1,5", LENGTH, "not a number", NULL);
    BAD("mm", LENGTH, "not a number", NULL);
    BAD("nan", LENGTH, "not a finite number", NULL);
    BAD("inf mm", LENGTH, "not a finite number", NULL);
    BAD("-infinity", PRESSURE, "not a finite number", NULL);
    BAD("1e999", PRESSURE, "not a finite number", NULL);
    BAD("1e308 MPa", PRESSURE, "not a finite number", NULL);
    BAD("3 4 mm", LENGTH, "not a number", NULL);

    /* NULL text and a NULL error buffer are handled. */
    {
        double v = SENTINEL;
        CHECK(fpeg_unit_parse(NULL, FPEG_DIM_LENGTH, &v, NULL, 0) == -1,
              "NULL");
        CHECK(fpeg_unit_parse("35 bar", FPEG_DIM_LENGTH, &v, NULL, 0) == -1,
              "NULL err");
        CHECK(v == SENTINEL, "value untouched");
        char small[6];
        CHECK(fpeg_unit_parse("35 bar", FPEG_DIM_LENGTH, &v, small,
                              sizeof small) == -1,
              "small");
        CHECK(small[5] == '\0' && strcmp(small, "unit ") == 0, "small '%s'",
              small);
    }
}

static void test_display(void)
{
    char buf[64];
    double sc, off;
    CHECK(strcmp(fpeg_display_format(buf, sizeof buf, FPEG_DIM_LENGTH, NULL,
                                     0.0352),
                 "35.2 mm") == 0,
          "%s", buf);
    CHECK(strcmp(fpeg_display_format(buf, sizeof buf, FPEG_DIM_PRESSURE, NULL,
                                     1.2385e5),
                 "1.2385 bar") == 0,
          "%s", buf);
    CHECK(strcmp(fpeg_display_format(buf, sizeof buf, FPEG_DIM_NONE, "eta_comb",
                                     0.5),
                 "50 %") == 0,
          "%s", buf);
    CHECK(strcmp(fpeg_display_format(buf, sizeof buf, FPEG_DIM_POWER, NULL,
                                     2964.5),
                 "2964.5 W") == 0,
          "%s", buf);
    CHECK(strcmp(fpeg_display_unit(FPEG_DIM_TEMPERATURE, NULL, &sc, &off),
                 "degC") == 0 &&
              sc == 1.0 && off == -273.15,
          "temperature display");
    CHECK(fpeg_display_unit(FPEG_DIM_MASS, "mass", &sc, &off) == NULL &&
              sc == 1.0 && off == 0.0,
          "kg is already the display unit");
}

/* Bare numbers implausible for their quantity warn; a unit, a plausible
 * value or 0 never does (issue 13, 2.2). */
static void test_plausible(void)
{
    char msg[160];
    static const struct {
        const char *text;
        fpeg_dim dim;
        const char *name, *want; /* want NULL: no warning */
    } t[] = {
        {"30", FPEG_DIM_LENGTH, "stroke", "stroke = 30 m; did you mean 30 mm?"},
        {" 52.5 ", FPEG_DIM_LENGTH, "bore",
         "bore = 52.5 m; did you mean 52.5 mm?"},
        {"-36", FPEG_DIM_LENGTH, "x0", "x0 = -36 m; did you mean -36 mm?"},
        {"1.2", FPEG_DIM_PRESSURE, "p_intake",
         "p_intake = 1.2 Pa; did you mean 1.2 bar?"},
        {"120", FPEG_DIM_PRESSURE, "p_intake",
         "p_intake = 120 Pa; did you mean 120 kPa?"},
        {"25", FPEG_DIM_TEMPERATURE, "T_intake",
         "T_intake = 25 K; did you mean 25 degC?"},
        {"5000", FPEG_DIM_MASS, "mass", "mass = 5000 kg; did you mean 5000 g?"},
        {"44", FPEG_DIM_SPECIFIC_ENERGY, "lhv",
         "lhv = 44 J/kg; did you mean 44 MJ/kg?"},
        {"50", FPEG_DIM_NONE, "eta_comb", "eta_comb = 50; did you mean 50 %?"},
        {"30", FPEG_DIM_LENGTH, NULL, "value = 30 m; did you mean 30 mm?"},
        {"2", FPEG_DIM_TIME, "burn_duration",
         "burn_duration = 2 s; did you mean 2 ms?"},
        {"0.002", FPEG_DIM_TIME, "burn_duration", NULL},
        {"60", FPEG_DIM_TIME, "t_max", NULL},
        {"30 mm", FPEG_DIM_LENGTH, "stroke", NULL},
        {"30m", FPEG_DIM_LENGTH, "stroke", NULL},
        {"0.035", FPEG_DIM_LENGTH, "stroke", NULL},
        {"1", FPEG_DIM_LENGTH, "stroke", NULL},
        {"0", FPEG_DIM_PRESSURE, "dp_comb", NULL},
        {"101325", FPEG_DIM_PRESSURE, "p_intake", NULL},
        {"1.2bar", FPEG_DIM_PRESSURE, "p_intake", NULL},
        {"298.15", FPEG_DIM_TEMPERATURE, "T_intake", NULL},
        {"0.5", FPEG_DIM_NONE, "eta_comb", NULL},
        {"50", FPEG_DIM_NONE, "afr", NULL},
        {"30", FPEG_DIM_NONE, "compression_ratio", NULL},
        {"2500", FPEG_DIM_DAMPING, "load", NULL},
        {"abc", FPEG_DIM_LENGTH, "stroke", NULL},
    };
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
        int w = fpeg_unit_plausible(t[i].text, t[i].dim, t[i].name, msg,
                                    sizeof msg);
        if (t[i].want)
            CHECK(w == 1 && strcmp(msg, t[i].want) == 0, "'%s': %d '%s'",
                  t[i].text, w, msg);
        else
            CHECK(w == 0 && msg[0] == '\0', "'%s' warned: '%s'", t[i].text,
                  msg);
    }
    CHECK(fpeg_unit_plausible(NULL, FPEG_DIM_LENGTH, "stroke", NULL, 0) == 0 &&
              fpeg_unit_plausible("30", FPEG_DIM_LENGTH, "stroke", NULL, 0) ==
                  1,
          "NULL text and buffer");
}

int main(void)
{
    test_display();
    test_plausible();
    test_units_each();
    test_numbers_and_spaces();
    test_errors();
    return fpeg_test_finish("test_units");
}
