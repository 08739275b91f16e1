#!/usr/bin/env python3
"""Issue 14's defects, each as a regression test through the fpeg command:

  - a full disk during the final HDF5 write (sweep and optimize -o), the
    journal filling the disk, a read-only output directory: a message and
    exit 1, no OUT.h5 or OUT.h5.tmp, the journal resumable (item 2);
  - --resume refuses a journal of another build, naming what differs (5);
  - option messages name the option (7); values print unrounded (8);
  - CR-only, LF and CRLF cases CSVs read alike (9);
  - a {from, to, num} axis that repeats points, non-regular and oversized
    spec and CSV files are refused with FILE:LINE:COL or FILE (10);
  - --resume of a completed run says so (exit 0); a SIGTERM during the final
    write lets it finish (exit 0).

The full-disk cases mount a small tmpfs (CI runs as root); where mounting
is not allowed they print SKIP for that part and the injected write
failures of test_fault.py stand in for them.
"""
import os
import shutil
import stat
import struct
import subprocess
import sys
import tempfile

import h5py

from fpeg_testlib import FAILS, OPT_SPEC, check, h5_content as data, tmp_files as leftovers

BIN = os.environ.get("FPEG_BIN", "build/fpeg")
FAULT = os.environ.get("FPEG_FAULT_BIN", "build/tests/fpeg_fault")
TMP = os.environ.get("FPEG_TEST_TMP") or tempfile.mkdtemp(prefix="fpeg_rel_")
os.makedirs(TMP, exist_ok=True)


def fpeg(*args, cwd=None, binary=None, env=None, timeout=120):
    e = dict(os.environ)
    e.pop("FPEG_FAULT", None)
    if env:
        e.update(env)
    return subprocess.run([binary or BIN, *args], cwd=cwd or TMP, env=e,
                          capture_output=True, text=True, timeout=timeout)


def write(name, text, d=None):
    path = os.path.join(d or TMP, name)
    with open(path, "w", newline="") as f:
        f.write(text)
    return path


SMALL = """model: otto
axes:
  stroke: {from: 30 mm, to: 40 mm, num: 4}
  load:   {values: [200, 395, 600]}
"""

OPT = OPT_SPEC


def options():
    spec = write("opt_words.yaml", SMALL)
    p = fpeg("run", "--model", "otto", "-Zq")
    check(p.returncode == 2 and "'-Z'" in p.stderr and "otto" not in p.stderr,
          "run -Zq names -Z: %r" % p.stderr)
    p = fpeg("optimize", "-k1", spec)
    check(p.returncode == 2 and "'-k'" in p.stderr and "'optimize'" not in p.stderr,
          "optimize -k1 names -k: %r" % p.stderr)
    p = fpeg("sweep", "--bogus=3", spec)
    check(p.returncode == 2 and "'--bogus'" in p.stderr, "--bogus=3: %r" % p.stderr)
    p = fpeg("sweep", spec, "-qo")
    check(p.returncode == 2 and "'-o' requires an argument" in p.stderr,
          "-qo: %r" % p.stderr)


def digits():
    p = fpeg("run", "--model", "otto", "--set", "eta_comb=1.0000001")
    check(p.returncode == 2 and "(got 1.0000001)" in p.stderr, "eta_comb: %r" % p.stderr)
    p = fpeg("run", "--model", "otto", "--set", "gamma=0.99999999999999989")
    check(p.returncode == 2 and "(got 0.9999999999999999)" in p.stderr,
          "gamma: %r" % p.stderr)
    p = fpeg("run", "--model", "otto", "--set", "mass=-0.5")
    check(p.returncode == 2 and "(got -0.5 kg)" in p.stderr, "mass: %r" % p.stderr)


def line_ends():
    rows = ["stroke[mm], load", "30, 200", "35, 395", "# a comment", "", "38, 600"]
    results = {}
    for name, eol in (("lf", "\n"), ("crlf", "\r\n"), ("cr", "\r")):
        write("ends_%s.csv" % name, eol.join(rows) + eol)
        spec = write("ends_%s.yaml" % name, "model: otto\ncases: ends_%s.csv\n" % name)
        p = fpeg("sweep", spec, "-o", "ends_%s.h5" % name, "--force", "-q")
        check(p.returncode == 0, "%s CSV: exit %d %r" % (name, p.returncode, p.stderr))
        if p.returncode == 0:
            with h5py.File(os.path.join(TMP, "ends_%s.h5" % name)) as f:
                results[name] = (f["stroke"][()].tolist(), f["load"][()].tolist(),
                                 f["power"][()].tobytes())
    check(len(results) == 3 and results["lf"] == results["crlf"] == results["cr"],
          "CR, LF, CRLF give the same cases: %r" % {k: v[:2] for k, v in results.items()})
    if "cr" in results:
        check(results["cr"][0] == [0.03, 0.035, 0.038], "three rows: %r" % (results["cr"][:1],))
    # A bad cell on the third line of a CR-only file is reported there.
    write("ends_bad.csv", "stroke[mm]\r30\rthirty\r")
    spec = write("ends_bad.yaml", "model: otto\ncases: ends_bad.csv\n")
    p = fpeg("sweep", "check", spec)
    check(p.returncode == 2 and "ends_bad.csv:3:1:" in p.stderr, "CR line numbers: %r" % p.stderr)


def inputs():
    spec = write("dup_range.yaml", "model: otto\naxes:\n"
                 "  stroke: {from: 0.03, to: 0.030000000000000006, num: 5}\n")
    p = fpeg("sweep", "check", spec)
    check(p.returncode == 2 and "dup_range.yaml:3:55:" in p.stderr and "repeat" in p.stderr
          and "0.030000000000000006" in p.stderr, "repeated points: %r" % p.stderr)
    spec = write("ok_range.yaml", "model: otto\naxes:\n"
                 "  stroke: {from: 0.03, to: 0.030000000000001, num: 5}\n")
    p = fpeg("sweep", "check", spec)
    check(p.returncode == 0 and "stroke                  5" in p.stdout,
          "a narrow range of distinct points runs: %r" % (p.stderr or p.stdout[:400]))
    # Non-regular files: refused at once, nothing read.
    spec = write("zero.yaml", "model: otto\ncases: /dev/zero\n")
    p = fpeg("sweep", "check", spec, timeout=30)
    check(p.returncode == 2 and "zero.yaml:2:8:" in p.stderr and "not a regular file" in p.stderr,
          "cases: /dev/zero: %r" % p.stderr)
    fifo = os.path.join(TMP, "pipe.csv")
    if os.path.exists(fifo):
        os.remove(fifo)
    os.mkfifo(fifo)
    spec = write("fifo.yaml", "model: otto\ncases: pipe.csv\n")
    p = fpeg("sweep", "check", spec, timeout=30)
    check(p.returncode == 2 and "not a regular file" in p.stderr, "cases: FIFO: %r" % p.stderr)
    p = fpeg("sweep", "check", fifo, timeout=30)
    check(p.returncode == 2 and "cannot read the spec: not a regular file" in p.stderr,
          "spec FIFO: %r" % p.stderr)
    p = fpeg("sweep", "check", TMP)
    check(p.returncode == 2 and "is a directory" in p.stderr, "spec directory: %r" % p.stderr)
    # Size limits (sparse files: no disk used).
    big = os.path.join(TMP, "big.yaml")
    with open(big, "w") as f:
        f.write("model: otto\n")
        f.truncate((64 << 20) + 1)
    p = fpeg("sweep", "check", big)
    check(p.returncode == 2 and "larger than the limit of 64 MiB" in p.stderr,
          "spec over 64 MiB: %r" % p.stderr)
    with open(os.path.join(TMP, "big.csv"), "w") as f:
        f.write("stroke\n0.03\n")
        f.truncate((1 << 30) + 1)
    spec = write("bigcsv.yaml", "model: otto\ncases: big.csv\n")
    p = fpeg("sweep", "check", spec)
    check(p.returncode == 2 and "bigcsv.yaml:2:8:" in p.stderr and
          "larger than the limit of 1024 MiB" in p.stderr, "CSV over 1 GiB: %r" % p.stderr)
    os.remove(os.path.join(TMP, "big.csv"))
    os.remove(big)


def completed_and_signals():
    d = os.path.join(TMP, "done")
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    write("s.yaml", SMALL, d)
    p = fpeg("sweep", "s.yaml", "-o", "s.h5", "-q", cwd=d)
    check(p.returncode == 0, "sweep: %r" % p.stderr)
    p = fpeg("sweep", "s.yaml", "-o", "s.h5", "--resume", cwd=d)
    check(p.returncode == 0 and "'s.h5' is complete; nothing to resume" in p.stderr,
          "resume of a complete run: exit %d %r" % (p.returncode, p.stderr))
    write("other.yaml", SMALL + "# another spec\n", d)
    p = fpeg("sweep", "other.yaml", "-o", "s.h5", "--resume", cwd=d)
    check(p.returncode == 2 and "not the output of this spec" in p.stderr,
          "resume onto another spec's file: exit %d %r" % (p.returncode, p.stderr))
    ref = data(os.path.join(d, "s.h5"))
    # SIGTERM at the 3rd HDF5 call of the final write: the write finishes.
    os.remove(os.path.join(d, "s.h5"))
    p = fpeg("sweep", "s.yaml", "-o", "s.h5", cwd=d, binary=FAULT,
             env={"FPEG_FAULT": "term:3"})
    check(p.returncode == 0 and "SIGTERM arrived while writing 's.h5'" in p.stderr,
          "SIGTERM in the final write: exit %d %r" % (p.returncode, p.stderr))
    check(os.path.exists(os.path.join(d, "s.h5")) and data(os.path.join(d, "s.h5")) == ref,
          "SIGTERM in the final write: the file is complete")
    check(sorted(os.listdir(d)) == ["other.yaml", "s.h5", "s.yaml"],
          "SIGTERM in the final write: nothing left: %r" % os.listdir(d))
    # The same for fpeg optimize: the file is written, exit 0, no tmp left.
    write("o.yaml", OPT, d)
    p = fpeg("optimize", "o.yaml", "-o", "o.h5", cwd=d, binary=FAULT,
             env={"FPEG_FAULT": "term:2"})
    check(p.returncode == 0 and os.path.exists(os.path.join(d, "o.h5")) and
          not leftovers(d), "optimize, SIGTERM in the final write: exit %d %r %r" %
          (p.returncode, p.stderr[-200:], os.listdir(d)))


def fnv1a(b):
    h = 14695981039346656037
    for x in b:
        h = ((h ^ x) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


# Journal header (format 4, journal.c): the build's identity follows the
# integrator settings: version[32], git describe[64], flags[192],
# defaults_sha256[64].  Offsets from where the version field starts.
J_VERSION, J_GIT, J_FLAGS, J_DEFAULTS = (0, 32), (32, 64), (96, 192), (288, 64)
VERSION = fpeg("--version").stdout.split()[1].encode()


def build_at(b):
    """Offset of the version field: after the two sha256 fields (168)."""
    return b.index(VERSION + b"\0", 168)


def patch_journal(src, dst, field, value):
    b = bytearray(open(src, "rb").read())
    check(struct.unpack_from("=I", b, 8)[0] == 4, "journal format 4")
    hsize = struct.unpack_from("=I", b, 16)[0]
    off, n = field
    off += build_at(b)
    b[off:off + n] = value.ljust(n, b"\0")[:n]
    struct.pack_into("=Q", b, hsize - 8, fnv1a(b[:hsize - 8]))
    open(dst, "wb").write(b)


def build_check():
    d = os.path.join(TMP, "build")
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    write("s.yaml", SMALL, d)
    # A whole journal whose output was not written: the final rename fails.
    p = fpeg("sweep", "s.yaml", "-o", "s.h5", "-q", cwd=d, binary=FAULT,
             env={"FPEG_FAULT": "rename:1"})
    j = os.path.join(d, "s.h5.partial")
    check(p.returncode == 1 and os.path.exists(j), "a journal: %r" % p.stderr)
    if not os.path.exists(j):
        return
    keep = j + ".keep"
    shutil.copy(j, keep)
    b = open(j, "rb").read()
    at = build_at(b)
    check(b[at + J_DEFAULTS[0]:at + J_DEFAULTS[0] + 64].isalnum() and
          b"engine" in b[at + J_FLAGS[0]:at + J_FLAGS[0] + 192],
          "the journal holds the build's identity")
    for field, value, name in ((J_DEFAULTS, b"0" * 64, "parameter defaults"),
                               (J_VERSION, b"0.0.9", "fpeg version '0.0.9'"),
                               (J_FLAGS, b"gcc 1.0 -O fast-math", "build flags"),
                               (J_GIT, b"v0-1-gdeadbee", "git describe")):
        patch_journal(keep, j, field, value)
        p = fpeg("sweep", "s.yaml", "-o", "s.h5", "--resume", cwd=d, binary=FAULT)
        check(p.returncode == 2 and "another build of fpeg" in p.stderr and name in p.stderr
              and "--force" in p.stderr and not os.path.exists(os.path.join(d, "s.h5")),
              "other build (%s) refused: exit %d %r" % (name, p.returncode, p.stderr))
    # --force starts over; the untouched journal resumes.
    p = fpeg("sweep", "s.yaml", "-o", "s.h5", "--force", "-q", cwd=d, binary=FAULT)
    check(p.returncode == 0, "--force after a refused journal: %r" % p.stderr)
    os.remove(os.path.join(d, "s.h5"))
    shutil.copy(keep, j)
    p = fpeg("sweep", "s.yaml", "-o", "s.h5", "--resume", cwd=d, binary=FAULT)
    check(p.returncode == 0 and "12 of 12 cases done" in p.stderr,
          "the same build resumes: %r" % p.stderr)


def mount_tmpfs(path, opts):
    os.makedirs(path, exist_ok=True)
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", opts, "tmpfs", path],
                       capture_output=True, text=True)
    return p.returncode == 0


def umount(path):
    subprocess.run(["umount", path], capture_output=True)


def fill(d, leave):
    """Fills the file system of d until about `leave` bytes are free."""
    st = os.statvfs(d)
    free = st.f_bavail * st.f_frsize
    with open(os.path.join(d, "filler"), "wb") as f:
        f.write(b"\0" * max(0, free - leave))


def full_disk():
    mnt = os.path.join(TMP, "tiny")
    if not mount_tmpfs(mnt, "size=2m"):
        print("SKIP: cannot mount a tmpfs here (not root?): full-disk cases")
        return
    try:
        ref_dir = os.path.join(TMP, "ref")
        os.makedirs(ref_dir, exist_ok=True)
        write("s.yaml", SMALL, ref_dir)
        p = fpeg("sweep", "s.yaml", "-o", "s.h5", "-q", "--force", cwd=ref_dir)
        ref = data(os.path.join(ref_dir, "s.h5"))
        size = os.path.getsize(os.path.join(ref_dir, "s.h5"))
        write("s.yaml", SMALL, mnt)
        # Room for the journal, not for the file (issue 14: exit 139).
        fill(mnt, size // 2)
        p = fpeg("sweep", "s.yaml", "-o", "s.h5", "-q", cwd=mnt)
        check(p.returncode == 1 and "No space left on device" in p.stderr,
              "full disk at the final write: exit %d %r" % (p.returncode, p.stderr))
        check(not os.path.exists(os.path.join(mnt, "s.h5")) and not leftovers(mnt),
              "full disk: no output, no tmp: %r" % os.listdir(mnt))
        check(os.path.exists(os.path.join(mnt, "s.h5.partial")), "full disk: the journal stays")
        os.remove(os.path.join(mnt, "filler"))
        p = fpeg("sweep", "s.yaml", "-o", "s.h5", "--resume", cwd=mnt)
        check(p.returncode == 0 and data(os.path.join(mnt, "s.h5")) == ref,
              "full disk: --resume completes: %r" % p.stderr)
        check(sorted(os.listdir(mnt)) == ["s.h5", "s.yaml"], "resumed: %r" % os.listdir(mnt))
        # The journal itself fills the disk.
        os.remove(os.path.join(mnt, "s.h5"))
        fill(mnt, 0)
        p = fpeg("sweep", "s.yaml", "-o", "s.h5", "-q", cwd=mnt)
        check(p.returncode == 1 and "No space left on device" in p.stderr and
              not os.path.exists(os.path.join(mnt, "s.h5")) and not leftovers(mnt),
              "full disk at the journal: exit %d %r %r" % (p.returncode, p.stderr, os.listdir(mnt)))
        os.remove(os.path.join(mnt, "filler"))
        for n in os.listdir(mnt):
            if n.startswith("s.h5"):
                os.remove(os.path.join(mnt, n))
        # fpeg optimize -o on a full disk.
        write("o.yaml", OPT, mnt)
        fill(mnt, 4096)
        p = fpeg("optimize", "o.yaml", "-o", "o.h5", cwd=mnt)
        check(p.returncode == 1 and "No space left on device" in p.stderr,
              "optimize on a full disk: exit %d %r" % (p.returncode, p.stderr))
        check(not os.path.exists(os.path.join(mnt, "o.h5")) and not leftovers(mnt),
              "optimize on a full disk: nothing left: %r" % os.listdir(mnt))
    finally:
        umount(mnt)


LARGE = """model: linear
axes:
  p_intake: {from: 1 bar, to: 2 bar, num: 600}
  stroke:   {from: 30 mm, to: 40 mm, num: 500}
"""


def full_disk_large():
    """A file too large to build in memory (issue 12) is built by HDF5 on the
    disk once its space is reserved: a disk too small for it fails there,
    with the message, before HDF5 writes anything."""
    mnt = os.path.join(TMP, "small")
    if not mount_tmpfs(mnt, "size=200m"):
        print("SKIP: cannot mount a tmpfs here (not root?): large full-disk case")
        return
    try:
        write("l.yaml", LARGE, mnt)
        fill(mnt, 100 << 20)  # the 70 MB journal fits, the 80 MB reserve not
        p = fpeg("sweep", "l.yaml", "-o", "l.h5", "-q", cwd=mnt)
        check(p.returncode == 1 and "No space left on device" in p.stderr and
              "reserve" in p.stderr,
              "large file, full disk: exit %d %r" % (p.returncode, p.stderr))
        check(not os.path.exists(os.path.join(mnt, "l.h5")) and not leftovers(mnt),
              "large file, full disk: no output, no tmp: %r" % os.listdir(mnt))
        os.remove(os.path.join(mnt, "filler"))
        os.remove(os.path.join(mnt, "l.h5.partial"))
        p = fpeg("sweep", "l.yaml", "-o", "l.h5", "-q", cwd=mnt)
        import h5py
        ok = p.returncode == 0
        if ok:
            with h5py.File(os.path.join(mnt, "l.h5"), "r") as f:
                ok = f["f"].shape == (600, 500) and f["status"].shape == (600, 500)
        check(ok, "large file on a free disk: exit %d %r" % (p.returncode, p.stderr))
    finally:
        umount(mnt)


def read_only():
    mnt = os.path.join(TMP, "ro")
    if os.geteuid() == 0:
        if not mount_tmpfs(mnt, "size=1m,ro"):
            print("SKIP: cannot mount a read-only tmpfs here")
            return
    else:
        os.makedirs(mnt, exist_ok=True)
        os.chmod(mnt, stat.S_IRUSR | stat.S_IXUSR)
    try:
        spec = write("ro.yaml", SMALL)
        p = fpeg("sweep", spec, "-o", os.path.join(mnt, "s.h5"), "-q")
        check(p.returncode == 1 and ("Read-only file system" in p.stderr or
                                     "Permission denied" in p.stderr),
              "read-only directory: exit %d %r" % (p.returncode, p.stderr))
        check(os.listdir(mnt) == [], "read-only directory: nothing there")
        opt = write("ro_opt.yaml", OPT)
        p = fpeg("optimize", opt, "-o", os.path.join(mnt, "o.h5"))
        check(p.returncode == 1 and ("Read-only file system" in p.stderr or
                                     "Permission denied" in p.stderr),
              "optimize into a read-only directory: exit %d %r" % (p.returncode, p.stderr))
    finally:
        if os.geteuid() == 0:
            umount(mnt)
        else:
            os.chmod(mnt, stat.S_IRWXU)


def main():
    os.makedirs(TMP, exist_ok=True)
    options()
    digits()
    line_ends()
    inputs()
    completed_and_signals()
    build_check()
    full_disk()
    full_disk_large()
    read_only()
    print("test_reliability: %d failed checks" % len(FAILS))
    return 1 if len(FAILS) else 0


if __name__ == "__main__":
    sys.exit(main())
