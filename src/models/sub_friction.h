/* Private: Coulomb friction (MODEL.md "Losses", 3): a force of size
 * f_coulomb against the motion.  Between two turning points the direction
 * of travel (the lane's dirv) is constant, so the right-hand side stays
 * smooth inside a half cycle and RK4 keeps its order; f_coulomb = 0 adds
 * exactly -0 to the force. */
#ifndef FPEG_MODELS_SUB_FRICTION_H
#define FPEG_MODELS_SUB_FRICTION_H

#include "engine/kernel.h"

/* The force on the rod [N] for friction fc and direction dir (+1, -1). */
FPEG_INLINE double fpeg_friction_force(double fc, double dir)
{
    return -fc * dir;
}

/* Its dissipation rate fc |v| [W] (v has the sign of dir). */
FPEG_INLINE double fpeg_friction_power(double fc, double dir, double v)
{
    return fc * dir * v;
}

#endif
