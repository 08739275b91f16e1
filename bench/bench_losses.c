/* The loss sub-models (issue 10): convergence order per sub-model, the
 * validation table at the paper's prototype, and the cost of a case with
 * every sub-model on.
 *
 *   build/bench/bench_losses order    # error against steps per cycle
 *   build/bench/bench_losses table    # prototype: each sub-model alone
 *   build/bench/bench_losses speed    # cases/s, 1 thread, vs loss-free
 *
 * Runs on realgas in both cv forms: cv(T) of the NASA polynomials, and
 * constant cv (gamma = 1.3, the otto gas). */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fpeg/engine.h"

typedef struct {
    const char *name;
    void (*set)(fpeg_params *p);
} sub;

static void s_none(fpeg_params *p)
{
    (void)p;
}
static void s_wiebe(fpeg_params *p)
{
    p->combustion = FPEG_COMBUSTION_WIEBE;
}
static void s_hohenberg(fpeg_params *p)
{
    p->heat_transfer = FPEG_HEAT_TRANSFER_HOHENBERG;
}
static void s_constant(fpeg_params *p)
{
    p->heat_transfer = FPEG_HEAT_TRANSFER_CONSTANT;
}
static void s_friction(fpeg_params *p)
{
    p->f_coulomb = 80.0;
}
static void s_circuit(fpeg_params *p)
{
    p->generator = FPEG_GENERATOR_CIRCUIT;
}
static void s_coil(fpeg_params *p)
{
    p->generator = FPEG_GENERATOR_CIRCUIT;
    p->l_coil = 0.010;
}
static void s_all(fpeg_params *p)
{
    s_wiebe(p);
    s_hohenberg(p);
    s_friction(p);
    s_coil(p);
}

static const sub subs[] = {
    {"loss-free", s_none},
    {"wiebe", s_wiebe},
    {"hohenberg", s_hohenberg},
    {"constant h 500", s_constant},
    {"friction 80 N", s_friction},
    {"circuit", s_circuit},
    {"circuit l 10 mH", s_coil},
    {"all (wiebe, hohenberg, 80 N, 10 mH)", s_all},
};
#define NSUB ((int)(sizeof subs / sizeof subs[0]))

static void run(const fpeg_params *p, int cv, int steps, double rtol,
                fpeg_result *r)
{
    fpeg_integrator in;
    fpeg_params q = *p;
    fpeg_integrator_default(&in);
    q.gamma_model = cv ? FPEG_GAMMA_MODEL_CONSTANT : FPEG_GAMMA_MODEL_NASA;
    if (steps) {
        in.steps_per_cycle = steps;
        in.adapt_steps = 0;
    }
    if (rtol > 0.0)
        in.rtol = rtol;
    fpeg_run_case(FPEG_MODEL_REALGAS, &in, &q, r);
}

static double gas_balance(const fpeg_result *r)
{
    const double *v = r->v;
    double fuel = 2.0 * v[FPEG_OUT_f] * v[FPEG_OUT_q_comb];
    return fabs(v[FPEG_OUT_p_indicated] + v[FPEG_OUT_p_wall] +
                v[FPEG_OUT_p_exhaust] - fuel) /
           fuel;
}

static double rod_balance(const fpeg_result *r)
{
    const double *v = r->v;
    double fuel = 2.0 * v[FPEG_OUT_f] * v[FPEG_OUT_q_comb];
    return fabs(v[FPEG_OUT_p_indicated] - v[FPEG_OUT_power] -
                v[FPEG_OUT_p_copper] - v[FPEG_OUT_p_friction]) /
           fuel;
}

/* Half fuel (the loss-free engines collide at the prototype's full fuel),
 * a spark 6 mm before the head (at 4 mm this engine never gets there). */
static void order(void)
{
    enum { NS = 4 };
    const int steps[NS] = {100, 200, 400, 800};
    printf("| sub-model | cv | rel. error in power at N = 100, 200, 400, "
           "800 | order | gas balance at N = 100 .. 800 | rod balance |\n"
           "|---|---|---|---|---|---|\n");
    for (int cv = 1; cv >= 0; cv--)
        for (int k = 0; k < NSUB; k++) {
            fpeg_params p;
            fpeg_params_default(&p);
            p.eta_comb = 0.5;
            p.ignition_gap = 0.006;
            subs[k].set(&p);
            if (subs[k].set == s_all) /* heat losses: more fuel to start */
                p.eta_comb = 0.8;
            fpeg_result ref, r[NS];
            run(&p, cv, 12800, 1e-13, &ref);
            printf("| %s | %s |", subs[k].name, cv ? "constant" : "cv(T)");
            double e[NS];
            for (int i = 0; i < NS; i++) {
                run(&p, cv, steps[i], 1e-13, &r[i]);
                e[i] =
                    fabs(r[i].v[FPEG_OUT_power] / ref.v[FPEG_OUT_power] - 1.0);
                printf(" %.1e", e[i]);
            }
            printf(" | %.1f |", log2(e[NS - 2] / e[NS - 1]));
            for (int i = 0; i < NS; i++)
                printf(" %.1e", gas_balance(&r[i]));
            printf(" |");
            for (int i = 0; i < NS; i++)
                printf(" %.1e", rod_balance(&r[i]));
            printf(" |\n");
        }
}

/* At half fuel the engine with losses turns 8-10 mm before the head: a
 * spark at the default 4 mm would never come (a misfire). */
static void table_at(double eta, double gap)
{
    printf("\neta_comb = %g (Q = %s), ignition_gap %g mm:\n\n", eta,
           eta == 1.0 ? "268.5 J, the prototype" : "134 J", 1e3 * gap);
    printf("| cv | sub-models | status | f [Hz] | amplitude [mm] | gap [mm] "
           "| power [kW] | efficiency | eta_indicated | wall | exhaust | "
           "friction | copper | load | friction / indicated |\n"
           "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
           "---:|---:|\n");
    for (int cv = 0; cv < 2; cv++)
        for (int k = 0; k < NSUB; k++) {
            fpeg_params p;
            fpeg_params_default(&p);
            p.eta_comb = eta;
            p.ignition_gap = gap;
            subs[k].set(&p);
            fpeg_result r;
            run(&p, cv, 0, 0.0, &r);
            const double *v = r.v;
            printf("| %s | %s | %s |", cv ? "constant" : "cv(T)", subs[k].name,
                   fpeg_status_str(r.status));
            if (r.status != FPEG_STATUS_OK) {
                printf(" | | | | | | | | | | | |\n");
                continue;
            }
            double fuel = 2.0 * v[FPEG_OUT_f] * v[FPEG_OUT_q_comb];
            printf(" %.2f | %.2f | %.2f | %.2f | %.1f %% | %.1f %% | %.1f %% "
                   "| %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f %% |\n",
                   v[FPEG_OUT_f], 1e3 * v[FPEG_OUT_amplitude],
                   1e3 * v[FPEG_OUT_gap], 1e-3 * v[FPEG_OUT_power],
                   100 * v[FPEG_OUT_efficiency],
                   100 * v[FPEG_OUT_eta_indicated],
                   100 * v[FPEG_OUT_p_wall] / fuel,
                   100 * v[FPEG_OUT_p_exhaust] / fuel,
                   100 * v[FPEG_OUT_p_friction] / fuel,
                   100 * v[FPEG_OUT_p_copper] / fuel,
                   100 * v[FPEG_OUT_power] / fuel,
                   100 * v[FPEG_OUT_p_friction] / v[FPEG_OUT_p_indicated]);
        }
}

static double cpu_time(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One thread, the same 96 cases (eta_comb 0.6 .. 0.75, mass 4 .. 6 kg,
 * spark 8 mm before the head) for each model and sub-model; the process's
 * CPU time, the least of 5 (the machine is shared: wall time and medians
 * carry the neighbours' load). */
static void speed(void)
{
    enum { N = 96, REPS = 5 };
    fpeg_params *c = malloc(N * sizeof *c);
    fpeg_result *r = malloc(N * sizeof *r);
    printf("| model | sub-models | cases/s (1 thread) | ok | mean cycles | "
           "time / otto |\n|---|---|---:|---:|---:|---:|\n");
    double t_otto = 0.0;
    for (int m = 0; m < 3; m++)
        for (int k = 0; k < (m ? NSUB : 1); k++) {
            fpeg_model model = m == 0 ? FPEG_MODEL_OTTO : FPEG_MODEL_REALGAS;
            fpeg_integrator in;
            fpeg_integrator_default(&in);
            for (int i = 0; i < N; i++) {
                fpeg_params_default(&c[i]);
                c[i].eta_comb = 0.6 + 0.15 * i / (N - 1.0);
                c[i].mass = 4.0 + 2.0 * ((i * 7) % N) / (N - 1.0);
                c[i].ignition_gap = 0.008;
                c[i].gamma_model = m == 1 ? FPEG_GAMMA_MODEL_CONSTANT
                                          : FPEG_GAMMA_MODEL_NASA;
                subs[k].set(&c[i]);
            }
            double t[REPS];
            fpeg_run_batch(model, &in, c, r, N, 1); /* warm up */
            for (int j = 0; j < REPS; j++) {
                double t0 = cpu_time();
                fpeg_run_batch(model, &in, c, r, N, 1);
                t[j] = cpu_time() - t0;
            }
            qsort(t, REPS, sizeof *t, cmp);
            double med = t[0], cyc = 0.0;
            int ok = 0;
            for (int i = 0; i < N; i++)
                if (r[i].status == FPEG_STATUS_OK) {
                    ok++;
                    cyc += r[i].v[FPEG_OUT_cycles];
                }
            if (m == 0)
                t_otto = med;
            printf("| %s | %s | %.0f | %d | %.1f | %.2f |\n",
                   m == 0   ? "otto"
                   : m == 1 ? "realgas constant cv"
                            : "realgas cv(T)",
                   subs[k].name, N / med, ok, ok ? cyc / ok : 0.0,
                   med / t_otto);
        }
    free(c);
    free(r);
}

int main(int argc, char **argv)
{
    const char *what = argc > 1 ? argv[1] : "table";
    if (!strcmp(what, "order"))
        order();
    else if (!strcmp(what, "speed"))
        speed();
    else {
        table_at(1.0, 0.004);
        table_at(0.5, 0.010);
    }
    return 0;
}
