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
/* Human table: name, value, unit. */
void fpeg_cli_print_result(FILE *f, fpeg_model m, const fpeg_result *r);

#endif
