/* fpeg: reading a value with a unit ("35 mm", "1.2bar", "25degC") into SI.
 * Units are converted here, at the edge; the library is SI throughout
 * (MODEL.md).  Conversion factors: NIST SP 811 (2008), appendix B. */
#include "fpeg/params.h"

#include "fail.h"
#include "fpeg/error.h"
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define fpeg_unit_fail(err, errlen, ...)                                       \
    fpeg_failf(err, errlen, FPEG_EINVAL, __VA_ARGS__)

typedef struct {
    fpeg_dim dim;
    const char *spelling; /* compared with spaces removed */
    double scale;         /* SI = value * scale + offset */
    double offset;
} fpeg_unit;

#define FPEG_INCH            0.0254         /* m, exact */
#define FPEG_ATM             101325.0       /* Pa, exact */
#define FPEG_PSI             6894.757293168 /* Pa, lbf/in^2 */
#define FPEG_CELSIUS_ZERO    273.15         /* K */
#define FPEG_FAHRENHEIT_K    (5.0 / 9.0)
#define FPEG_FAHRENHEIT_ZERO (FPEG_CELSIUS_ZERO - 32.0 * FPEG_FAHRENHEIT_K)

/* Per dimension, the first spellings are the ones shown in hints.  "\xc2\xb5"
 * is the micro sign, "\xce\xbc" Greek mu, "\xc2\xb0" the degree sign and
 * "\xc2\xb7" the middle dot, all UTF-8. */
static const fpeg_unit fpeg_units[] = {
    {FPEG_DIM_NONE, "%", 0.01, 0.0},

    {FPEG_DIM_LENGTH, "m", 1.0, 0.0},
    {FPEG_DIM_LENGTH, "mm", 1e-3, 0.0},
    {FPEG_DIM_LENGTH, "cm", 1e-2, 0.0},
    {FPEG_DIM_LENGTH, "um", 1e-6, 0.0},
    {FPEG_DIM_LENGTH, "\xc2\xb5m", 1e-6, 0.0},
    {FPEG_DIM_LENGTH, "\xce\xbcm", 1e-6, 0.0},
    {FPEG_DIM_LENGTH, "in", FPEG_INCH, 0.0},
    {FPEG_DIM_LENGTH, "km", 1e3, 0.0},

    {FPEG_DIM_PRESSURE, "Pa", 1.0, 0.0},
    {FPEG_DIM_PRESSURE, "kPa", 1e3, 0.0},
    {FPEG_DIM_PRESSURE, "MPa", 1e6, 0.0},
    {FPEG_DIM_PRESSURE, "bar", 1e5, 0.0},
    {FPEG_DIM_PRESSURE, "mbar", 1e2, 0.0},
    {FPEG_DIM_PRESSURE, "hPa", 1e2, 0.0},
    {FPEG_DIM_PRESSURE, "atm", FPEG_ATM, 0.0},
    {FPEG_DIM_PRESSURE, "psi", FPEG_PSI, 0.0},

    {FPEG_DIM_TEMPERATURE, "K", 1.0, 0.0},
    {FPEG_DIM_TEMPERATURE, "degC", 1.0, FPEG_CELSIUS_ZERO},
    {FPEG_DIM_TEMPERATURE,
     "\xc2\xb0"
     "C",
     1.0, FPEG_CELSIUS_ZERO},
    {FPEG_DIM_TEMPERATURE, "degF", FPEG_FAHRENHEIT_K, FPEG_FAHRENHEIT_ZERO},
    {FPEG_DIM_TEMPERATURE,
     "\xc2\xb0"
     "F",
     FPEG_FAHRENHEIT_K, FPEG_FAHRENHEIT_ZERO},

    {FPEG_DIM_MASS, "kg", 1.0, 0.0},
    {FPEG_DIM_MASS, "g", 1e-3, 0.0},

    {FPEG_DIM_DAMPING, "N s/m", 1.0, 0.0},
    {FPEG_DIM_DAMPING, "kg/s", 1.0, 0.0},
    {FPEG_DIM_DAMPING, "kN s/m", 1e3, 0.0},
    {FPEG_DIM_DAMPING, "N*s/m", 1.0, 0.0},
    {FPEG_DIM_DAMPING, "N.s/m", 1.0, 0.0},
    {FPEG_DIM_DAMPING, "N\xc2\xb7s/m", 1.0, 0.0},
    {FPEG_DIM_DAMPING, "kN*s/m", 1e3, 0.0},
    {FPEG_DIM_DAMPING, "kN.s/m", 1e3, 0.0},
    {FPEG_DIM_DAMPING, "kN\xc2\xb7s/m", 1e3, 0.0},

    {FPEG_DIM_ENERGY, "J", 1.0, 0.0},
    {FPEG_DIM_ENERGY, "kJ", 1e3, 0.0},
    {FPEG_DIM_ENERGY, "MJ", 1e6, 0.0},

    {FPEG_DIM_SPECIFIC_ENERGY, "J/kg", 1.0, 0.0},
    {FPEG_DIM_SPECIFIC_ENERGY, "kJ/kg", 1e3, 0.0},
    {FPEG_DIM_SPECIFIC_ENERGY, "MJ/kg", 1e6, 0.0},

    {FPEG_DIM_FREQUENCY, "Hz", 1.0, 0.0},
    {FPEG_DIM_FREQUENCY, "kHz", 1e3, 0.0},

    {FPEG_DIM_TIME, "s", 1.0, 0.0},
    {FPEG_DIM_TIME, "ms", 1e-3, 0.0},
    {FPEG_DIM_TIME, "us", 1e-6, 0.0},
    {FPEG_DIM_TIME, "\xc2\xb5s", 1e-6, 0.0},
    {FPEG_DIM_TIME, "\xce\xbcs", 1e-6, 0.0},

    {FPEG_DIM_VELOCITY, "m/s", 1.0, 0.0},
    {FPEG_DIM_VELOCITY, "km/h", 1.0 / 3.6, 0.0},

    {FPEG_DIM_POWER, "W", 1.0, 0.0},
    {FPEG_DIM_POWER, "kW", 1e3, 0.0},
    {FPEG_DIM_POWER, "MW", 1e6, 0.0},
};

#define FPEG_NUNITS ((int)(sizeof fpeg_units / sizeof fpeg_units[0]))
/* Longest unit text we look at; longer is simply unknown. */
#define FPEG_UNIT_MAXLEN 63
/* Spellings per dimension offered in a suggestion or hint. */
#define FPEG_UNIT_MAXPERDIM 16
#define FPEG_UNIT_HINTS     4

/* "a length", for "... but a length is needed". */
static const char *fpeg_dim_phrase(fpeg_dim dim)
{
    switch (dim) {
    case FPEG_DIM_NONE:
        return "a dimensionless number";
    case FPEG_DIM_LENGTH:
        return "a length";
    case FPEG_DIM_PRESSURE:
        return "a pressure";
    case FPEG_DIM_TEMPERATURE:
        return "a temperature";
    case FPEG_DIM_MASS:
        return "a mass";
    case FPEG_DIM_DAMPING:
        return "a damping coefficient";
    case FPEG_DIM_ENERGY:
        return "an energy";
    case FPEG_DIM_SPECIFIC_ENERGY:
        return "a specific energy";
    case FPEG_DIM_FREQUENCY:
        return "a frequency";
    case FPEG_DIM_TIME:
        return "a time";
    case FPEG_DIM_VELOCITY:
        return "a velocity";
    case FPEG_DIM_POWER:
        return "a power";
    case FPEG_DIM_COUNT:
        break;
    }
    return "a quantity";
}

static int fpeg_is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' ||
           c == '\v';
}

/* Equal when compared with all spaces removed ("N s/m" == "Ns/m"). */
static int fpeg_eq_nospace(const char *a, const char *b)
{
    for (;;) {
        while (*a == ' ')
            a++;
        while (*b == ' ')
            b++;
        if (*a != *b)
            return 0;
        if (!*a)
            return 1;
        a++;
        b++;
    }
}

static const fpeg_unit *fpeg_unit_lookup(const char *unit, fpeg_dim dim,
                                         int any_dim)
{
    for (int i = 0; i < FPEG_NUNITS; i++)
        if ((any_dim || fpeg_units[i].dim == dim) &&
            fpeg_eq_nospace(unit, fpeg_units[i].spelling))
            return &fpeg_units[i];
    return NULL;
}

/* "(m, mm, cm, um)" for dim; "(no unit, or %)" for NONE. */
static void fpeg_unit_hint(fpeg_dim dim, char *buf, size_t len)
{
    size_t used;
    int shown = 0;
    if (dim == FPEG_DIM_NONE) {
        snprintf(buf, len, "(no unit, or %%)");
        return;
    }
    snprintf(buf, len, "(");
    for (int i = 0; i < FPEG_NUNITS && shown < FPEG_UNIT_HINTS; i++) {
        if (fpeg_units[i].dim != dim)
            continue;
        used = strlen(buf);
        snprintf(buf + used, len - used, "%s%s", shown ? ", " : "",
                 fpeg_units[i].spelling);
        shown++;
    }
    used = strlen(buf);
    snprintf(buf + used, len - used, ")");
}

/* Common slips that the edit distance cannot see. */
static const char *fpeg_unit_alias(const char *unit, fpeg_dim dim)
{
    if (dim == FPEG_DIM_TEMPERATURE && strcmp(unit, "C") == 0)
        return "degC";
    if (dim == FPEG_DIM_TEMPERATURE && strcmp(unit, "F") == 0)
        return "degF";
    return NULL;
}

int fpeg_unit_parse(const char *text, fpeg_dim dim, double *value, char *err,
                    size_t errlen)
{
    const char *s, *num_end, *u;
    char *end;
    char unit[FPEG_UNIT_MAXLEN + 1];
    size_t ulen = 0, tlen;
    double v;
    const fpeg_unit *found;

    if (err && errlen > 0)
        err[0] = '\0';
    if (!text)
        return fpeg_unit_fail(err, errlen, "no value given");
    if ((int)dim < 0 || dim >= FPEG_DIM_COUNT)
        return fpeg_unit_fail(err, errlen, "unknown dimension %d", (int)dim);

    s = text;
    while (fpeg_is_space(*s))
        s++;
    tlen = strlen(s);
    while (tlen > 0 && fpeg_is_space(s[tlen - 1]))
        tlen--;
    if (tlen == 0)
        return fpeg_unit_fail(err, errlen, "empty value: a number is needed");

    v = strtod(s, &end);
    num_end = end;
    if (num_end == s)
        return fpeg_unit_fail(err, errlen, "'%.*s' is not a number", (int)tlen,
                              s);
    if (!isfinite(v))
        return fpeg_unit_fail(err, errlen, "'%.*s' is not a finite number",
                              (int)tlen, s);
    if (num_end > s + tlen)
        num_end = s + tlen; /* strtod never reads spaces, but be safe */

    /* The unit: what follows the number, internal space runs collapsed. */
    u = num_end;
    while (u < s + tlen && fpeg_is_space(*u))
        u++;
    for (; u < s + tlen; u++) {
        char c = fpeg_is_space(*u) ? ' ' : *u;
        if (c == ' ' && ulen > 0 && unit[ulen - 1] == ' ')
            continue;
        if (ulen == FPEG_UNIT_MAXLEN)
            return fpeg_unit_fail(err, errlen, "unknown unit '%.*s...'",
                                  (int)ulen, unit);
        unit[ulen++] = c;
    }
    unit[ulen] = '\0';

    if (ulen == 0) {
        *value = v; /* a bare number is SI */
        return 0;
    }
    /* "3..5", "1,5", "2-3": the number itself is malformed. */
    if (strchr("0123456789.,+-", unit[0]))
        return fpeg_unit_fail(err, errlen, "'%.*s' is not a number", (int)tlen,
                              s);

    found = fpeg_unit_lookup(unit, dim, 0);
    if (found) {
        double si = v * found->scale + found->offset;
        if (!isfinite(si))
            return fpeg_unit_fail(err, errlen,
                                  "'%.*s' is not a finite number in SI",
                                  (int)tlen, s);
        *value = si;
        return 0;
    }

    {
        char hint[96];
        fpeg_unit_hint(dim, hint, sizeof hint);
        found = fpeg_unit_lookup(unit, dim, 1);
        if (found)
            return fpeg_unit_fail(
                err, errlen, "unit '%s' is %s, but %s is needed %s", unit,
                fpeg_dim_phrase(found->dim), fpeg_dim_phrase(dim), hint);
    }

    {
        const char *names[FPEG_UNIT_MAXPERDIM];
        const char *near = fpeg_unit_alias(unit, dim);
        int n = 0;
        for (int i = 0; i < FPEG_NUNITS && n < FPEG_UNIT_MAXPERDIM; i++)
            if (fpeg_units[i].dim == dim)
                names[n++] = fpeg_units[i].spelling;
        if (!near)
            near = fpeg_suggest(unit, names, n);
        if (near)
            return fpeg_unit_fail(err, errlen,
                                  "unknown unit '%s' (did you mean '%s'?)",
                                  unit, near);
    }
    {
        char hint[96];
        fpeg_unit_hint(dim, hint, sizeof hint);
        return fpeg_unit_fail(err, errlen, "unknown unit '%s' for %s %s", unit,
                              fpeg_dim_phrase(dim), hint);
    }
}

const char *fpeg_display_unit(fpeg_dim dim, const char *name, double *scale,
                              double *offset)
{
    double sc = 1.0, off = 0.0;
    const char *unit = NULL;
    switch (dim) {
    case FPEG_DIM_LENGTH:
        unit = "mm";
        sc = 1e3;
        break;
    case FPEG_DIM_PRESSURE:
        unit = "bar";
        sc = 1e-5;
        break;
    case FPEG_DIM_TEMPERATURE:
        unit = "degC";
        off = -273.15;
        break;
    case FPEG_DIM_SPECIFIC_ENERGY:
        unit = "MJ/kg";
        sc = 1e-6;
        break;
    case FPEG_DIM_NONE:
        if (name && strcmp(name, "eta_comb") == 0) {
            unit = "%";
            sc = 100.0;
        }
        break;
    default:
        break;
    }
    if (scale)
        *scale = sc;
    if (offset)
        *offset = off;
    return unit;
}

const char *fpeg_display_format(char *buf, size_t len, fpeg_dim dim,
                                const char *name, double si)
{
    double sc, off;
    const char *unit = fpeg_display_unit(dim, name, &sc, &off);
    if (!unit)
        unit = dim == FPEG_DIM_NONE ? "" : fpeg_dim_si_unit(dim);
    if (!buf || len == 0)
        return buf;
    double v = si * sc + off;
    if (isnan(v))
        snprintf(buf, len, "nan%s%s", unit[0] ? " " : "", unit);
    else
        snprintf(buf, len, "%.6g%s%s", v, unit[0] ? " " : "", unit);
    return buf;
}
