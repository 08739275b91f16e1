/* fpeg fuzz harnesses: the driver shared by fuzz_spec.c and fuzz_csv.c.
 *
 * Built two ways from the same source:
 *   - replay (any compiler, the CTest tests): `fuzz_spec PATH...` runs the
 *     target once on every file named, or every file in a directory named,
 *     so the committed corpus is replayed under the ASan/UBSan build;
 *   - AFL++ (afl-clang-fast or afl-gcc-fast, see tests/fuzz/README.md):
 *     persistent mode over the shared-memory test case, thousands of inputs
 *     per process.
 * Each input is copied into a buffer of exactly its length, so a read past
 * the end is an ASan report rather than a silent look at a NUL. */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz.h"

static int fuzz_run(const unsigned char *data, size_t len)
{
    unsigned char *copy = malloc(len ? len : 1);
    int rc;
    if (!copy)
        return -1;
    if (len)
        memcpy(copy, data, len);
    rc = fpeg_fuzz_one(copy, len);
    free(copy);
    return rc;
}

#ifdef __AFL_FUZZ_TESTCASE_LEN
__AFL_FUZZ_INIT();
#endif

static int fuzz_file(const char *path, long *count)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf = NULL;
    size_t n = 0, cap = 0, got;
    if (!f) {
        fprintf(stderr, "%s: cannot open\n", path);
        return -1;
    }
    do {
        if (cap - n < 4096) {
            unsigned char *nb = realloc(buf, cap ? 2 * cap : 65536);
            if (!nb) {
                free(buf);
                fclose(f);
                return -1;
            }
            buf = nb;
            cap = cap ? 2 * cap : 65536;
        }
        got = fread(buf + n, 1, cap - n, f);
        n += got;
    } while (got > 0);
    fclose(f);
    fuzz_run(buf, n);
    free(buf);
    (*count)++;
    return 0;
}

static int fuzz_path(const char *path, long *count)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        fprintf(stderr, "%s: no such file or directory\n", path);
        return -1;
    }
    if (S_ISDIR(st.st_mode)) {
        struct dirent **names;
        int n = scandir(path, &names, NULL, alphasort), rc = 0;
        if (n < 0)
            return -1;
        for (int i = 0; i < n; i++) {
            if (names[i]->d_name[0] != '.') {
                size_t len = strlen(path) + strlen(names[i]->d_name) + 2;
                char *sub = malloc(len);
                if (sub) {
                    snprintf(sub, len, "%s/%s", path, names[i]->d_name);
                    if (stat(sub, &st) == 0 && S_ISREG(st.st_mode) &&
                        fuzz_file(sub, count) != 0)
                        rc = -1;
                    free(sub);
                }
            }
            free(names[i]);
        }
        free(names);
        return rc;
    }
    return fuzz_file(path, count);
}

int main(int argc, char **argv)
{
    long count = 0;
    int rc = 0;
#ifdef __AFL_FUZZ_TESTCASE_LEN
    if (argc < 2) {
        unsigned char *buf;
        __AFL_INIT();
        buf = __AFL_FUZZ_TESTCASE_BUF;
        while (__AFL_LOOP(10000))
            fuzz_run(buf, (size_t)__AFL_FUZZ_TESTCASE_LEN);
        return 0;
    }
#endif
    if (argc < 2) {
        fprintf(stderr, "usage: %s FILE-OR-DIRECTORY...\n", argv[0]);
        return 2;
    }
    for (int i = 1; i < argc; i++)
        if (fuzz_path(argv[i], &count) != 0)
            rc = 1;
    printf("%s: %ld inputs replayed\n", argv[0], count);
    if (count == 0)
        rc = 1; /* an empty corpus tests nothing */
    return rc;
}
