/* Private: the functions the engine's files (src/engine/) share.  The
 * engine is split by job: lanes.c loads, steps and harvests lanes and acts
 * on the kernel's event flags; events.c locates turning points and speed
 * peaks inside a step; cycle.c handles a turning point (firing, the cycle's
 * outputs, the limit-cycle test, step size, Steffensen); run.c is the
 * one-case driver and the integrator settings. */
#ifndef FPEG_ENGINE_LANES_H
#define FPEG_ENGINE_LANES_H

#include <math.h>

#include "engine/engine_impl.h"
#include "engine/model.h"

/* Engine constants (docs/numerics.md). */

/* Number of consecutive agreeing cycles that declare the limit cycle. */
#define FPEG_STABLE_CYCLES 2
/* Below this many steps per half cycle the motion is no longer an
 * oscillation the step can resolve (chattering toward rest): stalled. */
#define FPEG_MIN_HALF_STEPS 3
/* Step-count scaling with the achieved compression ratio cr:
 * steps = steps_per_cycle * clamp(sqrt(cr / FPEG_ADAPT_CR), 1, FPEG_ADAPT_MAX),
 * at least 1 + FPEG_ADAPT_ZETA_SLOPE (zeta - FPEG_ADAPT_ZETA) when heavily
 * damped; both fitted to the accuracy study (bench/RESULTS.md). */
#define FPEG_ADAPT_CR         6.0
#define FPEG_ADAPT_ZETA       0.9
#define FPEG_ADAPT_ZETA_SLOPE 7.0
#define FPEG_ADAPT_MAX        6.0
/* Steps without a turning point, in units of steps_per_cycle, after which a
 * case is ended (stalled, or collision when it passed the limit). */
#define FPEG_MAX_HALF_STEPS 64
/* RK4's real stability limit is h lambda = 2.78; the step is kept below
 * this fraction of m / c so that heavy damping cannot blow up. */
#define FPEG_DAMPING_STEP 1.0
/* Amplitude below this fraction of the stroke: stalled. */
#define FPEG_MIN_AMPLITUDE 1e-6

/* Model flags of the set: the type's and its kernel variant's. */
static inline unsigned fpeg_lanes_flags(const fpeg_lanes *L)
{
    return L->type->flags | L->kern->flags;
}

static inline int fpeg_lanes_closed_form(const fpeg_lanes *L)
{
    return (fpeg_lanes_flags(L) & FPEG_MT_CLOSED_FORM) != 0;
}

/* Steps per cycle of the set: the integrator's times the kernel's factor. */
static inline double fpeg_lanes_steps(const fpeg_lanes *L)
{
    double f = L->kern->steps_factor;
    return L->in.steps_per_cycle * (f > 0.0 ? f : 1.0);
}

/* Turning points located inside the step (always, but for the
 * FPEG_DIAG_NO_SPLIT diagnostic). */
static inline int fpeg_lanes_split(const fpeg_lanes *L)
{
    return !(L->diag & FPEG_DIAG_NO_SPLIT);
}

/* Disarms lane l's switching event. */
static inline void fpeg_lane_disarm(fpeg_lanes *L, int l)
{
    L->ev_x[l] = L->ev_t[l] = 0.0;
    L->ev_c[l] = INFINITY;
}

/* lanes.c */
void fpeg_lane_get(const fpeg_lanes *L, int l, double *y, double *k);
/* Sets lane l's state to y and its k1 to f(y). */
void fpeg_lane_put(fpeg_lanes *L, int l, const double *y);
/* y_old / k1_old of lane l (the start of the last step). */
void fpeg_lane_get_old(const fpeg_lanes *L, int l, double *y0, double *k0);
/* Ends the case in lane l with status st; keeps the closed-form outputs. */
void fpeg_lane_finish(fpeg_lanes *L, int l, fpeg_status st);
/* Stiff damping: keep h c / m within RK4's real stability region. */
double fpeg_lane_damping_cap(const fpeg_params *p, double h);

/* events.c */
/* Locates the turning point inside the last step of lane l: sets y to the
 * RK4 sub-step that ends where v = 0 and returns the step fraction theta
 * (test-only no-split mode: y is the step end, theta 1). *xtp, *ttp: where
 * and when. */
double fpeg_event_turning_point(const fpeg_lanes *L, int l, double *y,
                                double *xtp, double *ttp);
/* Locates the armed switching event inside the last step of lane l: y the
 * RK4 sub-step where it is reached; returns theta. */
double fpeg_event_switch(const fpeg_lanes *L, int l, double *y);
/* Step fractions of the switching event and of the turning point, from
 * the Hermite interpolant alone (no sub-steps): which comes first. */
double fpeg_event_switch_theta(const fpeg_lanes *L, int l);
double fpeg_event_turning_theta(const fpeg_lanes *L, int l);
/* The step fraction of the speed maximum (Hermite interpolant alone). */
double fpeg_event_peak_theta(const fpeg_lanes *L, int l);
/* The speed maximum inside the last step of lane l, into ctl->vmax. */
void fpeg_event_speed_peak(fpeg_lanes *L, int l);

/* cycle.c */
/* Sets lane l to rest at x with the right cylinder firing (the start of a
 * case and a Steffensen restart). */
fpeg_status fpeg_cycle_restart(fpeg_lanes *L, int l, double x);
/* A turning point at position xtp and time ttp has been reached; y is the
 * state where the firing switches. */
void fpeg_cycle_turning_point(fpeg_lanes *L, int l, double *y, double xtp,
                              double ttp);

#endif
