/* fpeg: the HDF5 sweep writer (see include/fpeg/h5out.h).  The file follows
 * the netCDF-4 data model on plain HDF5 (Unidata, "NetCDF-4 Format") and the
 * CF conventions 1.8 (coordinate variables, units, long_name, flag_values /
 * flag_meanings), using only HDF5's documented dimension-scale API. */
#include "fpeg/h5out.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <hdf5.h>

#include "fault.h"
#include "h5chunk.h"
#include "h5util.h"

/* How many cases go through one slab of the writer: the results of a slab
 * (~220 bytes a case) and one variable's values are all it holds. */
#define FPEG_H5_SLAB_CASES ((size_t)32768)

static void fpeg_h5_fill_index(void *user, size_t first, size_t count,
                               void *buf)
{
    int64_t *c = buf;
    size_t i;
    (void)user;
    for (i = 0; i < count; i++)
        c[i] = (int64_t)(first + i);
}

/* Names that become HDF5 link names: non-empty, no '/', not "." */
static int fpeg_h5_name_ok(const char *name)
{
    return name && name[0] && !strchr(name, '/') && strcmp(name, ".") != 0;
}

/* Checks the layout and gives the shape of the output variables. */
static int fpeg_h5_check(fpeg_h5u *u, const fpeg_h5_layout *lay,
                         fpeg_h5_read_fn read, int *rank, hsize_t *shape)
{
    const fpeg_h5_coord *c;
    int i, j, nc;
    size_t total = 1;
    if (!lay)
        return fpeg_h5u_failf(u, FPEG_EINVAL, "no layout given");
    if ((int)lay->model < 0 || lay->model >= FPEG_MODEL_COUNT)
        return fpeg_h5u_failf(u, FPEG_EINVAL, "unknown model %d",
                              (int)lay->model);
    if (lay->kind == FPEG_H5_GRID) {
        if (lay->ndims < 1 || lay->ndims > H5S_MAX_RANK || !lay->dims)
            return fpeg_h5u_failf(u, FPEG_EINVAL,
                                  "a grid needs 1 to %d axes, got %d",
                                  H5S_MAX_RANK, lay->ndims);
        c = lay->dims;
        nc = lay->ndims;
        *rank = lay->ndims;
        for (i = 0; i < nc; i++) {
            if (c[i].n > 0 && total > SIZE_MAX / c[i].n)
                return fpeg_h5u_failf(u, FPEG_EINVAL, "grid too large");
            total *= c[i].n;
            shape[i] = c[i].n;
        }
    } else if (lay->kind == FPEG_H5_CASES) {
        if (lay->nvars < 0 || (lay->nvars > 0 && !lay->vars))
            return fpeg_h5u_failf(u, FPEG_EINVAL,
                                  "bad varied-parameter list (%d)", lay->nvars);
        c = lay->vars;
        nc = lay->nvars;
        *rank = 1;
        total = lay->ncases;
        shape[0] = lay->ncases;
        for (i = 0; i < nc; i++)
            if (c[i].n != lay->ncases)
                return fpeg_h5u_failf(
                    u, FPEG_EINVAL,
                    "parameter '%s' has %zu values for %zu cases",
                    c[i].name ? c[i].name : "(null)", c[i].n, lay->ncases);
    } else {
        return fpeg_h5u_failf(u, FPEG_EINVAL, "unknown layout kind %d",
                              (int)lay->kind);
    }
    for (i = 0; i < nc; i++) {
        if (!fpeg_h5_name_ok(c[i].name))
            return fpeg_h5u_failf(u, FPEG_EINVAL,
                                  "axis/parameter %d has a bad name '%s'", i,
                                  c[i].name ? c[i].name : "(null)");
        if ((int)c[i].dim < 0 || c[i].dim >= FPEG_DIM_COUNT)
            return fpeg_h5u_failf(u, FPEG_EINVAL,
                                  "'%s' has an unknown dimension %d", c[i].name,
                                  (int)c[i].dim);
        if (c[i].n > 0 && !c[i].values)
            return fpeg_h5u_failf(u, FPEG_EINVAL, "'%s' has no values",
                                  c[i].name);
        if (strcmp(c[i].name, "status") == 0 ||
            (lay->kind == FPEG_H5_CASES && strcmp(c[i].name, "case") == 0))
            return fpeg_h5u_failf(
                u, FPEG_EINVAL, "'%s' is a reserved variable name", c[i].name);
        for (j = 0; j < i; j++)
            if (strcmp(c[i].name, c[j].name) == 0)
                return fpeg_h5u_failf(u, FPEG_EINVAL, "'%s' appears twice",
                                      c[i].name);
    }
    if (total > 0 && !read)
        return fpeg_h5u_failf(u, FPEG_EINVAL, "no results given for %zu cases",
                              total);
    return 0;
}

/* Attaches the scales to every dimension of ds, then closes ds. */
static int fpeg_h5_finish_var(fpeg_h5u *u, hid_t ds, const char *name, int rank,
                              const hid_t *scales,
                              const char *const *scale_names)
{
    int k, rc = 0;
    for (k = 0; k < rank && rc == 0; k++)
        rc = fpeg_h5u_attach(u, ds, scales[k], (unsigned)k, name,
                             scale_names[k]);
    if (H5Dclose(ds) < 0 && rc == 0)
        rc = fpeg_h5u_fail(u, "H5Dclose", name);
    return rc;
}

static int fpeg_h5_coord_name_taken(const fpeg_h5_coord *c, int nc,
                                    const char *name)
{
    int i;
    for (i = 0; i < nc; i++)
        if (strcmp(c[i].name, name) == 0)
            return 1;
    return 0;
}

static fpeg_h5_chunker *fpeg_h5_chunker_now = NULL;

void fpeg_h5_set_chunker(fpeg_h5_chunker *c)
{
    fpeg_h5_chunker_now = c;
}

/* Chunk geometry of a dataset: the last axis sc whose chunks do not span
 * it, the elements after it (whole axes), and chunk extent 1 before it. */
typedef struct {
    int rank, sc;
    hsize_t dims[H5S_MAX_RANK], cd[H5S_MAX_RANK], inner;
} fpeg_h5_geom;

/* 0 when ds is chunked as fpeg_h5u_dataset makes it (then g is filled). */
static int fpeg_h5_geom_of(hid_t ds, fpeg_h5_geom *g)
{
    hid_t space = H5Dget_space(ds), dcpl = H5Dget_create_plist(ds);
    int rc = -1;
    if (space < 0 || dcpl < 0)
        goto done;
    g->rank = H5Sget_simple_extent_dims(space, g->dims, NULL);
    if (g->rank < 1 || H5Pget_layout(dcpl) != H5D_CHUNKED ||
        H5Pget_chunk(dcpl, g->rank, g->cd) != g->rank)
        goto done;
    g->sc = 0;
    for (int k = 0; k < g->rank; k++)
        if (g->cd[k] < g->dims[k])
            g->sc = k;
    g->inner = 1;
    for (int k = 0; k < g->rank; k++) {
        if (k < g->sc && g->cd[k] != 1)
            goto done;
        if (k > g->sc)
            g->inner *= g->dims[k];
    }
    rc = 0;
done:
    if (dcpl >= 0)
        H5Pclose(dcpl);
    if (space >= 0)
        H5Sclose(space);
    return rc;
}

/* The chunks of the slab of flat cases first .. first + count - 1 into ch
 * and their offsets into off (rank values each); their number, or 0 when
 * the slab does not hold whole chunks. */
static size_t fpeg_h5_slab_chunks(const fpeg_h5_geom *g, size_t first,
                                  size_t count, fpeg_h5_chunk *ch, hsize_t *off)
{
    size_t n = 0, pos = first, end = first + count;
    while (pos < end) {
        hsize_t rest = pos, *co = off + n * (size_t)g->rank, rows;
        for (int k = g->rank - 1; k >= 0; k--) {
            co[k] = rest % g->dims[k];
            rest /= g->dims[k];
        }
        for (int k = g->sc + 1; k < g->rank; k++)
            if (co[k] != 0)
                return 0;
        if (co[g->sc] % g->cd[g->sc] != 0)
            return 0;
        rows = g->dims[g->sc] - co[g->sc];
        if (rows > g->cd[g->sc])
            rows = g->cd[g->sc];
        size_t len = (size_t)(rows * g->inner);
        if (len == 0 || pos + len > end)
            return 0;
        ch[n].at = pos - first;
        ch[n].len = len;
        ch[n].pad = (size_t)(g->cd[g->sc] * g->inner);
        n++;
        pos += len;
    }
    return n;
}

/* A slab in flight: its results and chunks. */
typedef struct {
    fpeg_result *res;
    fpeg_h5_chunk *ch;
    hsize_t *off;
    size_t nch;
} fpeg_h5_slot;

/* Writes slot's chunks, built by c, into the double outputs dvars. */
static int fpeg_h5_put_chunks(fpeg_h5u *u, fpeg_h5_chunker *c, int slot,
                              const fpeg_h5_slot *sl, int rank,
                              const hid_t *dvars, const char *const *dnames,
                              int nd)
{
    const unsigned char *data;
    const uint64_t *off, *size;
    char msg[512] = "";
    int rc = c->wait(c, slot, &data, &off, &size, msg, sizeof msg);
    if (rc != 0)
        return fpeg_h5u_failf(u, rc < 0 ? FPEG_EIO : rc,
                              "building compressed chunks: %s",
                              msg[0] ? msg : "failed");
    for (int v = 0; v < nd; v++)
        for (size_t k = 0; k < sl->nch; k++) {
            size_t i = (size_t)v * sl->nch + k;
            if (fpeg_fault_hdf5() ||
                H5Dwrite_chunk(dvars[v], H5P_DEFAULT, 0,
                               sl->off + k * (size_t)rank, (size_t)size[i],
                               data + off[i]) < 0)
                return fpeg_h5u_fail(u, "H5Dwrite_chunk", dnames[v]);
        }
    return 0;
}

/* fpeg_h5_fill_vars with chunker c: the doubles' chunks built by c, while
 * the next slabs are read; `status` written here.  1 when c cannot serve
 * these datasets (nothing is written then), else 0 or an error. */
static int fpeg_h5_fill_chunked(fpeg_h5u *u, fpeg_h5_chunker *c,
                                const hid_t *vars, const int *outs,
                                const char *const *names, int nvars,
                                fpeg_h5_read_fn read, void *user, void *buf)
{
    hid_t dvars[FPEG_OUT_COUNT], st = -1;
    const char *dnames[FPEG_OUT_COUNT], *stname = NULL;
    int douts[FPEG_OUT_COUNT], nd = 0, rc = 0, depth;
    fpeg_h5_geom g;
    fpeg_h5u_slabs it;
    fpeg_h5_slot *slots;
    size_t first, count, issued = 0, done = 0;
    char msg[512];
    for (int v = 0; v < nvars; v++) {
        if (outs[v] < 0) {
            st = vars[v];
            stname = names[v];
        } else if (nd < FPEG_OUT_COUNT) {
            dvars[nd] = vars[v];
            dnames[nd] = names[v];
            douts[nd++] = outs[v];
        }
    }
    /* The doubles' bytes go as they are: the file's little-endian IEEE. */
    if (!c || c->depth < 1 || nd == 0 || st < 0 ||
        H5Tequal(H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE) <= 0 ||
        fpeg_h5_geom_of(dvars[0], &g) != 0)
        return 1;
    if (fpeg_h5u_slabs_init(u, &it, dvars[0], FPEG_H5_SLAB_CASES, dnames[0]) <
        0)
        return -1;
    /* Whole chunks in every slab (fpeg_h5u_slabs_init rounds its run of
     * axis s to the chunk's, or takes all of it, and chunks span the axes
     * after it). */
    if (it.s > g.sc ||
        (it.s == g.sc && it.per % g.cd[g.sc] != 0 && it.per != it.dims[it.s]))
        return 1;
    depth = c->depth;
    slots = calloc((size_t)depth, sizeof *slots);
    for (int k = 0; slots && k < depth; k++) {
        slots[k].res = malloc(FPEG_H5_SLAB_CASES * sizeof *slots[k].res);
        slots[k].ch = malloc(FPEG_H5_SLAB_CASES * sizeof *slots[k].ch);
        slots[k].off =
            malloc(FPEG_H5_SLAB_CASES * (size_t)g.rank * sizeof *slots[k].off);
        if (!slots[k].res || !slots[k].ch || !slots[k].off)
            rc = fpeg_h5u_failf(u, FPEG_ENOMEM, "out of memory");
    }
    if (!slots)
        return fpeg_h5u_failf(u, FPEG_ENOMEM, "out of memory");
    while (rc == 0 && fpeg_h5u_slabs_next(&it, &first, &count)) {
        int k = (int)(issued % (size_t)depth);
        fpeg_h5_slot *sl = &slots[k];
        if (issued - done == (size_t)depth) {
            rc = fpeg_h5_put_chunks(u, c, k, sl, g.rank, dvars, dnames, nd);
            done++;
            if (rc != 0)
                break;
        }
        msg[0] = '\0';
        if ((rc = read(user, first, count, sl->res, msg, sizeof msg)) != 0) {
            rc = fpeg_h5u_failf(u, rc < 0 ? rc : FPEG_EIO,
                                "reading results %zu..%zu: %s", first,
                                first + count - 1, msg[0] ? msg : "failed");
            break;
        }
        signed char *sb = buf;
        for (size_t i = 0; i < count; i++)
            sb[i] = (signed char)sl->res[i].status;
        if ((rc = fpeg_h5u_write_slab(u, st, H5T_NATIVE_SCHAR, &it, buf,
                                      stname)) < 0)
            break;
        sl->nch = fpeg_h5_slab_chunks(&g, first, count, sl->ch, sl->off);
        if (sl->nch == 0) {
            rc = fpeg_h5u_failf(u, FPEG_EIO,
                                "cases %zu..%zu are not whole chunks", first,
                                first + count - 1);
            break;
        }
        msg[0] = '\0';
        if ((rc = c->submit(c, k, sl->res, count, douts, nd, sl->ch, sl->nch,
                            msg, sizeof msg)) != 0) {
            rc = fpeg_h5u_failf(u, rc < 0 ? FPEG_EIO : rc,
                                "building compressed chunks: %s",
                                msg[0] ? msg : "failed");
            break;
        }
        issued++;
    }
    /* The slabs still in flight: written, or after a failure collected
     * (the chunker's ranks must not be left with an answer no one takes). */
    for (; done < issued; done++) {
        int k = (int)(done % (size_t)depth);
        if (rc == 0)
            rc = fpeg_h5_put_chunks(u, c, k, &slots[k], g.rank, dvars, dnames,
                                    nd);
        else {
            const unsigned char *d;
            const uint64_t *o, *z;
            c->wait(c, k, &d, &o, &z, msg, sizeof msg);
        }
    }
    for (int k = 0; k < depth; k++) {
        free(slots[k].res);
        free(slots[k].ch);
        free(slots[k].off);
    }
    free(slots);
    return rc;
}

/* The results, slab by slab, into every output variable and `status`
 * (open in vars, nvars of them, status last): each case is read once. */
static int fpeg_h5_fill_vars(fpeg_h5u *u, const hid_t *vars, const int *outs,
                             const char *const *names, int nvars,
                             fpeg_h5_read_fn read, void *user, fpeg_result *res,
                             void *buf)
{
    fpeg_h5u_slabs it;
    size_t first, count;
    char msg[512];
    int rc = fpeg_h5_fill_chunked(u, fpeg_h5_chunker_now, vars, outs, names,
                                  nvars, read, user, buf);
    if (rc != 1)
        return rc;
    rc = fpeg_h5u_slabs_init(u, &it, vars[0], FPEG_H5_SLAB_CASES, names[0]);
    if (rc < 0)
        return rc;
    while (fpeg_h5u_slabs_next(&it, &first, &count)) {
        msg[0] = '\0';
        if ((rc = read(user, first, count, res, msg, sizeof msg)) != 0)
            return fpeg_h5u_failf(u, rc < 0 ? rc : FPEG_EIO,
                                  "reading results %zu..%zu: %s", first,
                                  first + count - 1, msg[0] ? msg : "failed");
        for (int v = 0; v < nvars; v++) {
            hid_t memtype;
            if (outs[v] < 0) {
                signed char *st = buf;
                for (size_t i = 0; i < count; i++)
                    st[i] = (signed char)res[i].status;
                memtype = H5T_NATIVE_SCHAR;
            } else {
                double *d = buf;
                for (size_t i = 0; i < count; i++)
                    d[i] = res[i].v[outs[v]];
                memtype = H5T_NATIVE_DOUBLE;
            }
            if ((rc = fpeg_h5u_write_slab(u, vars[v], memtype, &it, buf,
                                          names[v])) < 0)
                return rc;
        }
    }
    return 0;
}

static int fpeg_h5_body(fpeg_h5u *u, hid_t f, const fpeg_h5_layout *lay,
                        fpeg_h5_read_fn read, void *user, int rank,
                        const hsize_t *shape, void *buf, fpeg_result *res)
{
    hid_t scales[H5S_MAX_RANK];
    const char *scale_names[H5S_MAX_RANK];
    const fpeg_h5_coord *c = lay->kind == FPEG_H5_GRID ? lay->dims : lay->vars;
    int nc = lay->kind == FPEG_H5_GRID ? lay->ndims : lay->nvars;
    /* the output variables and status, created in this order */
    hid_t vars[FPEG_OUT_COUNT + 1];
    int outs[FPEG_OUT_COUNT + 1];
    const char *var_names[FPEG_OUT_COUNT + 1];
    int i, k, nscales = 0, nvars = 0, rc = -1;
    hid_t ds;

    /* Coordinates first: netCDF numbers dimensions in creation order. */
    if (lay->kind == FPEG_H5_GRID) {
        for (k = 0; k < rank; k++) {
            const char *lname = c[k].long_name ? c[k].long_name : c[k].name;
            if (c[k].dim == FPEG_DIM_CHOICE) {
                /* a sub-model choice: int8 indices labelled by CF flags */
                signed char idx[16];
                int id = fpeg_param_find(c[k].name);
                if (id < 0 || c[k].n > sizeof idx) {
                    fpeg_h5u_failf(u, FPEG_EINVAL,
                                   "coordinate '%s': not a "
                                   "choice parameter",
                                   c[k].name);
                    goto done;
                }
                for (size_t j = 0; j < c[k].n; j++)
                    idx[j] = (signed char)c[k].values[j];
                scales[k] =
                    fpeg_h5u_coord(u, f, c[k].name, H5T_STD_I8LE,
                                   H5T_NATIVE_SCHAR, c[k].n, idx, "1", lname);
                if (scales[k] >= 0 && fpeg_h5u_choice_flags(u, scales[k], id)) {
                    H5Dclose(scales[k]);
                    goto done;
                }
            } else {
                scales[k] = fpeg_h5u_coord(
                    u, f, c[k].name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, c[k].n,
                    c[k].values, fpeg_dim_si_unit(c[k].dim), lname);
            }
            if (scales[k] < 0)
                goto done;
            scale_names[k] = c[k].name;
            nscales++;
        }
    } else {
        ds = fpeg_h5u_dataset(u, f, "case", H5T_STD_I64LE, 1, shape, "1",
                              "case index");
        if (ds < 0)
            goto done;
        scales[0] = ds;
        scale_names[0] = "case";
        nscales = 1;
        if (fpeg_h5u_write_slabs(u, ds, H5T_NATIVE_INT64, fpeg_h5_fill_index,
                                 NULL, buf, FPEG_H5U_SLAB_BYTES, "case") < 0 ||
            fpeg_h5u_set_scale(u, ds, "case") < 0)
            goto done;
        for (i = 0; i < nc; i++) {
            ds = fpeg_h5u_dataset(u, f, c[i].name, H5T_IEEE_F64LE, 1, shape,
                                  fpeg_dim_si_unit(c[i].dim),
                                  c[i].long_name ? c[i].long_name : c[i].name);
            if (ds < 0)
                goto done;
            if (c[i].n > 0 && fpeg_h5u_write(u, ds, H5T_NATIVE_DOUBLE,
                                             c[i].values, c[i].name) < 0) {
                H5Dclose(ds);
                goto done;
            }
            if (fpeg_h5_finish_var(u, ds, c[i].name, 1, scales, scale_names) <
                0)
                goto done;
        }
    }

    for (i = 0; i < FPEG_OUT_COUNT; i++) {
        const fpeg_output_info *info = fpeg_output_info_get((fpeg_output_id)i);
        if (!fpeg_output_defined(lay->model, (fpeg_output_id)i))
            continue;
        if (fpeg_h5_coord_name_taken(c, nc, info->name))
            continue; /* a swept input: its coordinate holds the values */
        ds = fpeg_h5u_dataset(u, f, info->name, H5T_IEEE_F64LE, rank, shape,
                              fpeg_dim_si_unit(info->dim), info->long_name);
        if (ds < 0)
            goto done;
        vars[nvars] = ds;
        outs[nvars] = i;
        var_names[nvars++] = info->name;
    }
    ds = fpeg_h5u_dataset(u, f, "status", H5T_STD_I8LE, rank, shape, NULL,
                          "case status");
    if (ds < 0)
        goto done;
    vars[nvars] = ds;
    outs[nvars] = -1;
    var_names[nvars++] = "status";
    if (fpeg_h5u_status_flags(u, ds) < 0)
        goto done;
    /* Every variable filled in one pass over the results (none for an
     * empty layout). */
    if (fpeg_h5_fill_vars(u, vars, outs, var_names, nvars, read, user, res,
                          buf) < 0)
        goto done;
    /* Scales attached in creation order, as before the data were written. */
    for (k = 0; k < nvars; k++) {
        int r = fpeg_h5_finish_var(u, vars[k], var_names[k], rank, scales,
                                   scale_names);
        vars[k] = -1;
        if (r < 0) {
            for (k = k + 1; k < nvars; k++)
                H5Dclose(vars[k]);
            nvars = 0;
            goto done;
        }
    }
    nvars = 0;
    rc = 0;
done:
    for (k = 0; k < nvars; k++)
        if (vars[k] >= 0)
            H5Dclose(vars[k]);
    for (k = 0; k < nscales; k++)
        if (H5Dclose(scales[k]) < 0 && rc == 0)
            rc = fpeg_h5u_fail(u, "H5Dclose", scale_names[k]);
    return rc;
}

/* fpeg_h5_read_fn over a results array. */
static int fpeg_h5_read_array(void *user, size_t first, size_t count,
                              fpeg_result *out, char *err, size_t errlen)
{
    (void)err;
    (void)errlen;
    memcpy(out, (const fpeg_result *)user + first, count * sizeof *out);
    return 0;
}

int fpeg_h5_write_sweep(const char *path, const fpeg_h5_layout *lay,
                        const fpeg_result *results, const fpeg_h5_meta *meta,
                        char *err, size_t errlen)
{
    return fpeg_h5_write_sweep_from(
        path, lay, results ? fpeg_h5_read_array : NULL,
        (void *)(uintptr_t)results, meta, err, errlen);
}

int fpeg_h5_write_sweep_from(const char *path, const fpeg_h5_layout *lay,
                             fpeg_h5_read_fn read, void *user,
                             const fpeg_h5_meta *meta, char *err, size_t errlen)
{
    fpeg_h5u u;
    hsize_t shape[H5S_MAX_RANK];
    int rank = 0;
    fpeg_fileio_tmp tmp;
    void *buf = NULL;
    fpeg_result *res = NULL;
    hid_t f = -1;

    fpeg_h5u_begin(&u, path, err, errlen);
    if (!path || !path[0]) {
        fpeg_h5u_failf(&u, FPEG_EINVAL, "no output path given");
        goto done;
    }
    if (fpeg_h5_check(&u, lay, read, &rank, shape) < 0)
        goto done;
    buf = malloc(FPEG_H5U_SLAB_BYTES > FPEG_H5_SLAB_CASES * sizeof(double)
                     ? FPEG_H5U_SLAB_BYTES
                     : FPEG_H5_SLAB_CASES * sizeof(double));
    res = malloc(FPEG_H5_SLAB_CASES * sizeof *res);
    if (!buf || !res) {
        fpeg_h5u_failf(&u, FPEG_ENOMEM, "out of memory");
        goto done;
    }
    /* Upper bound of the file: every output and coordinate a double per
     * case (compression only shrinks them; incompressible chunks grow by
     * well under 2 %), the status byte, and the metadata. */
    double ncase = 1.0;
    for (int k = 0; k < rank; k++)
        ncase *= (double)shape[k];
    double per = 8.0 * (FPEG_OUT_COUNT + (lay->kind == FPEG_H5_CASES
                                              ? lay->nvars
                                              : lay->ndims)) + 1.0;
    size_t bound = (size_t)(1.02 * per * ncase) + ((size_t)4 << 20);
    f = fpeg_h5u_create(&u, &tmp, path, bound);
    if (f < 0)
        goto done;
    if (fpeg_h5u_provenance(&u, f, meta,
                            lay->kind == FPEG_H5_GRID ? "grid" : "cases",
                            lay->model, "fpeg sweep") < 0 ||
        fpeg_h5_body(&u, f, lay, read, user, rank, shape, buf, res) < 0) {
        fpeg_h5u_discard(&u, f, &tmp);
        goto done;
    }
    fpeg_h5u_commit(&u, f, &tmp);
done:
    fpeg_h5u_end(&u);
    free(buf);
    free(res);
    return u.code;
}

int fpeg_h5_read_root_attr(const char *path, const char *name, char *buf,
                           size_t len, char *err, size_t errlen)
{
    fpeg_h5u u;
    hid_t f = -1, a = -1, t = -1, mt = -1;
    int rc = FPEG_EIO;
    fpeg_h5u_begin(&u, path, err, errlen);
    if (len == 0) {
        fpeg_h5u_failf(&u, FPEG_EINVAL, "no room for attribute '%s'", name);
        goto done;
    }
    buf[0] = '\0';
    f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) {
        fpeg_h5u_fail(&u, "H5Fopen", NULL);
        goto done;
    }
    a = H5Aopen(f, name, H5P_DEFAULT);
    if (a < 0) {
        fpeg_h5u_fail(&u, "H5Aopen", name);
        goto done;
    }
    t = H5Aget_type(a);
    if (t < 0 || H5Tget_class(t) != H5T_STRING || H5Tis_variable_str(t) != 0) {
        fpeg_h5u_failf(&u, FPEG_EINVAL,
                       "attribute '%s' is not a fixed-length string", name);
        goto done;
    }
    size_t n = H5Tget_size(t);
    char *tmp = malloc(n + 1);
    if (!tmp) {
        fpeg_h5u_failf(&u, FPEG_ENOMEM, "out of memory");
        goto done;
    }
    mt = H5Tcopy(t);
    if (mt < 0 || H5Aread(a, mt, tmp) < 0) {
        fpeg_h5u_fail(&u, "H5Aread", name);
        free(tmp);
        goto done;
    }
    tmp[n] = '\0';
    snprintf(buf, len, "%s", tmp);
    free(tmp);
    rc = FPEG_OK;
done:
    if (mt >= 0)
        H5Tclose(mt);
    if (t >= 0)
        H5Tclose(t);
    if (a >= 0)
        H5Aclose(a);
    if (f >= 0)
        H5Fclose(f);
    fpeg_h5u_end(&u);
    return rc == FPEG_OK ? FPEG_OK : u.code;
}
