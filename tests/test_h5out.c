/* Tests of the HDF5 sweep writer: writes a 2x3x4 grid and a cases file (kept
 * as fixtures for tests/test_h5out_xarray.py), reads them back through the
 * HDF5 C API and checks shapes, exact values, attributes, dimension scales,
 * chunking and compression, atomic replacement and the error paths.
 *
 * Fixtures go to argv[1] when given, else to the parent of $FPEG_TEST_TMP
 * (the tests build dir), else /tmp.  Their values follow fixture_value(),
 * which the Python test replicates. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <hdf5.h>
#include <hdf5_hl.h>

#include "fpeg/engine.h"
#include "fpeg/h5out.h"
#include "fpeg/params.h"
#include "testutil.h"

/* High-entropy values with NaN holes; the Python test uses the same formula. */
static double fixture_value(size_t i, int k)
{
    if ((i * 7 + (size_t)k) % 5 == 0)
        return NAN;
    return ((double)(i + 1) * 2.385 + (double)(k + 1) * 0.173) *
           (1.0 + 0.01 * k);
}

static fpeg_status fixture_status(size_t i)
{
    return (fpeg_status)(i % FPEG_STATUS_COUNT);
}

static fpeg_result *make_results(size_t n)
{
    fpeg_result *r = calloc(n ? n : 1, sizeof *r);
    size_t i;
    int k;
    if (!r) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    for (i = 0; i < n; i++) {
        for (k = 0; k < FPEG_OUT_COUNT; k++)
            r[i].v[k] = fixture_value(i, k);
        r[i].status = fixture_status(i);
    }
    return r;
}

static void fixture_integrator(fpeg_integrator *in)
{
    memset(in, 0, sizeof *in);
    in->steps_per_cycle = 384;
    in->rtol = 2.5e-9;
    in->max_cycles = 4000;
    in->t_max = 0.0;
    in->accelerate = 1;
    in->time_transform = 1;
}

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static int tmp_left(const char *path)
{
    return fpeg_test_tmp_files(path);
}

static void join(char *out, size_t len, const char *dir, const char *name)
{
    if (snprintf(out, len, "%s/%s", dir, name) >= (int)len) {
        fprintf(stderr, "path too long: %s/%s\n", dir, name);
        exit(1);
    }
}

/* ---- readers -------------------------------------------------------- */

/* A fixed-length, null-terminated string attribute on a scalar dataspace. */
static char *read_str_attr(hid_t obj, const char *name)
{
    hid_t a, t, s;
    char *buf = NULL;
    size_t n;
    if (H5Aexists(obj, name) <= 0) {
        CHECK(0, "attribute '%s' missing", name);
        return NULL;
    }
    a = H5Aopen(obj, name, H5P_DEFAULT);
    t = H5Aget_type(a);
    s = H5Aget_space(a);
    CHECK(H5Tget_class(t) == H5T_STRING, "'%s' is a string", name);
    CHECK(!H5Tis_variable_str(t), "'%s' is fixed length", name);
    CHECK(H5Tget_strpad(t) == H5T_STR_NULLTERM, "'%s' null-terminated", name);
    CHECK(H5Sget_simple_extent_type(s) == H5S_SCALAR, "'%s' scalar", name);
    n = H5Tget_size(t);
    buf = calloc(n + 1, 1);
    if (buf && H5Aread(a, t, buf) < 0) {
        free(buf);
        buf = NULL;
    }
    H5Sclose(s);
    H5Tclose(t);
    H5Aclose(a);
    return buf;
}

static void check_str_attr(hid_t obj, const char *name, const char *want)
{
    char *got = read_str_attr(obj, name);
    CHECK(got && strcmp(got, want) == 0, "%s = '%s', expected '%s'", name,
          got ? got : "(none)", want);
    free(got);
}

static double read_double_attr(hid_t obj, const char *name)
{
    double v = NAN;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0 || H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0)
        CHECK(0, "cannot read attribute '%s'", name);
    if (a >= 0)
        H5Aclose(a);
    return v;
}

static long read_int_attr(hid_t obj, const char *name)
{
    int v = -999;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT), t;
    if (a < 0) {
        CHECK(0, "cannot open attribute '%s'", name);
        return v;
    }
    t = H5Aget_type(a);
    CHECK(H5Tget_class(t) == H5T_INTEGER && H5Tget_size(t) == 4,
          "'%s' is a 32-bit integer", name);
    H5Tclose(t);
    CHECK(H5Aread(a, H5T_NATIVE_INT, &v) >= 0, "read '%s'", name);
    H5Aclose(a);
    return v;
}

static herr_t scale_name_cb(hid_t did, unsigned dim, hid_t dsid, void *data)
{
    (void)did;
    (void)dim;
    H5Iget_name(dsid, data, 64);
    return 1; /* the first attached scale is enough */
}

/* Checks dataset `name`: rank, shape, the scale attached to each dimension. */
static hid_t check_var(hid_t f, const char *name, hid_t want_class,
                       size_t want_size, int rank, const hsize_t *shape,
                       const char *const *axes, const hid_t *scales)
{
    hid_t ds, t, s, dcpl;
    hsize_t dims[8];
    unsigned order = 0;
    int k, j, r;
    if (H5Lexists(f, name, H5P_DEFAULT) <= 0) {
        CHECK(0, "dataset '%s' missing", name);
        return -1;
    }
    ds = H5Dopen2(f, name, H5P_DEFAULT);
    t = H5Dget_type(ds);
    CHECK(H5Tget_class(t) == want_class && H5Tget_size(t) == want_size,
          "'%s' has the right type (class %d size %zu)", name,
          (int)H5Tget_class(t), H5Tget_size(t));
    if (want_class == H5T_INTEGER)
        CHECK(H5Tget_sign(t) == H5T_SGN_2, "'%s' is signed", name);
    H5Tclose(t);
    s = H5Dget_space(ds);
    r = H5Sget_simple_extent_dims(s, dims, NULL);
    H5Sclose(s);
    CHECK(r == rank, "'%s' rank %d, expected %d", name, r, rank);
    for (k = 0; k < rank && k < r; k++)
        CHECK(dims[k] == shape[k], "'%s' dim %d = %llu, expected %llu", name, k,
              (unsigned long long)dims[k], (unsigned long long)shape[k]);
    dcpl = H5Dget_create_plist(ds);
    H5Pget_attr_creation_order(dcpl, &order);
    CHECK(order == (H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
          "'%s' tracks attribute creation order", name);
    H5Pclose(dcpl);
    for (k = 0; k < rank && k < r; k++) {
        char got[64] = "";
        CHECK(H5DSget_num_scales(ds, (unsigned)k) == 1,
              "'%s' dim %d has one scale", name, k);
        CHECK(H5DSis_attached(ds, scales[k], (unsigned)k) > 0,
              "'%s' dim %d has %s attached", name, k, axes[k]);
        for (j = 0; j < rank; j++)
            if (j != k)
                CHECK(H5DSis_attached(ds, scales[j], (unsigned)k) == 0,
                      "'%s' dim %d does not have %s", name, k, axes[j]);
        H5DSiterate_scales(ds, (unsigned)k, NULL, scale_name_cb, got);
        CHECK(got[0] == '/' && strcmp(got + 1, axes[k]) == 0,
              "'%s' dim %d scale is '%s', expected '/%s'", name, k, got,
              axes[k]);
    }
    return ds;
}

static void check_filters(hid_t ds, const char *name, int rank,
                          const hsize_t *want_chunk)
{
    hid_t dcpl = H5Dget_create_plist(ds);
    hsize_t chunk[8];
    unsigned flags, cd[4];
    size_t ncd = 4;
    int k, n;
    CHECK(H5Pget_layout(dcpl) == H5D_CHUNKED, "'%s' chunked", name);
    n = H5Pget_chunk(dcpl, 8, chunk);
    CHECK(n == rank, "'%s' chunk rank %d", name, n);
    for (k = 0; k < rank && k < n; k++)
        CHECK(chunk[k] == want_chunk[k], "'%s' chunk[%d] = %llu, expected %llu",
              name, k, (unsigned long long)chunk[k],
              (unsigned long long)want_chunk[k]);
    CHECK(H5Pget_nfilters(dcpl) == 2, "'%s' has 2 filters", name);
    CHECK(H5Pget_filter2(dcpl, 0, &flags, &ncd, cd, 0, NULL, NULL) ==
              H5Z_FILTER_SHUFFLE,
          "'%s' filter 0 is shuffle", name);
    ncd = 4;
    CHECK(H5Pget_filter2(dcpl, 1, &flags, &ncd, cd, 0, NULL, NULL) ==
                  H5Z_FILTER_DEFLATE &&
              ncd >= 1 && cd[0] == 4,
          "'%s' filter 1 is deflate level 4", name);
    H5Pclose(dcpl);
}

static void check_doubles(hid_t ds, const char *name, size_t n,
                          const double *want)
{
    double *got = malloc(n * sizeof *got);
    size_t i, bad = 0;
    CHECK(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, got) >=
              0,
          "read '%s'", name);
    for (i = 0; i < n; i++) {
        int same = isnan(want[i]) ? isnan(got[i]) : got[i] == want[i];
        if (!same && bad++ < 3)
            CHECK(0, "'%s'[%zu] = %.17g, expected %.17g", name, i, got[i],
                  want[i]);
    }
    CHECK(bad == 0, "'%s': %zu of %zu values differ", name, bad, n);
    free(got);
}

static void check_output(hid_t ds, const char *name, int k, size_t n)
{
    double *want = malloc(n * sizeof *want);
    size_t i;
    for (i = 0; i < n; i++)
        want[i] = fixture_value(i, k);
    check_doubles(ds, name, n, want);
    free(want);
}

static void check_status(hid_t ds, size_t n)
{
    signed char *got = malloc(n);
    signed char fv[FPEG_STATUS_COUNT + 1];
    size_t i, bad = 0;
    hid_t a, s;
    char *meanings;
    CHECK(H5Dread(ds, H5T_NATIVE_SCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, got) >=
              0,
          "read status");
    for (i = 0; i < n; i++)
        if (got[i] != (signed char)fixture_status(i))
            bad++;
    CHECK(bad == 0, "status: %zu of %zu values differ", bad, n);
    free(got);
    a = H5Aopen(ds, "flag_values", H5P_DEFAULT);
    CHECK(a >= 0, "status has flag_values");
    if (a >= 0) {
        hid_t t = H5Aget_type(a);
        s = H5Aget_space(a);
        CHECK(H5Tget_class(t) == H5T_INTEGER && H5Tget_size(t) == 1,
              "flag_values int8");
        CHECK(H5Sget_simple_extent_npoints(s) == FPEG_STATUS_COUNT,
              "flag_values has %d entries", FPEG_STATUS_COUNT);
        H5Aread(a, H5T_NATIVE_SCHAR, fv);
        for (i = 0; i < FPEG_STATUS_COUNT; i++)
            CHECK(fv[i] == (signed char)i, "flag_values[%zu] = %d", i, fv[i]);
        H5Tclose(t);
        H5Sclose(s);
        H5Aclose(a);
    }
    meanings = read_str_attr(ds, "flag_meanings");
    CHECK(meanings && strcmp(meanings, "ok not_converged collision stalled "
                                       "nonfinite invalid out_of_range") == 0,
          "flag_meanings = '%s'", meanings ? meanings : "(none)");
    /* Each meaning is the status's own name, in order. */
    if (meanings) {
        char *save = NULL, *w = strtok_r(meanings, " ", &save);
        int k = 0;
        for (; w; w = strtok_r(NULL, " ", &save), k++)
            CHECK(k < FPEG_STATUS_COUNT &&
                      strcmp(w, fpeg_status_str((fpeg_status)k)) == 0,
                  "flag_meanings word %d is '%s'", k, w);
        CHECK(k == FPEG_STATUS_COUNT, "%d flag meanings", k);
    }
    free(meanings);
    check_str_attr(ds, "long_name", "case status");
}

/* Root attributes and file properties common to both fixtures. */
static void check_root(hid_t f, const char *kind, const char *model,
                       const char *spec)
{
    char source[256];
    /* The root group's creation properties (what the fcpl set). */
    hid_t root = H5Gopen2(f, "/", H5P_DEFAULT);
    hid_t fcpl = H5Gget_create_plist(root);
    unsigned order = 0;
    H5Pget_link_creation_order(fcpl, &order);
    CHECK(order == (H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
          "file tracks link creation order");
    order = 0;
    H5Pget_attr_creation_order(fcpl, &order);
    CHECK(order == (H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
          "file tracks attribute creation order");
    H5Pclose(fcpl);
    H5Gclose(root);
    snprintf(source, sizeof source, "fpeg %s (%s)", fpeg_version(),
             fpeg_git_describe());
    check_str_attr(f, "Conventions", "CF-1.8");
    check_str_attr(f, "source", source);
    check_str_attr(f, "kind", kind);
    check_str_attr(f, "model", model);
    check_str_attr(f, "spec", spec);
    check_str_attr(
        f, "spec_sha256",
        "9f2c1e5d0b7a4c3e8f6d2a1b0c9e8d7f6a5b4c3d2e1f0a9b8c7d6e5f4a3b2c1d");
    check_str_attr(f, "history", "fpeg sweep test fixture");
    check_str_attr(f, "start_time", "2024-05-17T09:41:27Z");
    check_str_attr(f, "end_time", "2024-05-17T09:42:03Z");
    check_str_attr(f, "fpeg_version", fpeg_version());
    CHECK(read_int_attr(f, "integrator_steps_per_cycle") == 384,
          "integrator_steps_per_cycle");
    CHECK(read_int_attr(f, "integrator_max_cycles") == 4000,
          "integrator_max_cycles");
    CHECK(read_int_attr(f, "integrator_time_transform") == 1,
          "integrator_time_transform");
    /* gamma_model is a parameter (realgas), no integrator setting */
    CHECK(!H5Aexists(f, "integrator_gamma_constant"),
          "integrator_gamma_constant");
    CHECK(read_double_attr(f, "integrator_rtol") == 2.5e-9, "integrator_rtol");
    CHECK(read_double_attr(f, "integrator_t_max") == 0.0, "integrator_t_max");
    CHECK(read_int_attr(f, "threads") == 3, "threads");
}

/* ---- the fixtures --------------------------------------------------- */

static const double grid_p[] = {1.01325e5, 1.7e5};
static const double grid_load[] = {285.5, 395.0, 512.25};
static const double grid_bore[] = {0.0412, 0.0525, 0.0607, 0.0731};
static const char grid_spec[] =
    "model: realgas\nsweep:\n  p_intake: [1.01325bar, 1.7bar]\n"
    "  load: [285.5, 395, 512.25]\n  bore: [41.2mm, 52.5mm, 60.7mm, 73.1mm]\n";

static void fixture_meta(fpeg_h5_meta *m, const fpeg_integrator *in,
                         const char *spec, const char *spec_path)
{
    memset(m, 0, sizeof *m);
    m->title = "h5out fixture";
    m->history = "fpeg sweep test fixture";
    m->spec_text = spec;
    m->spec_sha256 =
        "9f2c1e5d0b7a4c3e8f6d2a1b0c9e8d7f6a5b4c3d2e1f0a9b8c7d6e5f4a3b2c1d";
    m->spec_path = spec_path;
    m->integ = in;
    m->threads = 3;
    m->start_time = "2024-05-17T09:41:27Z";
    m->end_time = "2024-05-17T09:42:03Z";
}

static void grid_layout(fpeg_h5_layout *lay, fpeg_h5_coord *axes)
{
    axes[0] = (fpeg_h5_coord){"p_intake", FPEG_DIM_PRESSURE, "intake pressure",
                              2, grid_p};
    axes[1] = (fpeg_h5_coord){"load", FPEG_DIM_DAMPING,
                              "generator load force coefficient", 3, grid_load};
    axes[2] =
        (fpeg_h5_coord){"bore", FPEG_DIM_LENGTH, "cylinder bore", 4, grid_bore};
    memset(lay, 0, sizeof *lay);
    lay->kind = FPEG_H5_GRID;
    lay->ndims = 3;
    lay->dims = axes;
    lay->model = FPEG_MODEL_REALGAS;
}

static void test_grid(const char *path)
{
    fpeg_h5_coord axes[3];
    fpeg_h5_layout lay;
    fpeg_h5_meta meta;
    fpeg_integrator in;
    fpeg_result *res = make_results(24);
    char err[512] = "x";
    const char *axis_names[3] = {"p_intake", "load", "bore"};
    const hsize_t shape[3] = {2, 3, 4};
    hid_t f, scales[3], ds;
    H5E_auto2_t fn0 = NULL, fn1 = NULL;
    void *d0 = NULL, *d1 = NULL;
    int k, rc;

    grid_layout(&lay, axes);
    fixture_integrator(&in);
    fixture_meta(&meta, &in, grid_spec, "sweeps/fixture_grid.yaml");
    H5Eget_auto2(H5E_DEFAULT, &fn0, &d0);
    rc = fpeg_h5_write_sweep(path, &lay, res, &meta, err, sizeof err);
    H5Eget_auto2(H5E_DEFAULT, &fn1, &d1);
    CHECK(rc == 0, "grid write: %s", err);
    CHECK(err[0] == '\0', "no message on success: '%s'", err);
    CHECK(fn0 == fn1 && d0 == d1, "HDF5 error printing restored");
    CHECK(!tmp_left(path), "%s.tmp* removed", path);
    free(res);
    if (rc != 0)
        return;

    f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    CHECK(f >= 0, "reopen %s", path);
    if (f < 0)
        return;
    check_root(f, "grid", "realgas", grid_spec);
    check_str_attr(f, "title", "h5out fixture");
    check_str_attr(f, "spec_path", "sweeps/fixture_grid.yaml");

    for (k = 0; k < 3; k++) {
        scales[k] = H5Dopen2(f, axis_names[k], H5P_DEFAULT);
        CHECK(H5DSis_scale(scales[k]) > 0, "'%s' is a dimension scale",
              axis_names[k]);
        {
            char nm[64] = "";
            H5DSget_scale_name(scales[k], nm, sizeof nm);
            CHECK(strcmp(nm, axis_names[k]) == 0, "scale name '%s'", nm);
        }
        check_str_attr(scales[k], "long_name", axes[k].long_name);
        check_str_attr(scales[k], "units", fpeg_dim_si_unit(axes[k].dim));
        check_doubles(scales[k], axis_names[k], axes[k].n, axes[k].values);
    }
    check_str_attr(scales[0], "units", "Pa");
    check_str_attr(scales[1], "units", "N s/m");
    check_str_attr(scales[2], "units", "m");

    for (k = 0; k < FPEG_OUT_COUNT; k++) {
        const fpeg_output_info *info = fpeg_output_info_get((fpeg_output_id)k);
        ds = check_var(f, info->name, H5T_FLOAT, 8, 3, shape, axis_names,
                       scales);
        if (ds < 0)
            continue;
        check_str_attr(ds, "units", fpeg_dim_si_unit(info->dim));
        check_str_attr(ds, "long_name", info->long_name);
        check_output(ds, info->name, k, 24);
        check_filters(ds, info->name, 3, shape);
        H5Dclose(ds);
    }
    ds = check_var(f, "cr_eff", H5T_FLOAT, 8, 3, shape, axis_names, scales);
    check_str_attr(ds, "units", "1");
    H5Dclose(ds);
    ds = check_var(f, "T_max", H5T_FLOAT, 8, 3, shape, axis_names, scales);
    check_str_attr(ds, "units", "K");
    H5Dclose(ds);
    ds = check_var(f, "status", H5T_INTEGER, 1, 3, shape, axis_names, scales);
    if (ds >= 0) {
        check_status(ds, 24);
        check_filters(ds, "status", 3, shape);
        CHECK(H5Aexists(ds, "units") == 0, "status (a flag) has no units");
        H5Dclose(ds);
    }
    for (k = 0; k < 3; k++)
        H5Dclose(scales[k]);
    CHECK(H5Fclose(f) >= 0, "close %s", path);
}

static const double cases_stroke[] = {0.0312, 0.035, 0.0387, 0.0419, 0.0453};
static const double cases_cr[] = {9.5, 11.25, 12.75, 14.125, 17.5};

static void cases_layout(fpeg_h5_layout *lay, fpeg_h5_coord *vars, size_t n,
                         const double *stroke, const double *cr)
{
    vars[0] =
        (fpeg_h5_coord){"stroke", FPEG_DIM_LENGTH,
                        "distance from mid-stroke to each head", n, stroke};
    vars[1] =
        (fpeg_h5_coord){"compression_ratio", FPEG_DIM_NONE,
                        "nominal compression ratio stroke/clearance", n, cr};
    memset(lay, 0, sizeof *lay);
    lay->kind = FPEG_H5_CASES;
    lay->ncases = n;
    lay->nvars = 2;
    lay->vars = vars;
    lay->model = FPEG_MODEL_OTTO;
}

/* A spec of more than 64 KiB: needs HDF5's dense attribute storage. */
static char *big_spec(void)
{
    const char *head = "model: otto\ncases:\n";
    const char *line = "  - {stroke: 31.2mm, compression_ratio: 9.5}  # case\n";
    size_t nh = strlen(head), n = strlen(line), reps = 1600, i;
    char *s = malloc(nh + n * reps + 1);
    if (!s) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    memcpy(s, head, nh);
    for (i = 0; i < reps; i++)
        memcpy(s + nh + i * n, line, n);
    s[nh + n * reps] = '\0';
    return s;
}

static void test_cases(const char *path)
{
    fpeg_h5_coord vars[2];
    fpeg_h5_layout lay;
    fpeg_h5_meta meta;
    fpeg_integrator in;
    fpeg_result *res = make_results(5);
    char err[512] = "", *spec = big_spec();
    const char *axis_names[1] = {"case"};
    const hsize_t shape[1] = {5};
    hid_t f, scale, ds;
    int64_t idx[5];
    int k, rc;

    CHECK(strlen(spec) > 65536, "spec is %zu bytes", strlen(spec));
    cases_layout(&lay, vars, 5, cases_stroke, cases_cr);
    fixture_integrator(&in);
    fixture_meta(&meta, &in, spec, "sweeps/fixture_cases.yaml");
    meta.title = NULL; /* defaults */
    rc = fpeg_h5_write_sweep(path, &lay, res, &meta, err, sizeof err);
    CHECK(rc == 0, "cases write: %s", err);
    free(res);
    if (rc != 0) {
        free(spec);
        return;
    }
    f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    CHECK(f >= 0, "reopen %s", path);
    if (f < 0) {
        free(spec);
        return;
    }
    check_root(f, "cases", "otto", spec);
    check_str_attr(f, "title", "fpeg sweep");
    free(spec);

    scale = H5Dopen2(f, "case", H5P_DEFAULT);
    CHECK(H5DSis_scale(scale) > 0, "'case' is a dimension scale");
    check_str_attr(scale, "units", "1");
    check_str_attr(scale, "long_name", "case index");
    {
        hid_t t = H5Dget_type(scale);
        CHECK(H5Tget_class(t) == H5T_INTEGER && H5Tget_size(t) == 8,
              "'case' is int64");
        H5Tclose(t);
    }
    H5Dread(scale, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, idx);
    for (k = 0; k < 5; k++)
        CHECK(idx[k] == k, "case[%d] = %lld", k, (long long)idx[k]);

    for (k = 0; k < 2; k++) {
        ds = check_var(f, vars[k].name, H5T_FLOAT, 8, 1, shape, axis_names,
                       &scale);
        if (ds < 0)
            continue;
        check_str_attr(ds, "units", k == 0 ? "m" : "1");
        check_str_attr(ds, "long_name", vars[k].long_name);
        check_doubles(ds, vars[k].name, 5, vars[k].values);
        H5Dclose(ds);
    }
    for (k = 0; k < FPEG_OUT_COUNT; k++) {
        const fpeg_output_info *info = fpeg_output_info_get((fpeg_output_id)k);
        if (!fpeg_output_defined(FPEG_MODEL_OTTO, (fpeg_output_id)k)) {
            CHECK(H5Lexists(f, info->name, H5P_DEFAULT) == 0,
                  "'%s' not written for otto", info->name);
            continue;
        }
        ds = check_var(f, info->name, H5T_FLOAT, 8, 1, shape, axis_names,
                       &scale);
        if (ds < 0)
            continue;
        check_str_attr(ds, "units", fpeg_dim_si_unit(info->dim));
        check_output(ds, info->name, k, 5);
        H5Dclose(ds);
    }
    CHECK(H5Lexists(f, "T_max", H5P_DEFAULT) == 0, "no T_max for otto");
    CHECK(H5Lexists(f, "gamma_eff", H5P_DEFAULT) == 0, "no gamma_eff for otto");
    ds = check_var(f, "status", H5T_INTEGER, 1, 1, shape, axis_names, &scale);
    if (ds >= 0) {
        check_status(ds, 5);
        H5Dclose(ds);
    }
    H5Dclose(scale);
    H5Fclose(f);
}

/* Many slabs: 143,465 cases; chunks and slab boundaries must line up and
 * every value land in its place. */
static void test_large_grid(const char *dir)
{
    enum { NA = 5, NB = 7, NC = 4099 };
    static double a[NA], b[NB], c[NC];
    const size_t n = (size_t)NA * NB * NC;
    const hsize_t shape[3] = {NA, NB, NC};
    const hsize_t chunk_f[3] = {1, 1, NC};  /* 8192 doubles a chunk */
    const hsize_t chunk_s[3] = {2, NB, NC}; /* 65536 int8 a chunk */
    const char *axis_names[3] = {"bore", "stroke", "load"};
    fpeg_h5_coord axes[3];
    fpeg_h5_layout lay;
    fpeg_result *res = make_results(n);
    char path[1024], err[512] = "";
    hid_t f, scales[3], ds;
    int k, rc;

    for (k = 0; k < NA; k++)
        a[k] = 0.04 + 0.0031 * k;
    for (k = 0; k < NB; k++)
        b[k] = 0.03 + 0.0017 * k;
    for (k = 0; k < NC; k++)
        c[k] = 100.0 + 0.37 * k;
    axes[0] = (fpeg_h5_coord){"bore", FPEG_DIM_LENGTH, NULL, NA, a};
    axes[1] = (fpeg_h5_coord){"stroke", FPEG_DIM_LENGTH, NULL, NB, b};
    axes[2] = (fpeg_h5_coord){"load", FPEG_DIM_DAMPING, NULL, NC, c};
    memset(&lay, 0, sizeof lay);
    lay.kind = FPEG_H5_GRID;
    lay.ndims = 3;
    lay.dims = axes;
    lay.model = FPEG_MODEL_IDEAL;
    join(path, sizeof path, dir, "large_grid.h5");
    rc = fpeg_h5_write_sweep(path, &lay, res, NULL, err, sizeof err);
    CHECK(rc == 0, "large grid write: %s", err);
    free(res);
    if (rc != 0)
        return;
    f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    check_str_attr(f, "title", "fpeg sweep");
    check_str_attr(f, "model", "ideal");
    CHECK(H5Aexists(f, "spec") == 0, "no spec attribute without meta");
    for (k = 0; k < 3; k++) {
        scales[k] = H5Dopen2(f, axis_names[k], H5P_DEFAULT);
        check_str_attr(scales[k], "long_name", axis_names[k]);
    }
    ds = check_var(f, "power", H5T_FLOAT, 8, 3, shape, axis_names, scales);
    check_filters(ds, "power", 3, chunk_f);
    check_output(ds, "power", FPEG_OUT_power, n);
    H5Dclose(ds);
    ds = check_var(f, "f", H5T_FLOAT, 8, 3, shape, axis_names, scales);
    check_output(ds, "f", FPEG_OUT_f, n);
    H5Dclose(ds);
    ds = check_var(f, "status", H5T_INTEGER, 1, 3, shape, axis_names, scales);
    check_filters(ds, "status", 3, chunk_s);
    check_status(ds, n);
    H5Dclose(ds);
    for (k = 0; k < 3; k++)
        H5Dclose(scales[k]);
    H5Fclose(f);
    unlink(path);
}

/* 1-D: slabs of 16 chunks; 150001 needs 19 chunks of at most 8192 doubles,
 * evened out to 7895. */
static void test_large_cases(const char *dir)
{
    const size_t n = 150001;
    const hsize_t shape[1] = {150001}, chunk_f[1] = {7895};
    double *x = malloc(n * sizeof *x);
    fpeg_result *res = make_results(n);
    fpeg_h5_coord var;
    fpeg_h5_layout lay;
    char path[1024], err[512] = "";
    const char *axis_names[1] = {"case"};
    hid_t f, scale, ds;
    int64_t *idx = malloc(n * sizeof *idx);
    size_t i, bad = 0;
    int rc;

    for (i = 0; i < n; i++)
        x[i] = 1e5 + 0.25 * (double)i;
    var =
        (fpeg_h5_coord){"p_intake", FPEG_DIM_PRESSURE, "intake pressure", n, x};
    memset(&lay, 0, sizeof lay);
    lay.kind = FPEG_H5_CASES;
    lay.ncases = n;
    lay.nvars = 1;
    lay.vars = &var;
    lay.model = FPEG_MODEL_LINEAR;
    join(path, sizeof path, dir, "large_cases.h5");
    rc = fpeg_h5_write_sweep(path, &lay, res, NULL, err, sizeof err);
    CHECK(rc == 0, "large cases write: %s", err);
    free(res);
    if (rc == 0) {
        f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
        scale = H5Dopen2(f, "case", H5P_DEFAULT);
        H5Dread(scale, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, idx);
        for (i = 0; i < n; i++)
            if (idx[i] != (int64_t)i)
                bad++;
        CHECK(bad == 0, "case index: %zu wrong", bad);
        ds = check_var(f, "zeta", H5T_FLOAT, 8, 1, shape, axis_names, &scale);
        check_filters(ds, "zeta", 1, chunk_f);
        check_output(ds, "zeta", FPEG_OUT_zeta, n);
        H5Dclose(ds);
        ds = check_var(f, "p_intake", H5T_FLOAT, 8, 1, shape, axis_names,
                       &scale);
        check_doubles(ds, "p_intake", n, x);
        H5Dclose(ds);
        ds = check_var(f, "status", H5T_INTEGER, 1, 1, shape, axis_names,
                       &scale);
        check_status(ds, n);
        H5Dclose(ds);
        H5Dclose(scale);
        H5Fclose(f);
        unlink(path);
    }
    free(idx);
    free(x);
}

/* A swept input that is also an output (dp_comb) is written once. */
static void test_swept_output(const char *dir)
{
    const double dp[] = {2.5e6, 3.75e6};
    fpeg_h5_coord ax = {"dp_comb", FPEG_DIM_PRESSURE, NULL, 2, dp};
    fpeg_h5_layout lay;
    fpeg_result *res = make_results(2);
    char path[1024], err[512] = "";
    hid_t f, ds;
    memset(&lay, 0, sizeof lay);
    lay.kind = FPEG_H5_GRID;
    lay.ndims = 1;
    lay.dims = &ax;
    lay.model = FPEG_MODEL_OTTO;
    join(path, sizeof path, dir, "swept_output.h5");
    CHECK(fpeg_h5_write_sweep(path, &lay, res, NULL, err, sizeof err) == 0,
          "swept dp_comb: %s", err);
    free(res);
    f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    ds = H5Dopen2(f, "dp_comb", H5P_DEFAULT);
    CHECK(H5DSis_scale(ds) > 0, "dp_comb is the coordinate");
    check_doubles(ds, "dp_comb", 2, dp);
    H5Dclose(ds);
    CHECK(H5Lexists(f, "q_comb", H5P_DEFAULT) > 0, "q_comb still written");
    H5Fclose(f);
    unlink(path);
}

/* Zero cases: a valid file with a zero-length `case` dimension. */
static void test_empty(const char *dir)
{
    fpeg_h5_coord var = {"mass", FPEG_DIM_MASS, "moving mass", 0, NULL};
    fpeg_h5_layout lay;
    char path[1024], err[512] = "";
    const char *axis_names[1] = {"case"};
    const hsize_t shape[1] = {0};
    hid_t f, scale, ds;
    memset(&lay, 0, sizeof lay);
    lay.kind = FPEG_H5_CASES;
    lay.nvars = 1;
    lay.vars = &var;
    lay.model = FPEG_MODEL_LINEAR;
    join(path, sizeof path, dir, "empty.h5");
    CHECK(fpeg_h5_write_sweep(path, &lay, NULL, NULL, err, sizeof err) == 0,
          "zero cases: %s", err);
    f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    CHECK(f >= 0, "reopen %s", path);
    if (f < 0)
        return;
    scale = H5Dopen2(f, "case", H5P_DEFAULT);
    ds = check_var(f, "mass", H5T_FLOAT, 8, 1, shape, axis_names, &scale);
    check_str_attr(ds, "units", "kg");
    H5Dclose(ds);
    ds = check_var(f, "status", H5T_INTEGER, 1, 1, shape, axis_names, &scale);
    H5Dclose(ds);
    H5Dclose(scale);
    H5Fclose(f);
    unlink(path);
}

static void test_errors(const char *dir)
{
    fpeg_h5_coord axes[3], dup[2];
    fpeg_h5_layout lay;
    fpeg_result *res = make_results(24);
    char err[2048], path[1024];
    const char *bad = "/nonexistent-fpeg-dir/sub/out.h5";
    H5E_auto2_t fn0 = NULL, fn1 = NULL;
    void *d0 = NULL, *d1 = NULL;
    char *kind;
    hid_t f;

    grid_layout(&lay, axes);

    /* Unwritable path: -1, the path named, nothing left behind. */
    H5Eget_auto2(H5E_DEFAULT, &fn0, &d0);
    err[0] = '\0';
    CHECK(fpeg_h5_write_sweep(bad, &lay, res, NULL, err, sizeof err) ==
              FPEG_EIO,
          "unwritable path fails");
    H5Eget_auto2(H5E_DEFAULT, &fn1, &d1);
    CHECK(fn0 == fn1 && d0 == d1, "HDF5 error printing restored after error");
    CHECK(strstr(err, bad) != NULL, "message names the path: '%s'", err);
    CHECK(strstr(err, "cannot create") != NULL &&
              strstr(err, "No such file or directory") != NULL,
          "message names the failure: '%s'", err);
    printf("unwritable path -> %s\n", err);

    /* Path is a directory: the rename fails, the tmp file is removed. */
    join(path, sizeof path, dir, "a_directory.h5");
    mkdir(path, 0755);
    err[0] = '\0';
    CHECK(fpeg_h5_write_sweep(path, &lay, res, NULL, err, sizeof err) ==
              FPEG_EIO,
          "writing over a directory fails");
    CHECK(strstr(err, path) && strstr(err, "rename"),
          "message names the path and rename: '%s'", err);
    CHECK(!tmp_left(path), "tmp removed after a failed rename");
    printf("directory path -> %s\n", err);
    rmdir(path);

    /* Layout errors: no file created. */
    join(path, sizeof path, dir, "never.h5");
    unlink(path);
    err[0] = '\0';
    CHECK(fpeg_h5_write_sweep(path, &lay, NULL, NULL, err, sizeof err) ==
              FPEG_EINVAL,
          "NULL results rejected");
    CHECK(strstr(err, "no results") != NULL, "'%s'", err);
    dup[0] = axes[0];
    dup[1] = axes[0];
    dup[1].n = 12;
    lay.dims = dup;
    lay.ndims = 2;
    err[0] = '\0';
    CHECK(fpeg_h5_write_sweep(path, &lay, res, NULL, err, sizeof err) ==
              FPEG_EINVAL,
          "duplicate axis rejected");
    CHECK(strstr(err, "'p_intake' appears twice") != NULL, "'%s'", err);
    dup[1].name = "a/b";
    err[0] = '\0';
    CHECK(fpeg_h5_write_sweep(path, &lay, res, NULL, err, sizeof err) ==
              FPEG_EINVAL,
          "bad name rejected");
    CHECK(strstr(err, "a/b") != NULL, "'%s'", err);
    {
        fpeg_h5_coord vars[2];
        fpeg_h5_layout cl;
        cases_layout(&cl, vars, 5, cases_stroke, cases_cr);
        vars[1].n = 4;
        err[0] = '\0';
        CHECK(fpeg_h5_write_sweep(path, &cl, res, NULL, err, sizeof err) ==
                  FPEG_EINVAL,
              "length mismatch rejected");
        CHECK(strstr(err, "'compression_ratio' has 4 values for 5 cases") !=
                  NULL,
              "'%s'", err);
        vars[1].n = 5;
        vars[1].name = "case";
        CHECK(fpeg_h5_write_sweep(path, &cl, res, NULL, err, sizeof err) ==
                  FPEG_EINVAL,
              "reserved name rejected");
    }
    CHECK(!file_exists(path), "no file after layout errors");
    CHECK(fpeg_h5_write_sweep("", &lay, res, NULL, NULL, 0) == FPEG_EINVAL,
          "empty path rejected (err may be NULL)");

    /* Atomic replacement: a second write replaces the first file. */
    grid_layout(&lay, axes);
    CHECK(fpeg_h5_write_sweep(path, &lay, res, NULL, err, sizeof err) == 0,
          "first write: %s", err);
    {
        fpeg_h5_coord vars[2];
        fpeg_h5_layout cl;
        cases_layout(&cl, vars, 5, cases_stroke, cases_cr);
        CHECK(fpeg_h5_write_sweep(path, &cl, res, NULL, err, sizeof err) == 0,
              "second write: %s", err);
    }
    f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    kind = read_str_attr(f, "kind");
    CHECK(kind && strcmp(kind, "cases") == 0, "replaced: kind '%s'",
          kind ? kind : "");
    free(kind);
    H5Fclose(f);
    unlink(path);
    free(res);
}

static void make_dir(const char *d)
{
    if (mkdir(d, 0755) != 0 && errno != EEXIST)
        fprintf(stderr, "cannot create %s: %s\n", d, strerror(errno));
}

int main(int argc, char **argv)
{
    const char *env = getenv("FPEG_TEST_TMP");
    char scratch[1024], fixdir[1024], path[1024];
    char *slash;

    if (snprintf(scratch, sizeof scratch, "%s",
                 env && env[0] ? env : "/tmp/fpeg_test_h5out") >=
        (int)sizeof scratch)
        return 1;
    make_dir(scratch);
    if (argc > 1) {
        if (snprintf(fixdir, sizeof fixdir, "%s", argv[1]) >=
            (int)sizeof fixdir)
            return 1;
        make_dir(fixdir);
    } else {
        memcpy(fixdir, scratch, sizeof fixdir);
        slash = strrchr(fixdir, '/');
        if (slash && slash != fixdir)
            *slash = '\0';
        else
            snprintf(fixdir, sizeof fixdir, "/tmp");
    }

    join(path, sizeof path, fixdir, "h5out_fixture_grid.h5");
    test_grid(path);
    printf("wrote %s\n", path);
    join(path, sizeof path, fixdir, "h5out_fixture_cases.h5");
    test_cases(path);
    printf("wrote %s\n", path);
    test_swept_output(scratch);
    test_large_grid(scratch);
    test_large_cases(scratch);
    test_empty(scratch);
    test_errors(scratch);
    return fpeg_test_finish("test_h5out");
}
