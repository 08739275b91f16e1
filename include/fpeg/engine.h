/* fpeg: models, outputs, statuses and the RK4 lane engine. */
#ifndef FPEG_ENGINE_H
#define FPEG_ENGINE_H

#include <stddef.h>
#include <stdint.h>

#include "fpeg/params.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The models: one line each (id, name); the model itself is the one file
 * src/models/<name>.c, whose type table fpeg_model_<name> the engine calls
 * (docs/architecture.md, "Adding a model"). */
#define FPEG_MODEL_LIST(X)                                                     \
    X(LINEAR, linear)                                                          \
    X(IDEAL, ideal)                                                            \
    X(OTTO, otto)                                                              \
    X(REALGAS, realgas)

typedef enum {
#define FPEG_X(id, name) FPEG_MODEL_##id,
    FPEG_MODEL_LIST(FPEG_X)
#undef FPEG_X
        FPEG_MODEL_COUNT
} fpeg_model;

const char *fpeg_model_str(fpeg_model m);
/* -1 for an unknown name */
int fpeg_model_find(const char *name);

/* Case statuses, MODEL.md.  The numbers are stored in output files. */
#define FPEG_STATUS_LIST(X)                                                    \
    X(OK, 0, "ok")                                                             \
    X(NOT_CONVERGED, 1, "not_converged")                                       \
    X(COLLISION, 2, "collision")                                               \
    X(STALLED, 3, "stalled")                                                   \
    X(NONFINITE, 4, "nonfinite")                                               \
    X(INVALID, 5, "invalid")                                                   \
    X(OUT_OF_RANGE, 6, "out_of_range")

typedef enum {
#define FPEG_X(id, num, name) FPEG_STATUS_##id = num,
    FPEG_STATUS_LIST(FPEG_X)
#undef FPEG_X
        FPEG_STATUS_COUNT
} fpeg_status;

const char *fpeg_status_str(fpeg_status s);
int fpeg_status_find(const char *name);

/* Outputs of a simulated case, MODEL.md "What a simulated case reports".
 * Columns: name, dimension, long name.  T_max and gamma_eff are realgas-only.
 */
#define FPEG_OUTPUT_LIST(X)                                                    \
    X(f_n, FREQUENCY, "linearised natural frequency")                          \
    X(f_air, FREQUENCY, "motoring (no combustion) frequency")                  \
    X(f_d, FREQUENCY, "linearised damped frequency")                           \
    X(zeta, NONE, "damping ratio")                                             \
    X(f, FREQUENCY, "limit-cycle frequency")                                   \
    X(x_tdc_r, LENGTH, "right turning point")                                  \
    X(x_tdc_l, LENGTH, "left turning point")                                   \
    X(amplitude, LENGTH, "amplitude (x_tdc_r - x_tdc_l)/2")                    \
    X(cr_eff, NONE, "achieved compression ratio")                              \
    X(gap, LENGTH, "closest approach of a piston to its head")                 \
    X(p_max, PRESSURE, "peak cylinder pressure")                               \
    X(v_max, VELOCITY, "peak rod speed")                                       \
    X(power, POWER, "electrical power")                                        \
    X(efficiency, NONE, "electrical power over fuel heat rate")                \
    X(cycles, NONE, "cycles simulated to convergence")                         \
    X(t_conv, TIME, "simulated time to convergence")                           \
    X(dp_comb, PRESSURE, "constant-volume pressure rise")                      \
    X(q_comb, ENERGY, "heat released per firing")                              \
    X(T_max, TEMPERATURE, "peak gas temperature")                              \
    X(gamma_eff, NONE, "cycle-mean effective ratio of heat capacities")        \
    X(p_indicated, POWER, "net gas work rate (indicated power)")               \
    X(p_wall, POWER, "wall heat loss rate")                                    \
    X(p_exhaust, POWER, "energy rate leaving with the exhaust")                \
    X(p_friction, POWER, "friction power (viscous and Coulomb)")               \
    X(p_copper, POWER, "coil resistance loss")                                 \
    X(i_rms, CURRENT, "coil current, root mean square")                        \
    X(i_peak, CURRENT, "coil current, peak magnitude")                         \
    X(eta_indicated, NONE, "indicated power over fuel heat rate")              \
    X(burn_fraction, NONE, "share of the fuel heat released before BDC")

typedef enum {
#define FPEG_X(name, dim, lname) FPEG_OUT_##name,
    FPEG_OUTPUT_LIST(FPEG_X)
#undef FPEG_X
        FPEG_OUT_COUNT
} fpeg_output_id;

typedef struct {
    const char *name;
    fpeg_dim dim;
    const char *long_name;
} fpeg_output_info;

const fpeg_output_info *fpeg_output_info_get(fpeg_output_id id);
int fpeg_output_find(const char *name);
/* Whether a model defines this output at all (T_max only for realgas). */
int fpeg_output_defined(fpeg_model m, fpeg_output_id id);

/* Checks that model m accepts case p (unresolved or resolved): the
 * parameter rules of fpeg_params_resolve, then the model's own (a sub-model
 * on a model that has none, a burn longer than a half cycle...).  0, or -1
 * with a message naming the parameter. */
int fpeg_model_check(fpeg_model m, const fpeg_params *p, char *err,
                     size_t errlen);

/* One case's answer.  Undefined outputs are NAN. */
typedef struct {
    double v[FPEG_OUT_COUNT];
    fpeg_status status;
    /* Energy bookkeeping over the last converged cycle [J], for tests and
     * diagnostics: gas work, load and viscous dissipation, heat added and
     * internal energy dropped at scavenging (realgas). */
    double w_gas, e_load, e_visc, q_added, u_scav;
} fpeg_result;

/* Blanks a result: every output and energy NAN, status invalid (what a case
 * that never ran reads as). */
void fpeg_result_clear(fpeg_result *r);

/* How a case is integrated.  Tolerances are parameters, recorded in outputs. */
typedef struct {
    int steps_per_cycle; /* fixed RK4 steps per cycle (in transformed time) */
    double rtol;         /* limit-cycle convergence tolerance */
    int max_cycles;      /* not_converged beyond this */
    double t_max;        /* [s]; <= 0 means 2000 / f_n */
    int accelerate;      /* secant (Steffensen) on the turning-point return map */
    int time_transform;  /* dt/ds = 1 - (x/Ls)^2 concentrates steps near TDC */
    int adapt_steps;     /* scale steps with the achieved compression ratio,
                          * max(1, sqrt(cr_eff / 6)), set after cycle one */
} fpeg_integrator;

/* Every integrator setting, for code that records or reads them all (output
 * attributes "integrator_<name>", journals).  Columns: type (INT or DOUBLE),
 * field.  Keep in step with the struct above. */
#define FPEG_INTEGRATOR_LIST(X)                                                \
    X(INT, steps_per_cycle)                                                    \
    X(DOUBLE, rtol)                                                            \
    X(INT, max_cycles)                                                         \
    X(DOUBLE, t_max)                                                           \
    X(INT, accelerate)                                                         \
    X(INT, time_transform)                                                     \
    X(INT, adapt_steps)

void fpeg_integrator_default(fpeg_integrator *in);
/* 0, or -1 with a message naming the setting. */
int fpeg_integrator_check(const fpeg_integrator *in, char *err, size_t errlen);

/* SIMD width of the lane engine (AVX-512: 8 doubles; also right for AVX2/SSE).
 */
#define FPEG_LANES 8

/* The lane engine: FPEG_LANES cases side by side.  The caller owns the loop:
 *   fpeg_lanes *L = fpeg_lanes_create(model, &integ);
 *   load cases into free lanes, call fpeg_lanes_step until lanes finish,
 *   harvest their results, refill, ... ; fpeg_lanes_destroy(L).
 * No allocation or I/O happens in fpeg_lanes_step. */
typedef struct fpeg_lanes fpeg_lanes;

fpeg_lanes *fpeg_lanes_create(fpeg_model model, const fpeg_integrator *in);
void fpeg_lanes_destroy(fpeg_lanes *L);
/* Puts a case into a free lane; returns the lane, -1 if none is free, or -2
 * if the case needs another kernel variant than the cases already in the set
 * (all lanes of a set share one compiled right-hand side: a sub-model choice,
 * see fpeg_lanes_variant).  `tag` is the caller's case id, returned by
 * harvest.  A case that fails validation finishes at once with status
 * invalid. */
int fpeg_lanes_load(fpeg_lanes *L, const fpeg_params *p, int64_t tag);
/* The kernel variant a case needs in this set (0 for single-kernel models);
 * cases of one variant can share a set. */
int fpeg_lanes_variant(const fpeg_lanes *L, const fpeg_params *p);
/* Advances every busy lane by one step (or to a turning point).  Returns the
 * number of lanes that finished and wait to be harvested. */
int fpeg_lanes_step(fpeg_lanes *L);
/* Takes one finished case out (freeing its lane).  Returns its lane or -1. */
int fpeg_lanes_harvest(fpeg_lanes *L, int64_t *tag, fpeg_result *r);
int fpeg_lanes_busy(const fpeg_lanes *L);
/* State of one lane for traces: t, x, v, p_l, p_r (p NAN for linear). */
void fpeg_lanes_probe(const fpeg_lanes *L, int lane, double out[5]);
/* Whether someone traces the set: closed-form models (linear) then
 * integrate their transient too (set before loading; default off). */
void fpeg_lanes_set_trace(fpeg_lanes *L, int on);

/* One case through the lane engine (same code path as a sweep, bit for bit). */
fpeg_status fpeg_run_case(fpeg_model model, const fpeg_integrator *in,
                          const fpeg_params *p, fpeg_result *r);

/* Diagnostic switches of the engine, for the accuracy study and tests only:
 * they make it worse on purpose, so they are no integrator setting and never
 * reach sweeps, journals or output files. */
enum {
    /* switch the firing at the step end, as a plain fixed step does,
     * instead of at the located turning point (no acceleration then) */
    FPEG_DIAG_NO_SPLIT = 1,
    /* the paper's Eq. 4-5 firing sign (combustion in the compressing
     * cylinder), which brakes the rod */
    FPEG_DIAG_PAPER_SIGN = 2
};
/* Sets a lane set's diagnostic switches (FPEG_DIAG_* bits; default 0). */
void fpeg_lanes_set_diagnostics(fpeg_lanes *L, unsigned flags);

/* A run that records the trajectory of lane 0 through a callback per step. */
typedef int (*fpeg_trace_fn)(void *user, const double row[5]);
fpeg_status fpeg_run_case_traced(fpeg_model model, const fpeg_integrator *in,
                                 const fpeg_params *p, fpeg_result *r,
                                 fpeg_trace_fn fn, void *user);
/* The same with diagnostic switches (FPEG_DIAG_*); fn may be NULL. */
fpeg_status fpeg_run_case_diag(fpeg_model model, const fpeg_integrator *in,
                               unsigned diag, const fpeg_params *p,
                               fpeg_result *r, fpeg_trace_fn fn, void *user);

/* Many cases over OpenMP threads (threads <= 0: the OpenMP default).
 * results[i] belongs to cases[i]; identical for any thread count.  Returns
 * FPEG_OK, FPEG_EINVAL for an unknown model, or FPEG_ENOMEM when lane sets
 * could not be allocated (cases no lane reached read as invalid). */
int fpeg_run_batch(fpeg_model model, const fpeg_integrator *in,
                    const fpeg_params *cases, fpeg_result *results, size_t n,
                    int threads);

const char *fpeg_version(void);
const char *fpeg_git_describe(void);

#ifdef __cplusplus
}
#endif
#endif
