/* fpeg: provenance of a run (see fpeg/buildinfo.h).  The versions are the
 * libraries' own run-time answers (H5get_libversion, nlopt_version,
 * yaml_get_version_string), not the headers fpeg was compiled against. */
#define _POSIX_C_SOURCE 200809L
#include "fpeg/buildinfo.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include <hdf5.h>
#include <nlopt.h>
#include <yaml.h>

const char *fpeg_cpu_isa(void)
{
    /* The same tests, in the same order, as the resolver of the engine's
     * target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default") of
     * src/engine/kernel.h. */
#if defined(__x86_64__) && defined(__GNUC__)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("x86-64-v4"))
        return "x86-64-v4 (AVX-512)";
    if (__builtin_cpu_supports("x86-64-v3"))
        return "x86-64-v3 (AVX2)";
    return "default (SSE2)";
#else
    return "default";
#endif
}

static void set(char *dst, const char *src)
{
    snprintf(dst, FPEG_BUILDINFO_LEN, "%s", src && *src ? src : "unknown");
}

void fpeg_buildinfo_get(fpeg_buildinfo *b)
{
    char buf[FPEG_BUILDINFO_LEN];

    if (gethostname(buf, sizeof buf) != 0)
        buf[0] = '\0';
    buf[sizeof buf - 1] = '\0';
    set(b->host, buf);
    set(b->cpu_isa, fpeg_cpu_isa());
#if defined(__clang__) || !defined(__GNUC__)
    set(b->compiler, __VERSION__);
#else
    set(b->compiler, "GCC " __VERSION__);
#endif
    unsigned maj = 0, min = 0, rel = 0;
    if (H5get_libversion(&maj, &min, &rel) >= 0) {
        snprintf(buf, sizeof buf, "%u.%u.%u", maj, min, rel);
        set(b->hdf5_version, buf);
    } else {
        set(b->hdf5_version, NULL);
    }
    int nmaj = 0, nmin = 0, nbug = 0;
    nlopt_version(&nmaj, &nmin, &nbug);
    snprintf(buf, sizeof buf, "%d.%d.%d", nmaj, nmin, nbug);
    set(b->nlopt_version, buf);
    set(b->libyaml_version, yaml_get_version_string());
}
