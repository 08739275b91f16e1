/* fpeg: closed-form quantities of a resolved case (MODEL.md "Geometry and
 * charge" and model 1, "linear": the paper's Eq. 7-9, a Taylor expansion of
 * the gas forces about x = 0 and the first Fourier harmonic of the
 * rectangular firing wave, solved by harmonic balance). */
#include "fpeg/params.h"

#include <math.h>

#define FPEG_PI 3.14159265358979323846

/* X = F0 / sqrt((k - m w^2)^2 + (c w)^2), +inf where the denominator is 0. */
static double fpeg_amplitude(double f0, double k, double c, double mass,
                             double w)
{
    double re = k - mass * w * w, im = c * w;
    double den = sqrt(re * re + im * im);
    if (den == 0.0)
        return INFINITY;
    return f0 / den;
}

void fpeg_derived_compute(const fpeg_params *p, fpeg_derived *d)
{
    double g, p0, ls, lc, m, w;
    if (!p || !d)
        return;
    g = p->gamma;
    p0 = p->p_intake;
    ls = p->stroke;
    lc = p->clearance;
    m = p->mass;

    d->area = FPEG_PI * p->bore * p->bore / 4.0;
    d->v0 = d->area * ls;
    d->vc = d->area * lc;
    d->m_air = p0 * d->v0 / (FPEG_R_AIR * p->T_intake);
    d->q = p->q_comb;
    d->dp = p->dp_comb;
    d->c = p->load + p->c_visc;

    d->k = 2.0 * g * p0 * d->area / ls +
           d->dp * d->area * g * pow(lc, g) / pow(ls, g + 1.0);
    d->f_n = sqrt(d->k / m) / (2.0 * FPEG_PI);
    d->f_air = sqrt(2.0 * g * p0 * d->area / (ls * m)) / (2.0 * FPEG_PI);
    d->zeta = d->c / (2.0 * sqrt(d->k * m));
    d->f_d = d->zeta < 1.0 ? d->f_n * sqrt(1.0 - d->zeta * d->zeta) : NAN;
    d->f0 = (4.0 / FPEG_PI) * d->dp * d->area * pow(lc / ls, g);

    d->f_drive = isnan(p->f_drive) ? d->f_n : p->f_drive;
    w = 2.0 * FPEG_PI * d->f_drive;
    d->x_lin = fpeg_amplitude(d->f0, d->k, d->c, m, w);
    d->phase_lin = atan2(d->c * w, d->k - m * w * w);
}

double fpeg_linear_amplitude(const fpeg_derived *d, double mass, double f)
{
    if (!d)
        return NAN;
    return fpeg_amplitude(d->f0, d->k, d->c, mass, 2.0 * FPEG_PI * f);
}
