/* fpeg: the optimizer's local searches evaluated together (opt_impl.h,
 * fpeg_opt_pool_run).
 *
 * A local search is sequential: NLopt asks for one case, waits for it, asks
 * for the next.  One case alone fills one lane of a lane set of FPEG_LANES
 * and costs what FPEG_LANES cases cost.  So each search of a stage runs in a
 * thread of its own that, instead of simulating its case, posts it and
 * sleeps; the driver (the calling thread) waits until every search still
 * running has posted one, runs all of them as one fpeg_run_batch (their
 * cases share lane sets, over the driver's OpenMP threads), hands the
 * results back and wakes the searches: rounds, as many as the longest
 * search has evaluations.  A case's result depends on nothing but the case
 * (lanes are independent, fpeg_run_batch is fpeg_run_case bit for bit), so
 * every search makes the same evaluations as on its own, and the answer
 * does not change.
 *
 * At most FPEG_OPT_POOL_MAX searches run at once (a thread each, sleeping
 * but for NLopt's own arithmetic); a search thread that finishes takes the
 * next one.  Without threads (pthread_create fails) or memory, the searches
 * run one after the other on the caller's thread, each case on its own. */
#define _POSIX_C_SOURCE 200809L

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "opt_impl.h"

/* Search threads of one pool. */
#define FPEG_OPT_POOL_MAX 64

struct fpeg_opt_pool {
    pthread_mutex_t mu;
    pthread_cond_t posted;   /* to the driver: a case was posted, or a
                              * search thread ended */
    pthread_cond_t answered; /* to the searches: a round's results are in */
    int nthreads, running;   /* search threads, those not ended */
    int waiting;             /* of those, with a case posted */
    long round;              /* rounds answered */
    fpeg_opt_take_fn take;   /* the next search, or -1 */
    void *take_user;
    fpeg_opt_run *const *runs;
    const fpeg_opt_problem *P;
    /* per search thread: its case, its result, whether posted */
    fpeg_params *cases;
    fpeg_result *results;
    char *has;
};

typedef struct {
    fpeg_opt_pool *pool;
    int slot;
} fpeg_opt_pool_arg;

void fpeg_opt_pool_eval(fpeg_opt_pool *pool, int slot, const fpeg_params *p,
                        fpeg_result *r)
{
    pthread_mutex_lock(&pool->mu);
    long round = pool->round;
    pool->cases[slot] = *p;
    pool->has[slot] = 1;
    pool->waiting++;
    pthread_cond_signal(&pool->posted);
    while (pool->round == round)
        pthread_cond_wait(&pool->answered, &pool->mu);
    *r = pool->results[slot];
    pthread_mutex_unlock(&pool->mu);
}

static void *fpeg_opt_pool_search(void *arg)
{
    const fpeg_opt_pool_arg *a = arg;
    fpeg_opt_pool *pool = a->pool;
    for (;;) {
        pthread_mutex_lock(&pool->mu);
        int i = pool->take(pool->take_user);
        pthread_mutex_unlock(&pool->mu);
        if (i < 0)
            break;
        fpeg_opt_run *R = pool->runs[i];
        R->pool = pool;
        R->slot = a->slot;
        fpeg_opt_run_search(R);
        R->pool = NULL;
    }
    pthread_mutex_lock(&pool->mu);
    pool->running--;
    pthread_cond_signal(&pool->posted);
    pthread_mutex_unlock(&pool->mu);
    return NULL;
}

/* The driver: a round whenever every running search has posted a case. */
static void fpeg_opt_pool_drive(fpeg_opt_pool *pool, int threads)
{
    int n = pool->nthreads;
    fpeg_params *cases = malloc((size_t)n * sizeof *cases);
    fpeg_result *res = malloc((size_t)n * sizeof *res);
    int *slot = malloc((size_t)n * sizeof *slot);
    int batch = cases && res && slot;
    pthread_mutex_lock(&pool->mu);
    for (;;) {
        while (pool->running > 0 && pool->waiting < pool->running)
            pthread_cond_wait(&pool->posted, &pool->mu);
        if (pool->running == 0)
            break;
        /* Every running search waits for its case: nothing moves but this
         * thread until the round is answered. */
        pthread_mutex_unlock(&pool->mu);
        int m = 0;
        for (int s = 0; batch && s < n; s++)
            if (pool->has[s]) {
                cases[m] = pool->cases[s];
                slot[m++] = s;
            }
        if (batch && fpeg_run_batch(pool->P->model, &pool->P->integ, cases, res,
                                    (size_t)m, threads) == FPEG_OK) {
            for (int j = 0; j < m; j++)
                pool->results[slot[j]] = res[j];
        } else {
            /* no room for a batch: each case on its own */
            for (int s = 0; s < n; s++)
                if (pool->has[s])
                    fpeg_run_case(pool->P->model, &pool->P->integ,
                                  &pool->cases[s], &pool->results[s]);
        }
        pthread_mutex_lock(&pool->mu);
        memset(pool->has, 0, (size_t)n);
        pool->waiting = 0;
        pool->round++;
        pthread_cond_broadcast(&pool->answered);
    }
    pthread_mutex_unlock(&pool->mu);
    free(cases);
    free(res);
    free(slot);
}

int fpeg_opt_pool_run(const fpeg_opt_problem *P, fpeg_opt_run *const *runs,
                      int k, fpeg_opt_take_fn take, void *take_user,
                      int threads)
{
    fpeg_opt_pool pool;
    pthread_t tid[FPEG_OPT_POOL_MAX];
    fpeg_opt_pool_arg arg[FPEG_OPT_POOL_MAX];
    int n = k < FPEG_OPT_POOL_MAX ? k : FPEG_OPT_POOL_MAX, started = 0;
    if (n < 1)
        return FPEG_OK;
    memset(&pool, 0, sizeof pool);
    pool.P = P;
    pool.runs = runs;
    pool.take = take;
    pool.take_user = take_user;
    pool.nthreads = n;
    pool.cases = malloc((size_t)n * sizeof *pool.cases);
    pool.results = malloc((size_t)n * sizeof *pool.results);
    pool.has = calloc((size_t)n, 1);
    if (!pool.cases || !pool.results || !pool.has) {
        free(pool.cases);
        free(pool.results);
        free(pool.has);
        return FPEG_ENOMEM;
    }
    pthread_mutex_init(&pool.mu, NULL);
    pthread_cond_init(&pool.posted, NULL);
    pthread_cond_init(&pool.answered, NULL);
    pthread_mutex_lock(&pool.mu);
    for (int s = 0; s < n; s++) {
        arg[s].pool = &pool;
        arg[s].slot = s;
        if (pthread_create(&tid[s], NULL, fpeg_opt_pool_search, &arg[s]) != 0)
            break;
        started++;
    }
    pool.running = started;
    pthread_mutex_unlock(&pool.mu);
    if (started > 0)
        fpeg_opt_pool_drive(&pool, threads);
    for (int s = 0; s < started; s++)
        pthread_join(tid[s], NULL);
    pthread_cond_destroy(&pool.answered);
    pthread_cond_destroy(&pool.posted);
    pthread_mutex_destroy(&pool.mu);
    free(pool.cases);
    free(pool.results);
    free(pool.has);
    /* No thread at all: the caller runs what is left of the queue. */
    return started > 0 ? FPEG_OK : FPEG_ENOMEM;
}
