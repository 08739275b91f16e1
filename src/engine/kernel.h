/* Private: the RK4 lane kernel as a template that each model file
 * instantiates with its own right-hand side, so every model (and every
 * sub-model combination) is compiled into its own branch-free vectorised
 * step (GSL odeiv2: one method, one file; here one rhs, one step).
 *
 * A model names the state rows it integrates in an X-list, e.g.
 *
 *   #define MY_STATE(X) FPEG_ROD_STATE(X) X(gl) X(gr)
 *   FPEG_STATE(my_st, MY_STATE)
 *   FPEG_INLINE my_st my_rhs(const fpeg_lanes *L, int l, my_st y)
 *   { ... }
 *   FPEG_KERNEL(mine, my_st, MY_STATE, my_rhs)
 *   static const fpeg_kernel my_kernel = FPEG_KERNEL_ENTRY(mine);
 *
 * which defines the struct of named doubles (passed by value, so the
 * vectoriser keeps it in registers: local arrays in a simd loop become
 * scatter stores), the vector step mine_step and its scalar forms.  The rows are
 * the Y_<name> components of engine_impl.h.
 *
 * The step is Kutta's classical fourth-order method with a fixed step h in
 * the transformed time s (dt/ds = g(x), docs/numerics.md), over FPEG_LANES
 * lanes in one `#pragma omp simd` loop; it also raises the event flags the
 * scalar engine code acts on. */
#ifndef FPEG_KERNEL_H
#define FPEG_KERNEL_H

#include <math.h>

#include "engine/engine_impl.h"
#include "engine/model.h"

#if defined(__GNUC__)
#define FPEG_INLINE static inline __attribute__((always_inline))
#else
#define FPEG_INLINE static inline
#endif

/* Event flags, as doubles in the vector loop (int/double mixing defeats the
 * vectoriser on SSE/AVX2). */
enum {
    FPEG_F_TP = 1,    /* velocity left the direction of travel */
    FPEG_F_PEAK = 2,  /* acceleration changed sign: a speed maximum */
    FPEG_F_COLL = 4,  /* beyond the collision limit */
    FPEG_F_STALL = 8, /* no turning point for too long */
    FPEG_F_TIME = 16, /* time limit */
    FPEG_F_NAN = 32,
    FPEG_F_EVENT = 64, /* the model's switching function crossed zero */
    FPEG_F_HEAD = 128, /* a colliding rod reached the head (dt/ds -> 0) */
    FPEG_F_GUARD = 256 /* no turning point for far longer than any cycle */
};

/* The rows every model integrates: the rod and its quadratures. */
#define FPEG_ROD_STATE(X) X(x) X(v) X(t) X(el) X(ev) X(wg)

#define FPEG_ST_FIELD_(n)    double n;
#define FPEG_ST_FROM_(n)     s.n = y[Y_##n];
#define FPEG_ST_TO_(n)       d[Y_##n] = s.n;
#define FPEG_ST_AXPY_(n)     r.n = y.n + a * k.n;
#define FPEG_ST_RK4_(n)      r.n = y.n + h6 * (k1.n + 2.0 * (k2.n + k3.n) + k4.n);
/* the vector loop's loads and stores of lane l (arrays named, so the
 * vectoriser sees plain strided accesses) */
#define FPEG_ST_LOADY_(n)    y0.n = L->y[Y_##n][l];
#define FPEG_ST_LOADK_(n)    k1.n = L->k1[Y_##n][l];
#define FPEG_ST_SAVEY_(n)    L->y_old[Y_##n][l] = y0.n;
#define FPEG_ST_SAVEK_(n)    L->k1_old[Y_##n][l] = k1.n;
#define FPEG_ST_STOREY_(n)   L->y[Y_##n][l] = yn.n;
#define FPEG_ST_STOREK_(n)   L->k1[Y_##n][l] = kn.n;

#define FPEG_STATE(T, COMPS)                                                   \
    typedef struct {                                                           \
        COMPS(FPEG_ST_FIELD_)                                                  \
    } T;

/* The rod's part of dy/ds for a gas (or forcing) force f and a force fx
 * that is not the gas's (friction, a generator current): Newton's law
 * m x'' = f + fx - (c_mag + c_vis) x' and the quadratures, scaled by g; fx
 * stays out of the gas-work quadrature wg, so wg remains the indicated
 * work.  FPEG_ROD_RHS: no such force. */
#define FPEG_ROD_RHS_X(d, L, l, y, f, fx, g)                                   \
    do {                                                                       \
        double a_ = ((f) + (fx) - ((L)->cmag[l] + (L)->cvis[l]) * (y).v) *     \
                    (L)->inv_m[l];                                             \
        (d).x = (g) * (y).v;                                                   \
        (d).v = (g) * a_;                                                      \
        (d).t = (g);                                                           \
        (d).el = (g) * (L)->cmag[l] * (y).v * (y).v;                           \
        (d).ev = (g) * (L)->cvis[l] * (y).v * (y).v;                           \
        (d).wg = (g) * (f) * (y).v;                                            \
    } while (0)
#define FPEG_ROD_RHS(d, L, l, y, f, g) FPEG_ROD_RHS_X(d, L, l, y, f, 0.0, g)

/* dt/ds = 1 - (x/Ls)^2 (ils2 = 0 turns the transformation off). */
FPEG_INLINE double fpeg_time_g(const fpeg_lanes *L, int l, double x)
{
    return 1.0 - L->ils2[l] * x * x;
}

/* target_clones gives AVX-512, AVX2 and SSE variants in one binary. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) &&         \
    !defined(__SANITIZE_ADDRESS__)
#define FPEG_CLONES                                                            \
    __attribute__((                                                            \
        target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define FPEG_CLONES
#endif

#define FPEG_KERNEL(NAME, T, COMPS, RHS)                                       \
    FPEG_INLINE T NAME##_axpy(T y, double a, T k)                              \
    {                                                                          \
        T r;                                                                   \
        COMPS(FPEG_ST_AXPY_)                                                   \
        return r;                                                              \
    }                                                                          \
    /* One classical RK4 step of length h from y with k1 = f(y). */            \
    FPEG_INLINE T NAME##_rk4(const fpeg_lanes *L, int l, T y, T k1, double h)  \
    {                                                                          \
        T k2 = RHS(L, l, NAME##_axpy(y, 0.5 * h, k1));                         \
        T k3 = RHS(L, l, NAME##_axpy(y, 0.5 * h, k2));                         \
        T k4 = RHS(L, l, NAME##_axpy(y, h, k3));                               \
        double h6 = h / 6.0;                                                   \
        T r;                                                                   \
        COMPS(FPEG_ST_RK4_)                                                    \
        return r;                                                              \
    }                                                                          \
    FPEG_INLINE T NAME##_from(const double *y)                                 \
    {                                                                          \
        T s;                                                                   \
        COMPS(FPEG_ST_FROM_)                                                   \
        return s;                                                              \
    }                                                                          \
    FPEG_INLINE void NAME##_put(T s, double *d)                                \
    {                                                                          \
        COMPS(FPEG_ST_TO_)                                                     \
    }                                                                          \
    FPEG_INLINE void NAME##_to(T s, double *d)                                 \
    {                                                                          \
        for (int j = 0; j < NY; j++)                                           \
            d[j] = 0.0;                                                        \
        NAME##_put(s, d);                                                      \
    }                                                                          \
    static void NAME##_rhs1(const fpeg_lanes *L, int l, const double *y,       \
                            double *d)                                         \
    {                                                                          \
        NAME##_to(RHS(L, l, NAME##_from(y)), d);                               \
    }                                                                          \
    static void NAME##_sub(const fpeg_lanes *L, int l, const double *y0,       \
                           const double *k0, double h, double *out)            \
    {                                                                          \
        T r = NAME##_rk4(L, l, NAME##_from(y0), NAME##_from(k0), h);           \
        /* rows the model does not integrate keep their values */              \
        for (int j = 0; j < NY; j++)                                           \
            out[j] = y0[j];                                                    \
        NAME##_put(r, out);                                                    \
    }                                                                          \
    FPEG_CLONES static void NAME##_step(fpeg_lanes *L)                         \
    {                                                                          \
        _Pragma("omp simd") for (int l = 0; l < W; l++)                        \
        {                                                                      \
            T y0, k1, yn, kn;                                                  \
            COMPS(FPEG_ST_LOADY_)                                              \
            COMPS(FPEG_ST_LOADK_)                                              \
            COMPS(FPEG_ST_SAVEY_)                                              \
            COMPS(FPEG_ST_SAVEK_)                                              \
            yn = NAME##_rk4(L, l, y0, k1, L->h[l]);                            \
            kn = RHS(L, l, yn);                                                \
            COMPS(FPEG_ST_STOREY_)                                             \
            COMPS(FPEG_ST_STOREK_)                                             \
            L->s[l] += L->h[l];                                                \
            double dir = L->dirv[l];                                           \
            double fl = 0.0;                                                   \
            fl += (dir * yn.v <= 0.0) ? (double)FPEG_F_TP : 0.0;               \
            fl += ((dir * k1.v > 0.0) & (dir * kn.v <= 0.0))                   \
                      ? (double)FPEG_F_PEAK                                    \
                      : 0.0;                                                   \
            fl += (fabs(yn.x) < L->xlim[l]) ? 0.0 : (double)FPEG_F_COLL;       \
            fl += (isfinite(yn.v) & isfinite(kn.v) & isfinite(yn.x))           \
                      ? 0.0                                                    \
                      : (double)FPEG_F_NAN;                                    \
            fl += (yn.t - L->tlast[l] > L->tstall[l]) ? (double)FPEG_F_STALL   \
                                                      : 0.0;                   \
            fl += (yn.t > L->tmaxv[l]) ? (double)FPEG_F_TIME : 0.0;            \
            fl += (L->ev_x[l] * yn.x + L->ev_t[l] * yn.t - L->ev_c[l] >= 0.0)  \
                      ? (double)FPEG_F_EVENT                                   \
                      : 0.0;                                                   \
            fl += (1.0 - L->ils2[l] * yn.x * yn.x < L->ghead[l])               \
                      ? (double)FPEG_F_HEAD                                    \
                      : 0.0;                                                   \
            double nh = L->nhalf[l] + 1.0;                                     \
            L->nhalf[l] = nh;                                                  \
            fl += (nh > L->nhalf_max[l]) ? (double)FPEG_F_GUARD : 0.0;         \
            L->flag[l] = fl * L->active[l];                                    \
        }                                                                      \
    }

/* The fpeg_kernel initialiser of a kernel defined with FPEG_KERNEL, and the
 * same with kernel flags (FPEG_MT_*) and a steps factor. */
#define FPEG_KERNEL_ENTRY(NAME) {NAME##_step, NAME##_rhs1, NAME##_sub, 0, 1.0}
#define FPEG_KERNEL_ENTRY_F(NAME, FLAGS, STEPS_FACTOR)                         \
    {NAME##_step, NAME##_rhs1, NAME##_sub, (FLAGS), (STEPS_FACTOR)}

#endif
