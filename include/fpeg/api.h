/* fpeg: a flat C API for callers through a foreign-function interface (the
 * Python package postproc/fpeg uses it through ctypes).  Parameters,
 * integrator settings and outputs travel as plain arrays of doubles indexed
 * by the tables of params.h and engine.h (FPEG_PARAM_LIST, FPEG_OUTPUT_LIST,
 * FPEG_INTEGRATOR_LIST), so a caller never depends on a struct layout: it
 * asks for the counts and names at run time.  Sweep specs and optimizer
 * results stay behind handles.  Every function that can fail returns an
 * fpeg_err (error.h) with a message naming what the caller wrote in err. */
#ifndef FPEG_API_H
#define FPEG_API_H

#include <stddef.h>

#include "fpeg/optimize.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Tables.  Names and units are NULL for an id out of range; units are SI
 * ("m", "Pa", "1" for a pure number). */
int fpeg_api_param_count(void);
const char *fpeg_api_param_name(int id);
const char *fpeg_api_param_unit(int id);
int fpeg_api_output_count(void);
const char *fpeg_api_output_name(int id);
const char *fpeg_api_output_unit(int id);
const char *fpeg_api_output_long_name(int id);
int fpeg_api_integrator_count(void);
const char *fpeg_api_integrator_name(int i);
int fpeg_api_model_count(void);
int fpeg_api_status_count(void);

/* MODEL.md's defaults: fpeg_api_param_count() values, NAN where derived. */
void fpeg_api_params_default(double *p);
/* fpeg_api_integrator_count() values in FPEG_INTEGRATOR_LIST order. */
void fpeg_api_integrator_default(double *v);

/* A parameter given by name with a value that may carry a unit ("30 mm",
 * "1.2bar"; a bare number is SI): *id and *si on success.  FPEG_EINVAL with
 * "unknown parameter 'strok' (did you mean 'stroke'?)" or "stroke: ..." (the
 * unit parser's message). */
int fpeg_api_param_parse(const char *name, const char *text, int *id,
                         double *si, char *err, size_t errlen);

/* n cases of `model` (an fpeg_model): params n x fpeg_api_param_count(),
 * row-major, SI, unresolved (NAN: derived); integ NULL or
 * fpeg_api_integrator_count() settings.  Fills outputs (n x
 * fpeg_api_output_count(), NAN where undefined) and status (fpeg_status).
 * n == 1 runs fpeg_run_case, more fpeg_run_batch on `threads` threads (<= 0:
 * the OpenMP default): the results are the same for any n and thread count.
 * FPEG_EINVAL for an unknown model or integrator settings that fail
 * fpeg_integrator_check (a case that fails validation is not an error: its
 * status is invalid). */
int fpeg_api_run(int model, const double *integ, const double *params, size_t n,
                 int threads, double *outputs, int *status, char *err,
                 size_t errlen);
/* One case as fpeg_api_run, recording its trajectory as `fpeg run --trace`
 * does (fpeg_run_case_traced): rows of t, x, v, p_l, p_r (SI; p NAN for
 * linear), up to cap of them into rows (cap x 5).  *nrows gets the number the
 * run made, which may exceed cap: run again with a larger buffer (the run is
 * deterministic) to have them all. */
int fpeg_api_trace(int model, const double *integ, const double *params,
                   double *rows, size_t cap, size_t *nrows, double *outputs,
                   int *status, char *err, size_t errlen);
/* The message fpeg_params_resolve gives for one case (params as above), or ""
 * when it resolves: why a case came back invalid. */
void fpeg_api_params_check(const double *params, char *err, size_t errlen);

/* A sweep spec (path, or YAML/JSON text when text is not NULL; path then
 * names it in messages and locates a `cases:` file) run to out_path, as
 * `fpeg sweep SPEC -o OUT` writes it.  out_path NULL: the spec's output.
 * threads <= 0: the OpenMP default.  *ncases gets the case count (may be
 * NULL). */
int fpeg_api_sweep(const char *path, const char *text, const char *out_path,
                   int threads, size_t *ncases, char *err, size_t errlen);

/* An optimize spec (path or text as for fpeg_api_sweep) searched with the
 * default options on `threads` threads; with out_path not NULL every
 * evaluation is also written there (fpeg_opt_write_h5).  *out gets a result
 * for the accessors below, freed with fpeg_opt_result_destroy. */
int fpeg_api_optimize(const char *path, const char *text, const char *out_path,
                      int threads, fpeg_opt_result **out, char *err,
                      size_t errlen);

/* Numbers of a result by key: "found", "model", "sense" (+1 maximize, -1
 * minimize), "objective" (output id), "nvars", "ncons", "evaluations",
 * "starts", "best_start", "best_eval", "steps_per_cycle",
 * "refined_steps_per_cycle", "refine_rel", "wall_s", "threads"; NAN for an
 * unknown key or one that needs a feasible design when none was found. */
double fpeg_api_opt_number(const fpeg_opt_result *r, const char *key);
/* Text by key: "algorithm", "plan", "stop_reason", "failure"; NULL for an
 * unknown key. */
const char *fpeg_api_opt_text(const fpeg_opt_result *r, const char *key);
/* Variable j: its parameter id and the best design's value (SI). */
int fpeg_api_opt_var(const fpeg_opt_result *r, int j, double *best);
/* Constraint j: its output id, and whether it is active at the best design
 * (fpeg_opt_active with the default active_rtol, nonzero when either bound
 * is). */
int fpeg_api_opt_constraint(const fpeg_opt_result *r, int j, int *active);
/* The best design's outputs (which 0) or those of its refinement (which 1)
 * as for fpeg_api_run.  FPEG_ENOTFOUND when nothing feasible was found. */
int fpeg_api_opt_outputs(const fpeg_opt_result *r, int which, double *outputs,
                         int *status);
/* Every evaluation (fpeg_api_opt_number(r, "evaluations") rows): start (-1:
 * the global sample), index within its start, x (rows x nvars, SI),
 * objective, feasible and status.  Any pointer may be NULL. */
void fpeg_api_opt_evals(const fpeg_opt_result *r, int *start, int *index,
                        double *x, double *objective, int *feasible,
                        int *status);

#ifdef __cplusplus
}
#endif
#endif
