/* fpeg: the per-rank journals of a sweep on disk (sweep_rank.h): their
 * names, listing and removing them. */
#define _POSIX_C_SOURCE 200809L

#include "sweep_rank.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fail.h"

char *fpeg_sweep_rank_journal_path(const char *out, int rank)
{
    size_t n = strlen(out) + sizeof ".partial.r" + 12;
    char *p = malloc(n);
    if (p)
        snprintf(p, n, "%s.partial.r%d", out, rank);
    return p;
}

static int fpeg_sweep_int_cmp(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return x < y ? -1 : x > y;
}

int fpeg_sweep_rank_list(const char *out, int **ranks, size_t *n, char *err,
                         size_t errlen)
{
    const char *slash = strrchr(out, '/');
    const char *base = slash ? slash + 1 : out;
    size_t dlen = !slash ? 1 : slash == out ? 1 : (size_t)(slash - out);
    size_t plen = strlen(base) + strlen(".partial.r"), cap = 0;
    char *dir = malloc(dlen + 1), *prefix = malloc(plen + 1);
    DIR *d = NULL;
    int rc = FPEG_OK;
    *ranks = NULL;
    *n = 0;
    if (!dir || !prefix) {
        rc = fpeg_failf(err, errlen, FPEG_ENOMEM, "out of memory");
        goto done;
    }
    if (slash)
        memcpy(dir, out, dlen);
    else
        dir[0] = '.';
    dir[dlen] = '\0';
    snprintf(prefix, plen + 1, "%s.partial.r", base);
    if (!(d = opendir(dir))) {
        rc = fpeg_failf(err, errlen, FPEG_EIO,
                        "cannot list the directory of '%s': %s", out,
                        strerror(errno));
        goto done;
    }
    for (struct dirent *e; (e = readdir(d));) {
        const char *t = e->d_name + plen;
        size_t nd = 0;
        if (strncmp(e->d_name, prefix, plen) != 0)
            continue;
        while (t[nd] >= '0' && t[nd] <= '9')
            nd++;
        if (nd == 0 || nd > 9 || t[nd] != '\0')
            continue;
        if (*n == cap) {
            int *r = realloc(*ranks, (cap ? 2 * cap : 8) * sizeof *r);
            if (!r) {
                rc = fpeg_failf(err, errlen, FPEG_ENOMEM, "out of memory");
                goto done;
            }
            *ranks = r;
            cap = cap ? 2 * cap : 8;
        }
        (*ranks)[(*n)++] = atoi(t);
    }
    if (*n)
        qsort(*ranks, *n, sizeof **ranks, fpeg_sweep_int_cmp);
done:
    if (d)
        closedir(d);
    free(dir);
    free(prefix);
    if (rc != FPEG_OK) {
        free(*ranks);
        *ranks = NULL;
        *n = 0;
    }
    return rc;
}

int fpeg_sweep_rank_remove_all(const char *out, char *err, size_t errlen)
{
    int *ranks, rc;
    size_t n;
    if ((rc = fpeg_sweep_rank_list(out, &ranks, &n, err, errlen)) != 0)
        return rc;
    for (size_t k = 0; k < n && rc == 0; k++) {
        char *p = fpeg_sweep_rank_journal_path(out, ranks[k]);
        rc = p ? fpeg_journal_remove(p, err, errlen)
               : fpeg_failf(err, errlen, FPEG_ENOMEM, "out of memory");
        free(p);
    }
    free(ranks);
    return rc;
}
