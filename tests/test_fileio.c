/* The file-I/O module (src/fileio.h) and the writers on top of it: no file
 * is ever written through a symbolic link.  A victim file stands behind
 * every link; its contents must come through untouched.
 * Scratch files go to $FPEG_TEST_TMP (default /tmp/fpeg_test_fileio). */
#define _DEFAULT_SOURCE

#include <errno.h>
#include <fcntl.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fileio.h"
#include "fpeg/error.h"
#include "fpeg/h5out.h"
#include "journal.h"
#include "testutil.h"

#define VICTIM_TEXT "victim: must stay as it is\n"

static char dir[1024];

static void path_in(char *out, size_t len, const char *name)
{
    snprintf(out, len, "%s/%s", dir, name);
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "cannot write %s: %s\n", path, strerror(errno));
        exit(1);
    }
    fputs(text, f);
    fclose(f);
}

/* 1 when path holds exactly text. */
static int holds(const char *path, const char *text)
{
    char buf[4096];
    FILE *f = fopen(path, "r");
    size_t n;
    if (!f)
        return 0;
    n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return strcmp(buf, text) == 0;
}

static int is_link(const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0 && S_ISLNK(st.st_mode);
}

static int tmp_count(const char *path)
{
    return fpeg_test_tmp_files(path);
}

/* A victim file and a link to it at `link`. */
static void plant(const char *victim, const char *link)
{
    write_text(victim, VICTIM_TEXT);
    unlink(link);
    if (symlink(victim, link) != 0) {
        fprintf(stderr, "symlink %s: %s\n", link, strerror(errno));
        exit(1);
    }
}

static void test_tmp_commit(void)
{
    char path[1100], victim[1100], guess[1200], err[512];
    fpeg_fileio_tmp t;
    path_in(path, sizeof path, "out.txt");
    path_in(victim, sizeof victim, "victim1.txt");
    unlink(path);
    /* The first name the module would try is a link to the victim. */
    snprintf(guess, sizeof guess, "%s.tmp.%ld.0", path, (long)getpid());
    plant(victim, guess);
    CHECK(fpeg_fileio_tmp_open(&t, path, err, sizeof err) == FPEG_OK, "%s",
          err);
    CHECK(strcmp(t.tmp, guess) != 0, "the link's name was taken: %s", t.tmp);
    CHECK(fpeg_fileio_tmp_same(&t, t.fd), "identity of the fresh file");
    CHECK(fpeg_fileio_pwrite_all(t.fd, "new data\n", 9, 0) == 0, "write");
    CHECK(fpeg_fileio_tmp_commit(&t, err, sizeof err) == FPEG_OK, "%s", err);
    CHECK(t.tmp == NULL && t.fd == -1, "released after commit");
    CHECK(holds(path, "new data\n"), "output written");
    CHECK(holds(victim, VICTIM_TEXT), "victim untouched");
    CHECK(is_link(guess), "the link itself left alone");
    unlink(guess);
    CHECK(tmp_count(path) == 0, "no temporary file left");

    /* Discard removes the temporary file, keeps an existing output. */
    CHECK(fpeg_fileio_tmp_open(&t, path, err, sizeof err) == FPEG_OK, "%s",
          err);
    fpeg_fileio_tmp_discard(&t);
    CHECK(tmp_count(path) == 0, "discard removes the temporary file");
    CHECK(holds(path, "new data\n"), "output kept after a discard");
    fpeg_fileio_tmp_discard(&t); /* twice: a no-op */

    /* A directory that does not exist: EIO, the name in the message. */
    path_in(path, sizeof path, "no/such/dir/out.txt");
    CHECK(fpeg_fileio_tmp_open(&t, path, err, sizeof err) == FPEG_EIO &&
              strstr(err, "no/such/dir/out.txt.tmp"),
          "missing directory: '%s'", err);
}

static void test_open_regular(void)
{
    char path[1100], victim[1100], err[512];
    int fd;
    path_in(path, sizeof path, "regular.txt");
    path_in(victim, sizeof victim, "victim2.txt");
    write_text(path, "x");
    CHECK(fpeg_fileio_open_regular(path, O_RDWR, "journal", &fd, err,
                                   sizeof err) == FPEG_OK,
          "%s", err);
    if (fd >= 0)
        close(fd);
    plant(victim, path);
    CHECK(fpeg_fileio_open_regular(path, O_RDWR | O_CREAT, "journal", &fd, err,
                                   sizeof err) == FPEG_EBADFILE &&
              fd == -1 && strstr(err, "symbolic link"),
          "a link refused: '%s'", err);
    CHECK(holds(victim, VICTIM_TEXT), "victim untouched");
    unlink(path);
    mkdir(path, 0755);
    CHECK(fpeg_fileio_open_regular(path, O_RDONLY, "journal", &fd, err,
                                   sizeof err) == FPEG_EBADFILE &&
              strstr(err, "not a regular file"),
          "a directory refused: '%s'", err);
    rmdir(path);
    CHECK(mkfifo(path, 0644) == 0, "mkfifo");
    CHECK(fpeg_fileio_open_regular(path, O_RDWR, "journal", &fd, err,
                                   sizeof err) == FPEG_EBADFILE,
          "a FIFO refused without blocking: '%s'", err);
    unlink(path);
    CHECK(fpeg_fileio_open_regular(path, O_RDWR, "journal", &fd, err,
                                   sizeof err) == FPEG_EIO &&
              strstr(err, "cannot open journal"),
          "missing: '%s'", err);
    CHECK(fpeg_fileio_remove(path, "journal", err, sizeof err) == FPEG_OK,
          "removing a missing file: %s", err);
}

static void test_journal_link(void)
{
    char path[1100], victim[1100], err[512];
    fpeg_journal_info in, out;
    int rc = 0;
    memset(&in, 0, sizeof in);
    snprintf(in.spec_sha256, sizeof in.spec_sha256, "%064d", 0);
    in.ncases = 3;
    path_in(path, sizeof path, "j.partial");
    path_in(victim, sizeof victim, "victim3.txt");
    plant(victim, path);
    fpeg_journal *j = fpeg_journal_create(path, &in, &rc, err, sizeof err);
    CHECK(!j && rc == FPEG_EBADFILE && strstr(err, "symbolic link"),
          "create through a link: rc %d '%s'", rc, err);
    fpeg_journal_close(j);
    j = fpeg_journal_open(path, &out, &rc, err, sizeof err);
    CHECK(!j && rc == FPEG_EBADFILE, "open through a link: rc %d '%s'", rc,
          err);
    fpeg_journal_close(j);
    CHECK(holds(victim, VICTIM_TEXT), "victim untouched");
    CHECK(is_link(path), "the link left alone");
    unlink(path);
}

static void test_h5_link(void)
{
    char path[1100], victim[1100], guess[1200], err[512];
    double stroke[2] = {0.03, 0.035};
    fpeg_h5_coord ax = {"stroke", FPEG_DIM_LENGTH, "stroke", 2, stroke};
    fpeg_h5_layout lay;
    fpeg_result res[2];
    memset(&lay, 0, sizeof lay);
    memset(res, 0, sizeof res);
    lay.kind = FPEG_H5_GRID;
    lay.ndims = 1;
    lay.dims = &ax;
    lay.model = FPEG_MODEL_OTTO;
    path_in(path, sizeof path, "map.h5");
    path_in(victim, sizeof victim, "victim4.txt");
    unlink(path);
    /* The old fixed name and the first unique name both link to the
     * victim. */
    snprintf(guess, sizeof guess, "%s.tmp", path);
    plant(victim, guess);
    snprintf(guess, sizeof guess, "%s.tmp.%ld.0", path, (long)getpid());
    plant(victim, guess);
    CHECK(fpeg_h5_write_sweep(path, &lay, res, NULL, err, sizeof err) ==
              FPEG_OK,
          "%s", err);
    CHECK(holds(victim, VICTIM_TEXT), "victim untouched");
    CHECK(!is_link(path), "the output is a file of its own");
    unlink(guess);
    snprintf(guess, sizeof guess, "%s.tmp", path);
    CHECK(is_link(guess), "the old-style link left alone");
    unlink(guess);
    CHECK(tmp_count(path) == 0, "no temporary file left");
}

int main(void)
{
    const char *env = getenv("FPEG_TEST_TMP");
    snprintf(dir, sizeof dir, "%s",
             env && env[0] ? env : "/tmp/fpeg_test_fileio");
    mkdir(dir, 0755);
    test_tmp_commit();
    test_open_regular();
    test_journal_link();
    test_h5_link();
    return fpeg_test_finish("test_fileio");
}
