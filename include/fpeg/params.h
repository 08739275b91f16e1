/* fpeg: parameters, units and derived quantities (MODEL.md "Geometry and
 * charge", "Names").  All values are SI inside the library; units are parsed at
 * the edge. */
#ifndef FPEG_PARAMS_H
#define FPEG_PARAMS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Physical dimension of a quantity; decides which units a value may carry. */
#define FPEG_DIM_LIST(X)                                                       \
    X(NONE, "1")                                                               \
    X(LENGTH, "m")                                                             \
    X(PRESSURE, "Pa")                                                          \
    X(TEMPERATURE, "K")                                                        \
    X(MASS, "kg")                                                              \
    X(DAMPING, "N s/m")                                                        \
    X(ENERGY, "J")                                                             \
    X(SPECIFIC_ENERGY, "J/kg")                                                 \
    X(FREQUENCY, "Hz")                                                         \
    X(TIME, "s")                                                               \
    X(VELOCITY, "m/s")                                                         \
    X(POWER, "W")

typedef enum {
#define FPEG_X(id, si) FPEG_DIM_##id,
    FPEG_DIM_LIST(FPEG_X)
#undef FPEG_X
        FPEG_DIM_COUNT
} fpeg_dim;

/* The SI unit string of a dimension ("m", "Pa", ...). */
const char *fpeg_dim_si_unit(fpeg_dim dim);

/* Input parameters, MODEL.md's Names table.  Columns: id, name, dimension,
 * default (NAN = derived, see fpeg_params_resolve), long name. */
#define FPEG_PARAM_LIST(X)                                                     \
    X(BORE, bore, LENGTH, 0.0525, "cylinder bore")                             \
    X(STROKE, stroke, LENGTH, 0.035, "distance from mid-stroke to each head")  \
    X(CLEARANCE, clearance, LENGTH, NAN, "clearance length at nominal TDC")    \
    X(COMPRESSION_RATIO, compression_ratio, NONE, NAN,                         \
      "nominal compression ratio stroke/clearance")                            \
    X(MASS, mass, MASS, 5.0, "moving mass")                                    \
    X(LOAD, load, DAMPING, 395.0, "generator load force coefficient")          \
    X(C_VISC, c_visc, DAMPING, 0.0, "viscous loss coefficient")                \
    X(P_INTAKE, p_intake, PRESSURE, 101325.0, "intake pressure")               \
    X(T_INTAKE, T_intake, TEMPERATURE, 298.15, "intake temperature")           \
    X(GAMMA, gamma, NONE, 1.3, "ratio of heat capacities")                     \
    X(AFR, afr, NONE, 14.7, "air-fuel ratio")                                  \
    X(LHV, lhv, SPECIFIC_ENERGY, 44e6, "fuel lower heating value")             \
    X(ETA_COMB, eta_comb, NONE, 1.0, "combustion efficiency")                  \
    X(DP_COMB, dp_comb, PRESSURE, NAN,                                         \
      "constant-volume pressure rise at the clearance volume")                 \
    X(Q_COMB, q_comb, ENERGY, NAN, "heat released per firing")                 \
    X(X0, x0, LENGTH, NAN, "initial rod offset")                               \
    X(MIN_CLEARANCE, min_clearance, LENGTH, 0.0005,                            \
      "smallest allowed piston-head gap")                                      \
    X(F_DRIVE, f_drive, FREQUENCY, NAN, "forcing frequency of the linear model")

typedef enum {
#define FPEG_X(id, name, dim, def, lname) FPEG_PARAM_##id,
    FPEG_PARAM_LIST(FPEG_X)
#undef FPEG_X
        FPEG_PARAM_COUNT
} fpeg_param_id;

/* Plain data: one case's inputs.  NAN in a derived field means "not given". */
typedef struct {
#define FPEG_X(id, name, dim, def, lname) double name;
    FPEG_PARAM_LIST(FPEG_X)
#undef FPEG_X
} fpeg_params;

typedef struct {
    const char *name;
    fpeg_dim dim;
    double def;
    const char *long_name;
    size_t offset; /* of the field in fpeg_params */
} fpeg_param_info;

/* Table access.  fpeg_param_find returns -1 for an unknown name. */
const fpeg_param_info *fpeg_param_info_get(fpeg_param_id id);
int fpeg_param_find(const char *name);
double *fpeg_param_ref(fpeg_params *p, fpeg_param_id id);
double fpeg_param_value(const fpeg_params *p, fpeg_param_id id);

/* The nearest name among `names` (edit distance), or NULL when nothing is
 * close. */
const char *fpeg_suggest(const char *word, const char *const *names, int n);
/* The nearest parameter name, or NULL. */
const char *fpeg_param_suggest(const char *word);

/* MODEL.md defaults for every parameter. */
void fpeg_params_default(fpeg_params *p);

/* Checks a case and fills the derived fields (clearance or compression ratio,
 * x0, dp_comb and q_comb).  Returns FPEG_OK, or FPEG_EINVAL (fpeg/error.h)
 * with a message that names the parameter and the rule in err (errlen
 * bytes).  Never aborts. */
int fpeg_params_resolve(fpeg_params *p, char *err, size_t errlen);

/* Parses "35mm", "35 mm", "1.2bar", "25degC", "395 N s/m", "0.5" into SI for
 * a quantity of dimension dim.  A bare number is taken as SI.  Returns
 * FPEG_OK, or FPEG_EINVAL with a message in err.  *value is untouched on
 * error. */
int fpeg_unit_parse(const char *text, fpeg_dim dim, double *value, char *err,
                    size_t errlen);

/* The unit an engineer reads a quantity in (mm, bar, degC, MJ/kg, % for
 * eta_comb): display = SI * scale + offset.  Returns NULL (scale 1, offset
 * 0) when the SI unit is already the display unit.  name may be NULL. */
const char *fpeg_display_unit(fpeg_dim dim, const char *name, double *scale,
                              double *offset);
/* "35 mm", "1.2 bar", "298.15 K"... (6 significant digits) into buf. */
const char *fpeg_display_format(char *buf, size_t len, fpeg_dim dim,
                                const char *name, double si);

/* Closed-form quantities of MODEL.md, for a resolved case. */
typedef struct {
    double area;      /* A = pi D^2 / 4 [m^2] */
    double v0;        /* V0 = A Ls [m^3] */
    double vc;        /* Vc = A Lc [m^3] */
    double m_air;     /* p0 V0 / (R T0) [kg] */
    double q;         /* heat per firing [J] */
    double dp;        /* constant-volume pressure rise [Pa] */
    double k;         /* linearised stiffness [N/m] */
    double c;         /* c_mag + c_vis [N s/m] */
    double f_n;       /* natural frequency [Hz] */
    double f_air;     /* motoring frequency [Hz] */
    double zeta;      /* damping ratio */
    double f_d;       /* damped frequency, NAN when zeta >= 1 [Hz] */
    double f0;        /* first-harmonic force amplitude [N] */
    double f_drive;   /* forcing frequency of the linear model [Hz] */
    double x_lin;     /* linear steady amplitude at f_drive [m] */
    double phase_lin; /* its phase lag behind the forcing [rad] */
} fpeg_derived;

#define FPEG_R_AIR 287.05 /* J/(kg K), MODEL.md */

void fpeg_derived_compute(const fpeg_params *p, fpeg_derived *d);
/* Linear steady amplitude for a forcing frequency f [Hz]. */
double fpeg_linear_amplitude(const fpeg_derived *d, double mass, double f);

#ifdef __cplusplus
}
#endif
#endif
