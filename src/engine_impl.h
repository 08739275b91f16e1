/* Private: the lane engine's layout.  Only src/engine*.c include this. */
#ifndef FPEG_ENGINE_IMPL_H
#define FPEG_ENGINE_IMPL_H

#include "fpeg/engine.h"

#define W FPEG_LANES

/* State vector components.  Quadratures (EL, EV, WG, GM) never feed back. */
enum {
    Y_X,  /* rod position [m] */
    Y_V,  /* rod velocity [m/s] */
    Y_T,  /* physical time [s] (the integration variable is s, dt/ds = g) */
    Y_EL, /* load dissipation  int c_mag v^2 dt [J] */
    Y_EV, /* viscous dissipation int c_vis v^2 dt [J] */
    Y_WG, /* gas (or forcing) work int F v dt [J] */
    Y_GM, /* int gamma_mean dt (realgas) [s] */
    Y_TL, /* left gas temperature (realgas) [K] */
    Y_TR, /* right gas temperature (realgas) [K] */
    NY
};

/* Per-lane bookkeeping, touched only at events (scalar code). */
typedef struct {
    int64_t tag;
    int busy;     /* a case is loaded */
    int finished; /* waits for harvest */
    fpeg_status status;
    fpeg_status lin_status; /* linear: the closed form's status */
    fpeg_params p;
    fpeg_derived d;
    double mg;      /* trapped mass per cylinder (realgas) [kg] */
    double h_fixed; /* 0 until the first cycle has set the step */
    int dir;        /* +1 moving right, -1 moving left */
    int steps_half; /* full steps since the last turning point */
    int cycles;     /* completed cycles (right turning point to right) */
    int segment;    /* cycles since the last restart */
    int stable;     /* consecutive cycles that agree */
    int colliding;  /* passed the collision limit; ends at the turning point */
    double s_start; /* s at the start of the current cycle */
    double t_start; /* time of the turning point that started it */
    double y_start[NY];
    double x_left; /* left turning point of the current cycle */
    double pmax, vmax, tmax, q_added, u_scav;
    double prev_period, prev_xr, prev_xl; /* previous cycle */
    double z[4];                          /* Steffensen iterates */
    int nz;
    fpeg_result res;
} fpeg_lane_ctl;

struct fpeg_lanes {
    /* Hot structure-of-arrays state, one column per lane. */
    _Alignas(64) double y[NY][W];
    _Alignas(64) double k1[NY][W]; /* f(y) at the current state */
    _Alignas(64) double y_old[NY][W];
    _Alignas(64) double k1_old[NY][W];
    _Alignas(64) double h[W];    /* step in s; 0 freezes an idle lane */
    _Alignas(64) double s[W];    /* integration variable */
    _Alignas(64) double ls[W];   /* stroke */
    _Alignas(64) double lnls[W]; /* log(stroke) */
    _Alignas(64) double ils2[W]; /* time-transform weight / stroke^2 */
    _Alignas(64) double area[W];
    _Alignas(64) double inv_m[W];
    _Alignas(64) double cmag[W];
    _Alignas(64) double cvis[W];
    _Alignas(64) double p0[W];
    _Alignas(64) double gam[W];
    _Alignas(64) double cl[W]; /* combustion coefficient, left (0 = off) */
    _Alignas(64) double cr[W];
    _Alignas(64) double klin[W]; /* linear: stiffness, forcing amplitude, w */
    _Alignas(64) double f0[W];
    _Alignas(64) double wdrv[W];
    _Alignas(64) double bgas[W];   /* realgas: m_g R / A */
    _Alignas(64) double cvc[W];    /* realgas constant cv (gamma_constant) */
    _Alignas(64) double xlim[W];   /* collision limit stroke - min_clearance */
    _Alignas(64) double tstall[W]; /* time after a turning point that means
                                      stalled */
    _Alignas(64) double tlast[W];  /* time of the last turning point */
    _Alignas(64) double dirv[W];   /* dir as double */
    _Alignas(64) double tmaxv[W];  /* time limit */
    _Alignas(64) double flag[W]; /* event bits, as doubles for the vectoriser */

    fpeg_model model;
    fpeg_integrator in;
    int integrate_linear; /* integrate the linear model's transient (traces) */
    fpeg_lane_ctl ctl[W];
};

#endif
