/* Private to the fpeg program: one function per subcommand. */
#ifndef FPEG_CLI_H
#define FPEG_CLI_H

#include <stdio.h>

#include "fpeg/engine.h"

int fpeg_cli_run(int argc, char **argv);
int fpeg_cli_sweep(int argc, char **argv);
int fpeg_cli_optimize(int argc, char **argv);

/* Exit statuses. */
enum { FPEG_EXIT_OK = 0, FPEG_EXIT_FAIL = 1, FPEG_EXIT_USAGE = 2 };

/* Applies "NAME=VALUE" (value may carry units) to p.  Returns 0 or -1 with a
 * message naming the parameter. */
int fpeg_cli_set(fpeg_params *p, const char *assignment, char *err,
                 size_t errlen);
/* Prints a double as JSON (null for NaN/inf). */
void fpeg_cli_json_number(FILE *f, double v);
/* Prints one result as a JSON object (keys: model, status, outputs). */
void fpeg_cli_json_result(FILE *f, fpeg_model m, const fpeg_result *r,
                          const char *indent);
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
/* Human table: name, value, unit. */
void fpeg_cli_print_result(FILE *f, fpeg_model m, const fpeg_result *r);

#endif
