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
    X(POWER, "W")                                                              \
    X(FORCE, "N")                                                              \
    X(RESISTANCE, "ohm")                                                       \
    X(INDUCTANCE, "H")                                                         \
    X(HEAT_TRANSFER_COEFF, "W/(m^2 K)")                                        \
    X(EMF_CONSTANT, "V s/m")                                                   \
    X(CURRENT, "A")                                                            \
    X(CHOICE, "1")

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
    X(F_DRIVE, f_drive, FREQUENCY, NAN,                                        \
      "forcing frequency of the linear model")                                 \
    X(COMBUSTION, combustion, CHOICE, 0, "combustion sub-model")               \
    X(HEAT_TRANSFER, heat_transfer, CHOICE, 0, "wall heat transfer sub-model") \
    X(GENERATOR, generator, CHOICE, 0, "generator sub-model")                  \
    X(IGNITION_GAP, ignition_gap, LENGTH, 0.004,                               \
      "piston-head gap at spark ignition (wiebe)")                             \
    X(BURN_DURATION, burn_duration, TIME, 0.002, "burn duration (wiebe)")      \
    X(WIEBE_A, wiebe_a, NONE, 5.0, "Wiebe efficiency parameter a")             \
    X(WIEBE_M, wiebe_m, NONE, 2.0, "Wiebe form factor m")                      \
    X(T_WALL, T_wall, TEMPERATURE, 450.0, "cylinder wall temperature")         \
    X(HT_SCALE, ht_scale, NONE, 1.0, "scale on the Hohenberg coefficient")     \
    X(H_WALL, h_wall, HEAT_TRANSFER_COEFF, 500.0,                              \
      "constant wall heat-transfer coefficient")                               \
    X(F_COULOMB, f_coulomb, FORCE, 0.0, "Coulomb friction force")              \
    X(K_E, k_e, EMF_CONSTANT, 90.0, "generator EMF (force) constant")          \
    X(R_COIL, r_coil, RESISTANCE, 2.0, "coil resistance")                      \
    X(L_COIL, l_coil, INDUCTANCE, 0.0, "coil inductance")                      \
    X(R_LOAD, r_load, RESISTANCE, 18.5, "load resistance")                    \
    X(GAMMA_MODEL, gamma_model, CHOICE, 0,                                     \
      "heat capacities of realgas: nasa cp(T) or constant gamma")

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

/* Sub-model choices (MODEL.md "Losses and the generator circuit"): a
 * parameter of dimension CHOICE holds the index of its value as a double.
 * Columns: parameter id, value id, name.  The first value of each is its
 * default (index 0: the sub-model off). */
#define FPEG_CHOICE_LIST(X)                                                    \
    X(COMBUSTION, INSTANT, instant)                                            \
    X(COMBUSTION, WIEBE, wiebe)                                                \
    X(HEAT_TRANSFER, NONE, none)                                               \
    X(HEAT_TRANSFER, HOHENBERG, hohenberg)                                     \
    X(HEAT_TRANSFER, CONSTANT, constant)                                       \
    X(GENERATOR, DAMPER, damper)                                               \
    X(GENERATOR, CIRCUIT, circuit)                                             \
    X(GAMMA_MODEL, NASA, nasa)                                                 \
    X(GAMMA_MODEL, CONSTANT, constant)

/* Index of each value within its parameter (FPEG_COMBUSTION_WIEBE = 1). */
typedef enum { FPEG_COMBUSTION_INSTANT, FPEG_COMBUSTION_WIEBE } fpeg_combustion;
typedef enum {
    FPEG_HEAT_TRANSFER_NONE,
    FPEG_HEAT_TRANSFER_HOHENBERG,
    FPEG_HEAT_TRANSFER_CONSTANT
} fpeg_heat_transfer;
typedef enum { FPEG_GENERATOR_DAMPER, FPEG_GENERATOR_CIRCUIT } fpeg_generator;
/* realgas's heat capacities: cp(T) of air, or constant (reproduces otto) */
typedef enum { FPEG_GAMMA_MODEL_NASA, FPEG_GAMMA_MODEL_CONSTANT } fpeg_gamma_model;
/* (keep in step with FPEG_CHOICE_LIST; tests/test_losses.c checks) */

/* Table access.  fpeg_param_find returns -1 for an unknown name. */
const fpeg_param_info *fpeg_param_info_get(fpeg_param_id id);
int fpeg_param_find(const char *name);
double *fpeg_param_ref(fpeg_params *p, fpeg_param_id id);
double fpeg_param_value(const fpeg_params *p, fpeg_param_id id);

/* The value names of a CHOICE parameter (NULL and *n = 0 for any other),
 * in index order. */
const char *const *fpeg_param_choices(fpeg_param_id id, int *n);
/* The name of value v of a CHOICE parameter, or NULL when v is none. */
const char *fpeg_param_choice_str(fpeg_param_id id, double v);
/* Reads a parameter's value from text: a quantity with a unit for a
 * numeric parameter (fpeg_unit_parse), a value name for a CHOICE one
 * ("wiebe"; an unknown name gets a suggestion).  Returns 0, or -1 with a
 * message in err; *value is untouched on error. */
int fpeg_param_parse_value(fpeg_param_id id, const char *text, double *value,
                           char *err, size_t errlen);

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

/* Rules about which parameters may be given together, for callers that
 * know what was given explicitly (given[id] = 1: a spec's `parameters:`,
 * the CLI's --set): `load` is not an input with generator: circuit (the
 * circuit sets it).  0, or -1 with a message naming the parameter. */
int fpeg_params_check_given(const fpeg_params *p,
                            const unsigned char given[FPEG_PARAM_COUNT],
                            char *err, size_t errlen);

/* Parses "35mm", "35 mm", "1.2bar", "25degC", "395 N s/m", "0.5" into SI for
 * a quantity of dimension dim.  A bare number is taken as SI.  Returns
 * FPEG_OK, or FPEG_EINVAL with a message in err.  *value is untouched on
 * error. */
int fpeg_unit_parse(const char *text, fpeg_dim dim, double *value, char *err,
                    size_t errlen);

/* A bare number (text without a unit, so SI) that is implausible for a
 * quantity of dimension dim named name (may be NULL), such as a stroke of
 * "30" (30 m): returns 1 with "stroke = 30 m; did you mean 30 mm?" in msg,
 * else 0 (a value with a unit, or a plausible one).  A warning, never an
 * error: the value is still what the text says. */
int fpeg_unit_plausible(const char *text, fpeg_dim dim, const char *name,
                        char *msg, size_t msglen);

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
