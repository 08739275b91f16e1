/* fpeg: which build, machine and libraries produced a result.  Every output
 * file carries these as root attributes of the same names (provenance). */
#ifndef FPEG_BUILDINFO_H
#define FPEG_BUILDINFO_H

#ifdef __cplusplus
extern "C" {
#endif

/* Columns: field (= attribute name), meaning. */
#define FPEG_BUILDINFO_LIST(X)                                                 \
    X(host, "host name of the machine that ran")                               \
    X(cpu_isa, "instruction-set variant of the lane engine that ran")          \
    X(compiler, "compiler that built libfpeg")                                 \
    X(hdf5_version, "HDF5 library version (run time)")                         \
    X(nlopt_version, "NLopt library version (run time)")                       \
    X(libyaml_version, "libyaml version (run time)")

#define FPEG_BUILDINFO_LEN 128

typedef struct {
#define FPEG_X(field, meaning) char field[FPEG_BUILDINFO_LEN];
    FPEG_BUILDINFO_LIST(FPEG_X)
#undef FPEG_X
} fpeg_buildinfo;

/* Fills every field (never empty: "unknown" when a query fails).
 * cpu_isa is the target_clones variant this CPU dispatches to:
 * "x86-64-v4 (AVX-512)", "x86-64-v3 (AVX2)" or "default (SSE2)". */
void fpeg_buildinfo_get(fpeg_buildinfo *b);

/* The cpu_isa text alone (a static string). */
const char *fpeg_cpu_isa(void);

#ifdef __cplusplus
}
#endif
#endif
