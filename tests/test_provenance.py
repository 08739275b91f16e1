"""Provenance in every output file (issue 13 item 14): a sweep file and an
optimizer file written by the fpeg program carry the root attributes host,
cpu_isa, compiler, hdf5_version, nlopt_version and libyaml_version (the list
is read from include/fpeg/buildinfo.h, so it cannot drift), each non-empty
and true of this machine: the host name, an instruction-set variant this
CPU can run, and the run-time library versions Debian's pkg-config names.
"""
import os
import re
import socket
import subprocess
import sys

import h5py

FAILS = []


def check(cond, msg):
    if not cond:
        FAILS.append(msg)
        print("FAILED:", msg)


def source_dir():
    return os.environ.get("FPEG_SOURCE_DIR") or os.path.dirname(
        os.path.dirname(os.path.abspath(__file__)))


def buildinfo_fields():
    with open(os.path.join(source_dir(), "include", "fpeg", "buildinfo.h")) as f:
        text = f.read()
    m = re.search(r"#define FPEG_BUILDINFO_LIST\(X\)(.*?)\n\s*\n", text, re.S)
    fields = re.findall(r"X\((\w+),", m.group(1))
    assert len(fields) >= 6, fields
    return fields


def pc_version(module):
    p = subprocess.run(["pkg-config", "--modversion", module], capture_output=True, text=True)
    return p.stdout.strip() if p.returncode == 0 else None


def cpu_flags():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return None


def check_file(path, tag, fields):
    with h5py.File(path, "r") as f:
        a = {k: (v.decode() if isinstance(v, bytes) else str(v)) for k, v in f.attrs.items()}
    for name in fields:
        check(name in a and a[name].strip() and a[name] != "unknown",
              "%s: attribute %s = %r" % (tag, name, a.get(name)))
    check(a.get("host") == socket.gethostname(),
          "%s: host %r, this machine is %r" % (tag, a.get("host"), socket.gethostname()))
    isa = a.get("cpu_isa", "")
    check(isa in ("x86-64-v4 (AVX-512)", "x86-64-v3 (AVX2)", "default (SSE2)", "default"),
          "%s: cpu_isa %r" % (tag, isa))
    flags = cpu_flags()
    if flags is not None and "sse2" in flags:
        # The variant that ran must be one this CPU executes, and the best.
        v4 = {"avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"} <= flags
        v3 = {"avx2", "fma", "bmi1", "bmi2", "movbe", "f16c"} <= flags
        if not v3:
            check(isa.startswith("default"), "%s: cpu_isa %r without AVX2" % (tag, isa))
        if not v4:
            check(not isa.startswith("x86-64-v4"), "%s: cpu_isa %r without AVX-512" % (tag, isa))
        if v4:
            check(isa.startswith("x86-64-v4"), "%s: cpu_isa %r on an AVX-512 CPU" % (tag, isa))
    check(re.search(r"\d+\.\d+", a.get("compiler", "")), "%s: compiler %r" % (tag, a.get("compiler")))
    for attr, module in (("hdf5_version", "hdf5-serial"), ("nlopt_version", "nlopt"),
                         ("libyaml_version", "yaml-0.1")):
        want = pc_version(module)
        if want:
            check(a.get(attr) == want, "%s: %s %r, pkg-config %s says %r"
                  % (tag, attr, a.get(attr), module, want))


def main():
    exe = os.environ.get("FPEG_BIN")
    if not exe:
        sys.exit("FPEG_BIN not set")
    tmp = os.environ.get("FPEG_TEST_TMP") or "/tmp/fpeg_test_provenance"
    os.makedirs(tmp, exist_ok=True)
    fields = buildinfo_fields()

    sweep = os.path.join(tmp, "sweep.yaml")
    with open(sweep, "w") as f:
        f.write("model: otto\nparameters: {eta_comb: 0.5}\n"
                "axes:\n  stroke: {from: 30 mm, to: 34 mm, num: 3}\n")
    out = os.path.join(tmp, "sweep.h5")
    p = subprocess.run([exe, "sweep", sweep, "-o", out, "--force", "--quiet"],
                       capture_output=True, text=True)
    check(p.returncode == 0, "fpeg sweep: rc %d: %s" % (p.returncode, p.stderr))
    if p.returncode == 0:
        check_file(out, "sweep", fields)

    opt = os.path.join(tmp, "opt.yaml")
    with open(opt, "w") as f:
        f.write("model: otto\nparameters: {eta_comb: 0.5}\n"
                "optimize:\n  maximize: power\n"
                "  variables:\n    load: {from: 300, to: 500}\n"
                "  max_evals: 12\n")
    out = os.path.join(tmp, "opt.h5")
    p = subprocess.run([exe, "optimize", opt, "-o", out, "--force"],
                       capture_output=True, text=True)
    check(p.returncode in (0, 1) and os.path.exists(out),
          "fpeg optimize: rc %d: %s" % (p.returncode, p.stderr))
    if os.path.exists(out):
        check_file(out, "optimize", fields)

    if FAILS:
        print("test_provenance: %d failed" % len(FAILS))
        return 1
    print("test_provenance: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
