/* Private: what a model is to the lane engine (GSL odeiv2's step-type
 * pattern).  A model is one file in src/models/ that ends in one constant
 * fpeg_model_type and exports only that; the engine (src/engine/) reaches the
 * gas only through this table and never names a model.  The list of models
 * is FPEG_MODEL_LIST in include/fpeg/engine.h; src/models/registry.c turns it
 * into the table of types.
 *
 * Division of labour:
 * - the engine owns the rod (x, v, t, the load/viscous/gas-work quadratures),
 *   the RK4 lanes, event location, turning points, collisions, stalls, the
 *   limit-cycle test and Steffensen's acceleration, and the common outputs;
 * - the model owns the gas: its state rows (Y_gl, Y_gr, Y_gm), coefficients
 *   (L->mp rows, ctl->md scalars), right-hand side (compiled into its own
 *   vectorised step through kernel.h), what happens at a turning point
 *   (firing, scavenging), the cylinder pressures and its own outputs.
 *
 * Hooks return FPEG_STATUS_OK or the status that ends the case. */
#ifndef FPEG_MODEL_H
#define FPEG_MODEL_H

#include <stddef.h>

#include "engine/engine_impl.h"

/* One compiled right-hand side: the vector step over all lanes and its
 * scalar forms for the event code (one lane, full NY-component arrays). */
typedef struct fpeg_kernel {
    void (*step)(fpeg_lanes *L);
    void (*rhs)(const fpeg_lanes *L, int l, const double *y, double *dy);
    void (*sub)(const fpeg_lanes *L, int l, const double *y0, const double *k0,
                double h, double *out);
    unsigned flags; /* FPEG_MT_* that hold for this variant only */
    /* Steps per cycle relative to the integrator's steps_per_cycle (0 means
     * 1): a right-hand side whose error constant is larger takes more
     * steps, so every model meets the same default accuracy (fitted in the
     * accuracy study, bench/RESULTS.md). */
    double steps_factor;
} fpeg_kernel;

/* Model flags. */
enum {
    /* Outputs and status come from a closed form computed at load; the
     * transient is integrated only when traced, in physical time, and is
     * never a collision or a stall. */
    FPEG_MT_CLOSED_FORM = 1,
    /* The state at a turning point is not determined by x alone (heat
     * losses, a coil current, a burn in progress), so the limit cycle is no
     * one-dimensional return map: no Steffensen; convergence by consecutive
     * cycles alone. */
    FPEG_MT_NO_RETURN_MAP = 2
};

typedef struct fpeg_model_type {
    const char *name;
    unsigned flags;
    /* Outputs only this model defines beyond the common ones (-1 ends). */
    const int *own_outputs;
    /* Kernels, one per variant: a variant is a compile-time specialisation
     * (a sub-model choice) that all lanes of a set share.  variant() picks
     * it for a resolved case and its derived quantities (NULL: always 0). */
    int nkernels;
    const fpeg_kernel *kernels;
    int (*variant)(const fpeg_params *p, const fpeg_derived *d,
                   const fpeg_integrator *in);
    /* Model checks beyond fpeg_params_resolve (NULL: none): 0, or -1 with a
     * message naming the parameter. */
    int (*check)(const fpeg_params *p, char *err, size_t errlen);
    /* Sets lane l's coefficients (L->mp, ctl->md) from ctl->p and ctl->d. */
    fpeg_status (*load)(fpeg_lanes *L, int l);
    /* Harmless coefficients and gas state for an idle lane (NULL: 1.0). */
    void (*idle)(fpeg_lanes *L, int l);
    /* The gas state of a rod at rest at y[Y_x] before the right cylinder
     * fires (the start of a case and of a Steffensen restart); NULL: none. */
    fpeg_status (*start)(fpeg_lanes *L, int l, double *y);
    /* A turning point in state y: the cylinder on `side` (+1 right, -1
     * left) fires, the other is scavenged.  `burn` is the side whose
     * combustion term switches on (side, or -side under the test-only
     * paper sign).  NULL: nothing happens (forced models). */
    fpeg_status (*fire)(fpeg_lanes *L, int l, double *y, int side, int burn);
    /* The armed switching event (L->ev_x/ev_t/ev_c) was reached in state y:
     * switch the model's coefficients and arm the next event or disarm
     * (NULL: the model never arms one). */
    fpeg_status (*event)(fpeg_lanes *L, int l, double *y);
    /* Cylinder pressures at state y (NAN when the model has none). */
    void (*pressures)(const fpeg_lanes *L, int l, const double *y,
                      double *pl, double *pr);
    /* The model's outputs of a cycle that ended in state y (NULL: none). */
    void (*cycle_outputs)(const fpeg_lanes *L, int l, const double *y,
                          double period, fpeg_result *r);
    /* Closed-form models: the steady state into r at load, and its status. */
    fpeg_status (*closed_form)(const fpeg_lanes *L, int l, fpeg_result *r);
} fpeg_model_type;

/* The type of a model (NULL for an unknown one). */
const fpeg_model_type *fpeg_model_type_get(fpeg_model m);
/* The kernel variant (0 .. nkernels-1) that the resolved case p (derived
 * quantities d) needs. */
int fpeg_model_variant(const fpeg_model_type *t, const fpeg_params *p,
                       const fpeg_derived *d, const fpeg_integrator *in);
/* The same for an unresolved case (0 for one that does not resolve: it ends
 * at load as invalid in any set). */
int fpeg_model_variant_raw(const fpeg_model_type *t, const fpeg_params *p,
                           const fpeg_integrator *in);

#endif
