/* fpeg sweep: run a sweep spec into an HDF5 map (fpeg_sweep_*), and
 * fpeg sweep check: validate a spec and print its plan. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "clock.h"
#include "fpeg/h5out.h"
#include "fpeg/spec.h"
#include "fpeg/sweep.h"
#ifdef FPEG_HAVE_MPI
#include "mpi/sweep_mpi.h"
#endif

/* Seconds of work a slab should take: the run answers SIGINT within about
 * this long (plus an fsync). */
#define FPEG_SLAB_SECONDS 1.0
/* 'fpeg sweep check' measures the run's throughput on at most this many
 * cases, or this many seconds of them, whichever comes first. */
#define FPEG_CHECK_SAMPLE  2048
#define FPEG_CHECK_SECONDS 1.0
/* Seconds between progress lines when stderr is not a terminal. */
#define FPEG_LOG_INTERVAL 5.0

static void sweep_usage(FILE *f)
{
    fprintf(
        f,
        "Usage: fpeg sweep SPEC [-o OUT.h5] [-T N] [--resume] [--force] "
        "[--quiet]\n"
        "       fpeg sweep check SPEC [-o OUT.h5] [-T N]\n"
        "Run every case of a sweep spec (sweeps/*.yaml: axes, design or "
        "cases)\n"
        "through the lane engine and write them to one HDF5 (netCDF-4) file.\n"
        "\n"
        "  -o, --output OUT.h5  output file (default: the spec's 'output:', "
        "else\n"
        "                       the spec's name with .h5, in the current "
        "directory)\n"
        "  -T, --threads N      OpenMP threads (default: all, or "
        "OMP_NUM_THREADS);\n"
        "                       -j N, its old spelling, still works (with a "
        "warning)\n"
        "      --resume         continue an interrupted run from "
        "OUT.h5.partial\n"
        "  -f, --force          overwrite an existing OUT.h5 (or start over)\n"
        "  -q, --quiet          no progress display\n"
        "  -h, --help           display this help and exit\n"
        "\n"
        "'check' validates the spec, prints the plan (dimensions, case count,\n"
        "cases that fail parameter validation, output, a time estimate from\n"
        "the measured throughput of up to %d cases spread over the case "
        "list,\n"
        "or about a second of them, on the threads the run will use) and "
        "writes\n"
        "nothing.\n"
        "\n"
        "Results are journaled to OUT.h5.partial after every slab of cases "
        "(under\n"
        "mpirun or srun each rank K > 0 journals to OUT.h5.partial.rK); the "
        "HDF5\n"
        "file is written only when all cases are done.  SIGINT or "
        "SIGTERM\n"
        "stops after the slab in flight; --resume then runs the rest.  A "
        "signal\n"
        "during the final write lets it finish (exit 0).  --resume when OUT.h5 "
        "of\n"
        "this spec exists and the journal is gone says it is complete (exit "
        "0).\n"
        "\n"
        "Exit status: 0 when the sweep was written (cases with statuses other\n"
        "than ok are results), 1 on a failure, 2 for invalid input, 130 or "
        "143\n"
        "when interrupted by SIGINT or SIGTERM.\n",
        FPEG_CHECK_SAMPLE);
}

/* "12.3 s", "4:05", "1:02:03". */
static void fmt_duration(double s, char *buf, size_t len)
{
    if (!isfinite(s) || s < 0) {
        snprintf(buf, len, "?");
        return;
    }
    if (s < 0.1) {
        snprintf(buf, len, "%.2g s", s);
        return;
    }
    if (s < 60.0) {
        snprintf(buf, len, "%.1f s", s);
        return;
    }
    long t = (long)(s + 0.5);
    if (t < 3600)
        snprintf(buf, len, "%ld:%02ld", t / 60, t % 60);
    else
        snprintf(buf, len, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
}

/* "2,048", "5,000", "0.42": whole numbers from 100 up with thousands
 * separators, smaller ones to 3 significant digits. */
static void fmt_count(double v, char *buf, size_t len)
{
    char digits[32];
    size_t nd, k, at = 0;
    if (!isfinite(v) || v < 100.0) {
        snprintf(buf, len, "%.3g", v);
        return;
    }
    snprintf(digits, sizeof digits, "%.0f", v);
    nd = strlen(digits);
    for (k = 0; k < nd && at + 2 < len; k++) {
        if (k && (nd - k) % 3 == 0)
            buf[at++] = ',';
        buf[at++] = digits[k];
    }
    buf[at] = '\0';
}

static int sweep_check(const fpeg_spec *s, const char *out, int threads)
{
    size_t n = fpeg_spec_case_count(s);
    fpeg_spec_print_plan(s, stdout);
    printf("cases       %zu\n", n);
    size_t first = 0;
    char msg[512] = "";
    size_t bad = fpeg_sweep_count_invalid(s, &first, msg, sizeof msg);
    if (bad)
        printf("invalid     %zu (fail parameter validation and get status "
               "invalid; first: case %zu: %s)\n",
               bad, first, msg);
    else
        printf("invalid     0\n");
    fpeg_spec_print_integrator(s, stdout);
    printf("output      %s%s\n", out,
           fpeg_cli_file_exists(out)
               ? " (exists: the sweep needs --force or --resume)"
               : "");
    fpeg_sweep_rate rate;
    int rc = fpeg_sweep_measure(s, threads, FPEG_CHECK_SAMPLE,
                                FPEG_CHECK_SECONDS, &rate);
    if (rc != FPEG_OK) {
        fprintf(stderr, "fpeg: sweep: check: cannot time the sample: %s\n",
                fpeg_strerror(rc));
        return fpeg_cli_exit_status(rc);
    }
    char total[32], cases[32], per_s[32];
    fmt_duration(rate.cases ? (double)n / rate.rate : 0.0, total, sizeof total);
    fmt_count((double)rate.cases, cases, sizeof cases);
    fmt_count(rate.rate, per_s, sizeof per_s);
    printf("estimate    %s on %d thread%s (measured %s%s case%s in %.3g s on "
           "%d thread%s: %s cases/s)\n",
           total, rate.threads, rate.threads == 1 ? "" : "s",
           rate.cases == n ? "all " : "", cases, rate.cases == 1 ? "" : "s",
           rate.seconds, rate.threads, rate.threads == 1 ? "" : "s", per_s);
    fflush(stdout);
    if (bad == n) {
        fprintf(stderr, "fpeg: sweep: all %zu cases are invalid; case 0: %s\n",
                n, msg);
        return FPEG_EXIT_USAGE;
    }
    return FPEG_EXIT_OK;
}

typedef struct {
    int tty, quiet;
    double t0, last;
    size_t start_done; /* cases done before this process ran any */
} progress;

static void progress_show(progress *p, size_t done, size_t total, int final)
{
    if (p->quiet)
        return;
    double t = fpeg_clock(), el = t - p->t0;
    if (!final && !p->tty && t - p->last < FPEG_LOG_INTERVAL)
        return;
    p->last = t;
    size_t ran = done - p->start_done;
    double rate = el > 0 ? (double)ran / el : 0.0;
    double left = rate > 0 ? (double)(total - done) / rate : NAN;
    char e[32], l[32];
    fmt_duration(el, e, sizeof e);
    fmt_duration(left, l, sizeof l);
    double pct = 100.0 * (double)done / (double)total;
    if (p->tty) {
        fprintf(stderr,
                "\r%zu/%zu cases (%.1f%%)  %.0f cases/s  elapsed %s  left %s"
                "\033[K",
                done, total, pct, rate, e, l);
        if (final)
            fputs("\r\033[K", stderr);
    } else {
        fprintf(stderr,
                "fpeg: sweep: %zu of %zu cases (%.1f%%), %.0f cases/s, "
                "elapsed %s, left %s\n",
                done, total, pct, rate, e, final ? "0.0 s" : l);
    }
    fflush(stderr);
}

/* "1200 ok, 71 collision" */
static void status_summary(const fpeg_sweep *w, char *buf, size_t len)
{
    size_t count[FPEG_STATUS_COUNT];
    for (int k = 0; k < FPEG_STATUS_COUNT; k++)
        count[k] = fpeg_sweep_status_count(w, (fpeg_status)k);
    buf[0] = '\0';
    for (int k = 0; k < FPEG_STATUS_COUNT; k++) {
        if (!count[k])
            continue;
        size_t at = strlen(buf);
        snprintf(buf + at, len - at, "%s%zu %s", at ? ", " : "", count[k],
                 fpeg_status_str((fpeg_status)k));
    }
}

/* Sizes the next slab from the rate of the last one: about
 * FPEG_SLAB_SECONDS of work, at least a block per lane set, growing at most
 * fourfold a step, and at most 2^16 cases (~40 MB of workspace: memory stays
 * flat however many cases a sweep has). */
static size_t next_slab(size_t last, size_t ran, double dt, int threads)
{
    size_t lo = (size_t)threads * FPEG_LANES * 8, hi = (size_t)1 << 16;
    size_t want = last;
    if (ran > 0 && dt > 0)
        want = (size_t)((double)ran / dt * FPEG_SLAB_SECONDS);
    if (want > 4 * last)
        want = 4 * last;
    if (want < lo)
        want = lo;
    if (want > hi)
        want = hi;
    return want;
}

#ifdef FPEG_HAVE_MPI
static void lead_progress(void *user, size_t done, size_t total)
{
    progress_show(user, done, total, 0);
}

/* Ranks > 0: the slabs rank 0 hands out, until it says stop. */
static int sweep_work(const fpeg_spec *s, int threads)
{
    fpeg_cli_signals sigs;
    fpeg_cli_signals_catch(&sigs);
    int rc = fpeg_mpi_sweep_work(s, threads, &fpeg_cli_signal);
    fpeg_cli_signals_restore(&sigs);
    return fpeg_cli_exit_status(rc);
}
#endif

typedef struct {
    const char *spec_path, *out_opt;
    int threads, resume, force, quiet;
} sweep_opts;

static int sweep_run(const fpeg_spec *s, const char *out, const sweep_opts *o,
                     const char *cmdline)
{
    char err[1024], msg[512] = "";
    size_t n = fpeg_spec_case_count(s);
    int threads = fpeg_sweep_threads(o->threads);
    int ranks = 0; /* 0: not an MPI build */
#ifdef FPEG_HAVE_MPI
    ranks = fpeg_mpi_size();
    if (fpeg_mpi_rank() > 0)
        return sweep_work(s, threads);
#endif

    if (!fpeg_sweep_any_valid(s, msg, sizeof msg)) {
        fprintf(stderr,
                "fpeg: sweep: all %zu cases of '%s' are invalid; case "
                "0: %s\n",
                n, fpeg_spec_path(s), msg);
        return FPEG_EXIT_USAGE;
    }
    fpeg_sweep *w = fpeg_sweep_create(s, out, err, sizeof err);
    if (!w) {
        fprintf(stderr, "fpeg: sweep: %s\n", err);
        return FPEG_EXIT_FAIL;
    }
    const char *jpath = fpeg_sweep_journal_path(w);
    int have_out = fpeg_cli_file_exists(out),
        have_journal = fpeg_cli_file_exists(jpath);
    int resume = 0, rc;
    char now[40], note[4096];
    fpeg_sweep_utc_now(now, sizeof now);

    if (o->resume && have_journal) {
        resume = 1;
    } else if (o->resume && have_out) {
        /* A finished run: the output appears only when complete, and then
         * the journal is gone.  Exit 0 when it is this spec's output, so a
         * "resume until done" loop ends. */
        char sha[80], why[512];
        if (fpeg_h5_read_root_attr(out, "spec_sha256", sha, sizeof sha, why,
                                   sizeof why) == FPEG_OK &&
            strcmp(sha, s->sha256) == 0) {
            fprintf(stderr,
                    "fpeg: sweep: '%s' is complete; nothing to resume\n",
                    out);
            fpeg_sweep_destroy(w);
            return FPEG_EXIT_OK;
        }
        fprintf(stderr,
                "fpeg: sweep: --resume: '%s' exists but is not the output of "
                "this spec, and there is no journal '%s' to resume; use "
                "--force to overwrite it\n",
                out, jpath);
        fpeg_sweep_destroy(w);
        return FPEG_EXIT_USAGE;
    } else if (!o->force && have_out) {
        fprintf(stderr,
                "fpeg: sweep: '%s' exists; use --force to overwrite it or "
                "--resume to continue an interrupted run\n",
                out);
        fpeg_sweep_destroy(w);
        return FPEG_EXIT_USAGE;
    } else if (!o->force && !o->resume && have_journal) {
        fprintf(stderr,
                "fpeg: sweep: '%s' holds an interrupted run; use --resume to "
                "continue it or --force to start over\n",
                jpath);
        fpeg_sweep_destroy(w);
        return FPEG_EXIT_USAGE;
    } else if (o->resume && !o->quiet) {
        fprintf(stderr,
                "fpeg: sweep: no journal '%s'; starting from the "
                "first case\n",
                jpath);
    }

    if (resume) {
        rc = fpeg_sweep_resume(w, err, sizeof err);
        if (rc != 0) {
            if (rc == FPEG_EBADFILE)
                fprintf(stderr, "fpeg: sweep: %s; rerun with --force\n", err);
            else
                fprintf(stderr, "fpeg: sweep: %s\n", err);
            fpeg_sweep_destroy(w);
            return fpeg_cli_exit_status(rc);
        }
        if (!o->quiet) {
            fprintf(stderr, "fpeg: sweep: resuming '%s': %zu of %zu cases done",
                    out, fpeg_sweep_done(w), n);
            if (fpeg_sweep_dropped_bytes(w))
                fprintf(stderr,
                        " (ignored %llu bytes of a torn or damaged "
                        "journal tail)",
                        fpeg_sweep_dropped_bytes(w));
            fputc('\n', stderr);
        }
    } else {
        snprintf(note, sizeof note, "%s %s", now, cmdline);
        rc = fpeg_sweep_begin(w, note, err, sizeof err);
        if (rc != 0) {
            fprintf(stderr, "fpeg: sweep: %s\n", err);
            fpeg_sweep_destroy(w);
            return fpeg_cli_exit_status(rc);
        }
    }

    /* A second signal is not caught, so a second ^C stops at once (the
     * journal is still good up to its last whole record). */
    fpeg_cli_signals sigs;
    fpeg_cli_signals_catch(&sigs);

    progress pr = {isatty(STDERR_FILENO), o->quiet, fpeg_clock(), 0.0,
                   fpeg_sweep_done(w)};
    pr.last = pr.t0;
    size_t slab = (size_t)threads * FPEG_LANES * 8;
    int status = FPEG_EXIT_OK;
    size_t *per_rank = NULL;
#ifdef FPEG_HAVE_MPI
    if (ranks > 1) {
        int stopped = 0;
        per_rank = calloc((size_t)ranks, sizeof *per_rank);
        if (fpeg_mpi_sweep_lead(w, threads, &fpeg_cli_signal, lead_progress,
                                &pr, &stopped, per_rank, err,
                                sizeof err) != 0) {
            fprintf(stderr, "%sfpeg: sweep: %s\n",
                    pr.tty && !pr.quiet ? "\n" : "", err);
            status = FPEG_EXIT_FAIL;
        } else if (stopped) {
            fpeg_cli_signal = stopped;
        }
    }
#endif
    while (ranks <= 1 && fpeg_sweep_done(w) < n) {
        if (fpeg_cli_signal)
            break;
        size_t ran;
        double t = fpeg_clock();
        if (fpeg_sweep_step(w, slab, threads, &ran, err, sizeof err) != 0) {
            fprintf(stderr, "%sfpeg: sweep: %s\n",
                    pr.tty && !pr.quiet ? "\n" : "", err);
            status = FPEG_EXIT_FAIL;
            break;
        }
        slab = next_slab(slab, ran, fpeg_clock() - t, threads);
        progress_show(&pr, fpeg_sweep_done(w), n, 0);
    }
    int sig = fpeg_cli_signal;
    if (status == FPEG_EXIT_OK && fpeg_sweep_done(w) < n) {
        /* Stopped by a signal: the journal holds every finished slab. */
        if (pr.tty && !pr.quiet)
            fputs("\r\033[K", stderr);
        char again[8192] = "fpeg sweep";
        if (ranks > 1)
            snprintf(again, sizeof again, "mpirun -np %d fpeg sweep", ranks);
        fpeg_cli_append_shell_word(again, sizeof again, o->spec_path);
        fpeg_cli_append_shell_word(again, sizeof again, "-o");
        fpeg_cli_append_shell_word(again, sizeof again, out);
        fpeg_cli_append_shell_word(again, sizeof again, "--resume");
        fprintf(stderr,
                "fpeg: sweep: interrupted after %zu of %zu cases; resume "
                "with: %s\n",
                fpeg_sweep_done(w), n, again);
        status = fpeg_cli_signal_status(sig);
    }
    if (status == FPEG_EXIT_OK) {
        progress_show(&pr, n, n, 1);
        char history[8192];
        if (resume)
            snprintf(history, sizeof history,
                     "%s\n%s %s (resumed after %zu of %zu cases)",
                     fpeg_sweep_note(w), now, cmdline, fpeg_sweep_resumed(w),
                     n);
        else
            snprintf(history, sizeof history, "%s", fpeg_sweep_note(w));
        char title[1024];
        snprintf(title, sizeof title, "fpeg sweep of %s", fpeg_spec_path(s));
        fpeg_h5_meta meta;
        memset(&meta, 0, sizeof meta);
        meta.title = fpeg_spec_title(s) ? fpeg_spec_title(s) : title;
        meta.history = history;
        meta.threads = threads;
        meta.ranks = ranks;
#ifdef FPEG_HAVE_MPI
        fpeg_mpi_chunks_begin(); /* the workers deflate the chunks */
#endif
        rc = fpeg_sweep_finish(w, &meta, err, sizeof err);
#ifdef FPEG_HAVE_MPI
        fpeg_mpi_chunks_end();
#endif
        if (rc != 0) {
            fprintf(stderr, "fpeg: sweep: %s\n", err);
            status = FPEG_EXIT_FAIL;
        } else {
            /* A signal during the final write does not stop it: every case
             * is done, so the file is completed and the exit status is 0. */
            if (fpeg_cli_signal && !o->quiet)
                fprintf(stderr,
                        "fpeg: sweep: %s arrived while writing '%s'; "
                        "the file is complete\n",
                        fpeg_cli_signal == SIGTERM ? "SIGTERM" : "SIGINT",
                        out);
            char counts[512], el[32];
            status_summary(w, counts, sizeof counts);
            fmt_duration(fpeg_clock() - pr.t0, el, sizeof el);
            printf("wrote %s (%zu cases: %s) in %s\n", out, n, counts, el);
        }
    }
    if (per_rank && !o->quiet) {
        /* "fpeg: sweep: 3 ranks x 2 threads; cases run by rank: 700, ..." */
        char line[4096];
        int at = snprintf(line, sizeof line,
                          "fpeg: sweep: %d ranks x %d thread%s; cases run by "
                          "rank:",
                          ranks, threads, threads == 1 ? "" : "s");
        for (int k = 0; k < ranks && at > 0 && (size_t)at < sizeof line; k++)
            at += snprintf(line + at, sizeof line - (size_t)at, "%s %zu",
                           k ? "," : "", per_rank[k]);
        fprintf(stderr, "%s\n", line);
    }
    free(per_rank);
    fpeg_cli_signals_restore(&sigs);
    fpeg_sweep_destroy(w);
    return status;
}

static int sweep_main(int argc, char **argv)
{
    static const struct option opts[] = {
        {"output", required_argument, NULL, 'o'},
        {"threads", required_argument, NULL, 'T'},
        {"resume", no_argument, NULL, 1},
        {"force", no_argument, NULL, 'f'},
        {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    sweep_opts o = {NULL, NULL, 0, 0, 0, 0};
    char err[2048];
    char optbuf[64]; /* the refused option, for messages */
    optind = 1;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, ":o:T:j:fqh", opts, NULL)) != -1) {
        switch (c) {
        case 'o':
            if (!optarg[0]) {
                fprintf(stderr, "fpeg: sweep: --output: empty file name\n");
                return FPEG_EXIT_USAGE;
            }
            o.out_opt = optarg;
            break;
        case 'j':
            /* -j meant --threads here before -j meant --json in run and
             * optimize (issue 13, 2.11); old scripts keep working. */
            fprintf(stderr, "fpeg: sweep: warning: -j N is the old spelling "
                            "of --threads N; use -T N (-j is --json in "
                            "'fpeg run' and 'fpeg optimize')\n");
            /* fall through */
        case 'T':
            if (fpeg_cli_parse_threads(optarg, &o.threads)) {
                fprintf(stderr,
                        "fpeg: sweep: --threads: '%s' is not a whole number "
                        "from 1 to 4096\n",
                        optarg);
                return FPEG_EXIT_USAGE;
            }
            break;
        case 1:
            o.resume = 1;
            break;
        case 'f':
            o.force = 1;
            break;
        case 'q':
            o.quiet = 1;
            break;
        case 'h':
            sweep_usage(stdout);
            return FPEG_EXIT_OK;
        case ':':
            fprintf(stderr, "fpeg: sweep: option '%s' requires an argument\n",
                    fpeg_cli_bad_option(argv, optbuf, sizeof optbuf));
            fprintf(stderr, "Try 'fpeg sweep --help' for more information.\n");
            return FPEG_EXIT_USAGE;
        default:
            fprintf(stderr, "fpeg: sweep: unrecognized option '%s'\n",
                    fpeg_cli_bad_option(argv, optbuf, sizeof optbuf));
            fprintf(stderr, "Try 'fpeg sweep --help' for more information.\n");
            return FPEG_EXIT_USAGE;
        }
    }
    int check = 0;
    if (optind < argc && !strcmp(argv[optind], "check")) {
        check = 1;
        optind++;
    }
    if (optind >= argc) {
        fprintf(stderr, "fpeg: sweep: %smissing SPEC (a sweeps/*.yaml file)\n",
                check ? "check: " : "");
        fprintf(stderr, "Try 'fpeg sweep --help' for more information.\n");
        return FPEG_EXIT_USAGE;
    }
    if (optind + 1 < argc) {
        fprintf(stderr, "fpeg: sweep: unexpected argument '%s'\n",
                argv[optind + 1]);
        return FPEG_EXIT_USAGE;
    }
    if (o.resume && o.force) {
        fprintf(stderr,
                "fpeg: sweep: --resume and --force exclude each other\n");
        return FPEG_EXIT_USAGE;
    }
    o.spec_path = argv[optind];

    fpeg_spec *s =
        fpeg_spec_load(o.spec_path, FPEG_SPEC_EXPECT_SWEEP, err, sizeof err);
    if (!s) {
        fprintf(stderr, "%s\n", err);
        return FPEG_EXIT_USAGE;
    }
    fputs(fpeg_spec_warnings(s), stderr);
    char *out = fpeg_cli_output_path(o.out_opt, fpeg_spec_output(s),
                                     o.spec_path, ".h5");
    if (!out) {
        fprintf(stderr, "fpeg: sweep: out of memory\n");
        fpeg_spec_destroy(s);
        return FPEG_EXIT_FAIL;
    }
    char oerr[4200];
    if (fpeg_cli_check_output(out, oerr, sizeof oerr)) {
        fprintf(stderr, "fpeg: sweep: %s\n", oerr);
        free(out);
        fpeg_spec_destroy(s);
        return FPEG_EXIT_USAGE;
    }
    int rc;
    if (check) {
        rc = sweep_check(s, out, fpeg_sweep_threads(o.threads));
    } else {
        char cmdline[4096] = "fpeg";
        for (int i = 0; i < argc; i++)
            fpeg_cli_append_shell_word(cmdline, sizeof cmdline, argv[i]);
        rc = sweep_run(s, out, &o, cmdline);
    }
    free(out);
    fpeg_spec_destroy(s);
    return rc;
}

int fpeg_cli_sweep(int argc, char **argv)
{
    return fpeg_cli_with_mpi("sweep", sweep_main, argc, argv);
}
