/* Private: the constant-gamma gas of the ideal and otto models (MODEL.md
 * "Models" 2 and 3), a piece both compose with their own firing rule.
 * Between firings each cylinder follows the polytrope p V^gamma = const
 * through the charge (p0, V0); a firing adds a pressure term c (V0/V)^gamma
 * that stays on while that cylinder expands, so
 *
 *   p = (V0/V)^gamma (p0 + c),   c set at each firing (0 = off).
 *
 * ideal and otto differ only in c (the fire hook of each file). */
#ifndef FPEG_MODELS_POLYTROPIC_H
#define FPEG_MODELS_POLYTROPIC_H

#include "engine/model.h"

/* The compiled right-hand side (src/models/polytropic.c). */
extern const fpeg_kernel fpeg_poly_kernel;

fpeg_status fpeg_poly_load(fpeg_lanes *L, int l);
void fpeg_poly_pressures(const fpeg_lanes *L, int l, const double *y,
                         double *pl, double *pr);
/* Switches the combustion term coef on in the cylinder on side `burn` (+1
 * right) and off in the other (scavenged at its bottom dead centre). */
void fpeg_poly_burn(fpeg_lanes *L, int l, int burn, double coef);

#endif
