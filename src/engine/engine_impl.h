/* Private: the lane engine's layout, shared by the engine (src/engine/) and
 * the model files (src/models/).  Nothing outside those directories includes
 * it.  The engine knows the rod (x, v, t and the mechanical quadratures);
 * everything about the gas belongs to a model and is reached through its
 * type table (model.h). */
#ifndef FPEG_ENGINE_IMPL_H
#define FPEG_ENGINE_IMPL_H

#include "fpeg/engine.h"

#define W FPEG_LANES

/* State vector components: every row of the structure-of-arrays state.  A
 * model integrates the rod's rows (x .. wg) and any of the others it names
 * in its component list (kernel.h); the rest stay 0 for it.  Quadratures
 * (el, ev, wg, gm) never feed back. */
enum {
    Y_x,  /* rod position [m] */
    Y_v,  /* rod velocity [m/s] */
    Y_t,  /* physical time [s] (the integration variable is s, dt/ds = g) */
    Y_el, /* load dissipation  int c_mag v^2 dt [J] */
    Y_ev, /* viscous dissipation int c_vis v^2 dt [J] */
    Y_wg, /* gas (or forcing) work int F v dt [J] */
    Y_gm, /* a model's quadrature, e.g. int gamma_mean dt */
    Y_gl, /* gas state of the left cylinder (the model's: T, p) */
    Y_gr, /* gas state of the right cylinder */
    Y_u0, /* further rows a model may name (a coil current, loss */
    Y_u1, /* quadratures, ...): the model file says what they hold */
    Y_u2,
    Y_u3,
    Y_u4,
    NY
};

/* Per-lane model coefficients: rows of L->mp that a model indexes with its
 * own enum (at most FPEG_MP_MAX). */
#define FPEG_MP_MAX 8
/* Per-lane scalars a model keeps in its lane's control block. */
#define FPEG_MD_MAX 4

/* Per-lane bookkeeping, touched only at events (scalar code). */
typedef struct {
    int64_t tag;
    int busy;     /* a case is loaded */
    int finished; /* waits for harvest */
    fpeg_status status;
    fpeg_status closed_status; /* closed-form models: the closed form's */
    fpeg_params p;
    fpeg_derived d;
    double md[FPEG_MD_MAX]; /* the model's per-lane scalars */
    double h_fixed;         /* 0 until the first cycle has set the step */
    int dir;                /* +1 moving right, -1 moving left */
    int cycles;             /* completed cycles (right turning point to right) */
    int segment;            /* cycles since the last restart */
    int stable;             /* consecutive cycles that agree */
    int colliding; /* passed the collision limit; ends at the turning point */
    double s_start; /* s at the start of the current cycle */
    double t_start; /* time of the turning point that started it */
    double y_start[NY];
    double x_left; /* left turning point of the current cycle */
    int seen_left; /* the current cycle has passed its left turning point */
    /* peaks and energy bookkeeping of the current cycle: peak pressure and
     * speed, peak gas temperature (models with a temperature), heat added,
     * internal energy dropped at scavenging */
    double pmax, vmax, tmax, q_added, u_scav;
    /* the peaks of each half: fired pressure by side, speed by direction
     * ([1] right / moving right); pmax and vmax are their maxima */
    double pk[2], vk[2];
    double prev_period, prev_xr, prev_xl; /* previous cycle */
    /* The return map's last sample: a cycle that started at zp ended at
     * zp + fp (have_sample: one is recorded; fixed_cycle: the cycle now
     * running started with the step already fixed). */
    double zp, fp;
    int have_sample, fixed_cycle;
    int prev_fixed;     /* the sample's cycle ran on the fixed step */
    fpeg_result res_p;  /* that cycle's outputs */
    double pk_p[2], vk_p[2]; /* and its peaks of each half */
    fpeg_result res;
} fpeg_lane_ctl;

struct fpeg_model_type;
struct fpeg_kernel;

struct fpeg_lanes {
    /* Hot structure-of-arrays state, one column per lane. */
    _Alignas(64) double y[NY][W];
    _Alignas(64) double k1[NY][W]; /* f(y) at the current state */
    _Alignas(64) double y_old[NY][W];
    _Alignas(64) double k1_old[NY][W];
    _Alignas(64) double h[W];    /* step in s; 0 freezes an idle lane */
    _Alignas(64) double s[W];    /* integration variable */
    _Alignas(64) double ls[W];   /* stroke */
    _Alignas(64) double ils2[W]; /* time-transform weight / stroke^2 */
    _Alignas(64) double area[W];
    _Alignas(64) double inv_m[W];
    _Alignas(64) double cmag[W];
    _Alignas(64) double cvis[W];
    _Alignas(64) double mp[FPEG_MP_MAX][W]; /* the model's coefficients */
    _Alignas(64) double xlim[W];   /* collision limit stroke - min_clearance */
    _Alignas(64) double tstall[W]; /* time after a turning point that means
                                      stalled */
    _Alignas(64) double tlast[W];  /* time of the last turning point */
    _Alignas(64) double dirv[W];   /* dir as double */
    _Alignas(64) double tmaxv[W];  /* time limit */
    _Alignas(64) double flag[W]; /* event bits, as doubles for the vectoriser */
    /* full steps since the last turning point, and the count past which a
     * case is ended (no turning point for far longer than any cycle) */
    _Alignas(64) double nhalf[W];
    _Alignas(64) double nhalf_max[W];
    /* a colliding rod at g below this has reached the head (-inf: off) */
    _Alignas(64) double ghead[W];
    /* 1 while the lane runs a case (busy and not finished): the kernel
     * clears the flags of the others */
    _Alignas(64) double active[W];
    /* The model's armed switching event, linear in the state:
     * sigma = ev_x x + ev_t t - ev_c crosses zero upward (an ignition
     * position, the end of a burn).  Disarmed: ev_x = ev_t = 0, ev_c = inf. */
    _Alignas(64) double ev_x[W];
    _Alignas(64) double ev_t[W];
    _Alignas(64) double ev_c[W];

    const struct fpeg_model_type *type;
    const struct fpeg_kernel *kern; /* the type's kernel for this set */
    int variant;                    /* -1 until the first case is loaded */
    fpeg_integrator in;
    int trace; /* someone watches: closed-form models integrate too */
    unsigned diag; /* FPEG_DIAG_* switches */
    int nbusy;     /* lanes holding a case */
    int nwait;     /* of them, finished and waiting for harvest */
    fpeg_lane_ctl ctl[W];
};

#endif
