/* Private: the generator as an electric circuit (MODEL.md "Losses", 4): a
 * permanent-magnet linear machine with EMF constant k_e, coil resistance
 * r_coil and inductance l_coil, and a load r_load,
 *   l_coil di/dt = k_e v - (r_coil + r_load) i,  force on the rod -k_e i.
 * The kernel integrates q = k_e i [N], the force itself:
 *   dq/dt = a1 v - a2 q,  a1 = k_e^2 / l_coil,  a2 = R / l_coil,
 * and int q^2 dt, from which the load and copper losses follow.  With
 * l_coil = 0 the current is k_e v / R: the damper c_mag = k_e^2 / R, which
 * runs as the damper (no state), its dissipation shared r_load : r_coil. */
#ifndef FPEG_MODELS_SUB_CIRCUIT_H
#define FPEG_MODELS_SUB_CIRCUIT_H

#include "engine/kernel.h"

/* dq/dt */
FPEG_INLINE double fpeg_circuit_rate(double a1, double a2, double v, double q)
{
    return a1 * v - a2 * q;
}

#endif
