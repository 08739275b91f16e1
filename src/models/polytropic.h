/* Private: the constant-gamma gas of the ideal and otto models (MODEL.md
 * "Models" 2 and 3), a piece both compose with their own firing rule.
 * Between firings each cylinder follows the polytrope p V^gamma = const
 * through the charge (p0, V0); a firing adds a pressure term c (V0/V)^gamma
 * that stays on while that cylinder expands, so
 *
 *   p = (V0/V)^gamma (p0 + c),   c set at each firing (0 = off).
 *
 * The pressures are integrated as states (dp/dt = -gamma p V'/V) and set
 * from this closed form at every turning point; in physical time (no time
 * transformation) the closed form itself is the right-hand side.  ideal and otto differ only
 * in c (the fire hook of each file). */
#ifndef FPEG_MODELS_POLYTROPIC_H
#define FPEG_MODELS_POLYTROPIC_H

#include "engine/model.h"

/* The compiled right-hand sides (src/models/polytropic.c): pressures as
 * states (the default), or the closed form in physical time. */
#define FPEG_POLY_NKERNELS 2
extern const fpeg_kernel fpeg_poly_kernels[FPEG_POLY_NKERNELS];
int fpeg_poly_variant(const fpeg_params *p, const fpeg_derived *d,
                      const fpeg_integrator *in);

fpeg_status fpeg_poly_load(fpeg_lanes *L, int l);
void fpeg_poly_pressures(const fpeg_lanes *L, int l, const double *y,
                         double *pl, double *pr);
/* At a turning point in state y: switches the combustion term coef on in
 * the cylinder on side `burn` (+1 right) and off in the other (scavenged
 * at its bottom dead centre), setting both pressures in y. */
void fpeg_poly_burn(fpeg_lanes *L, int l, double *y, int burn, double coef);

#endif
