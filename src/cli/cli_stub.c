/* Placeholders replaced by the sweep and optimizer subcommands. */
#include <stdio.h>

#include "cli.h"

int fpeg_cli_sweep(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "fpeg: sweep: not built yet\n");
    return FPEG_EXIT_FAIL;
}

int fpeg_cli_optimize(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "fpeg: optimize: not built yet\n");
    return FPEG_EXIT_FAIL;
}
