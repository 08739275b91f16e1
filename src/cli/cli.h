/* Private to the fpeg program: one function per subcommand. */
#ifndef FPEG_CLI_H
#define FPEG_CLI_H

#include <signal.h>
#include <stdio.h>

#include "fpeg/engine.h"

int fpeg_cli_run(int argc, char **argv);
int fpeg_cli_sweep(int argc, char **argv);
int fpeg_cli_optimize(int argc, char **argv);

/* Runs fn(argc, argv) of subcommand name: in the MPI build between
 * fpeg_mpi_begin and fpeg_mpi_end (every rank runs the same command line;
 * rank 0 speaks for the job), else as it is. */
int fpeg_cli_with_mpi(const char *name, int (*fn)(int, char **), int argc,
                      char **argv);

/* Exit statuses. */
enum { FPEG_EXIT_OK = 0, FPEG_EXIT_FAIL = 1, FPEG_EXIT_USAGE = 2 };

/* The exit status for a library error code (fpeg/error.h): 2 for what the
 * user can fix (FPEG_EINVAL; FPEG_EBADFILE, a journal or file of theirs;
 * FPEG_EBUSY, their own other run; FPEG_ESTATE), 1 for the rest (a failing
 * system or HDF5 call, out of memory). */
int fpeg_cli_exit_status(int rc);

/* SIGINT and SIGTERM: the one piece of process state a signal handler may
 * touch (C11 7.14.1.1), which signal asked the run to stop, 0 for none.
 * fpeg_cli_signals_catch clears it and installs the handler with
 * SA_RESETHAND, so a second signal is not caught and kills the process;
 * fpeg_cli_signals_restore puts back what was there. */
extern volatile sig_atomic_t fpeg_cli_signal;
typedef struct {
    struct sigaction old_int, old_term;
} fpeg_cli_signals;
void fpeg_cli_signals_catch(fpeg_cli_signals *s);
void fpeg_cli_signals_restore(const fpeg_cli_signals *s);
/* The documented status of a run stopped by sig: 130 (SIGINT), 143. */
int fpeg_cli_signal_status(int sig);

/* Applies "NAME=VALUE" (value may carry units, or name a sub-model choice)
 * to p and marks the parameter in given (may be NULL).  Returns 0 or -1
 * with a message naming the parameter.  A bare VALUE implausible for its
 * quantity (stroke=30, 30 m) gets a warning on stderr, and is still
 * applied. */
int fpeg_cli_set(fpeg_params *p, const char *assignment,
                 unsigned char given[FPEG_PARAM_COUNT], char *err,
                 size_t errlen);
/* Prints a double as JSON (null for NaN/inf). */
void fpeg_cli_json_number(FILE *f, double v);
/* Prints s as a JSON string, quoted and escaped. */
void fpeg_cli_json_string(FILE *f, const char *s);
/* Prints one result as a JSON object (keys: model, status, outputs, and
 * "message" last when message is not NULL). */
void fpeg_cli_json_result(FILE *f, fpeg_model m, const fpeg_result *r,
                          const char *indent, const char *message);
/* A thread count 1..4096; 0 or -1 (not a number). */
int fpeg_cli_parse_threads(const char *s, int *out);
int fpeg_cli_file_exists(const char *path);
/* -1 with a message when path exists but is not a regular file (a
 * directory, say): checked before any work is done. */
int fpeg_cli_check_output(const char *path, char *err, size_t errlen);
/* Appends word to buf, quoted for a POSIX shell when it needs it. */
void fpeg_cli_append_shell_word(char *buf, size_t len, const char *word);
/* -o, else the spec's output:, else the spec's stem + suffix in the current
 * directory.  Returns malloc'ed text (NULL when out of memory). */
char *fpeg_cli_output_path(const char *opt, const char *spec_output,
                           const char *spec_path, const char *suffix);
/* The option getopt_long just refused (its '?' or ':' case): "--name"
 * (without "=value") or "-c", written to buf. */
const char *fpeg_cli_bad_option(char **argv, char *buf, size_t len);
/* Human table: name, value, unit, long name.  Values in the display units
 * (mm, bar, degC, kW from 1 kW, % for efficiency; 6 significant digits), or
 * in SI with all 17 when si is set. */
void fpeg_cli_print_result(FILE *f, fpeg_model m, const fpeg_result *r, int si);
/* Why a case whose status is not ok ended so, with the numbers its result
 * holds and what to try, as one line into buf ("" for ok). */
const char *fpeg_cli_explain(char *buf, size_t len, fpeg_model m,
                             const fpeg_integrator *in, const fpeg_params *p,
                             const fpeg_result *r);

#endif
