/* fpeg: the command-line program.  Subcommands live in cli_*.c. */
#include <stdio.h>
#include <string.h>

#include "cli.h"

static void usage(FILE *f)
{
    fprintf(
        f,
        "Usage: fpeg COMMAND [OPTION]...\n"
        "Design-space exploration of free-piston engine generators.\n"
        "\n"
        "Commands:\n"
        "  run        simulate one case (models linear, ideal, otto, realgas)\n"
        "  sweep      run a sweep spec (sweeps/*.yaml) into an HDF5 map\n"
        "  sweep check  validate a sweep spec and print its plan\n"
        "  optimize   search for the operating point of maximum power\n"
        "\n"
        "Options:\n"
        "  -h, --help     display this help and exit\n"
        "  -V, --version  output version information and exit\n"
        "\n"
        "Run 'fpeg COMMAND --help' for the options of a command.\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return FPEG_EXIT_USAGE;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "-h") || !strcmp(cmd, "--help")) {
        usage(stdout);
        return FPEG_EXIT_OK;
    }
    if (!strcmp(cmd, "-V") || !strcmp(cmd, "--version")) {
        printf("fpeg %s (%s)\n", fpeg_version(), fpeg_git_describe());
        return FPEG_EXIT_OK;
    }
    if (!strcmp(cmd, "run"))
        return fpeg_cli_run(argc - 1, argv + 1);
    if (!strcmp(cmd, "sweep"))
        return fpeg_cli_sweep(argc - 1, argv + 1);
    if (!strcmp(cmd, "optimize"))
        return fpeg_cli_optimize(argc - 1, argv + 1);
    fprintf(stderr, "fpeg: unknown command '%s'\n", cmd);
    fprintf(stderr, "Try 'fpeg --help' for more information.\n");
    return FPEG_EXIT_USAGE;
}
