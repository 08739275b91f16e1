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


def buildinfo_fields():
    with open(os.path.join(os.environ["FPEG_SOURCE_DIR"], "include", "fpeg", "buildinfo.h")) as f:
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


def problems(path, tag, fields):
    """What is wrong with the provenance of one file, as messages."""
    out = []

    def check(cond, msg):
        if not cond:
            out.append("%s: %s" % (tag, msg))

    with h5py.File(path, "r") as f:
        a = {k: (v.decode() if isinstance(v, bytes) else str(v)) for k, v in f.attrs.items()}
    for name in fields:
        check(name in a and a[name].strip() and a[name] != "unknown",
              "attribute %s = %r" % (name, a.get(name)))
    check(a.get("host") == socket.gethostname(),
          "host %r, this machine is %r" % (a.get("host"), socket.gethostname()))
    isa = a.get("cpu_isa", "")
    check(isa in ("x86-64-v4 (AVX-512)", "x86-64-v3 (AVX2)", "default (SSE2)", "default"),
          "cpu_isa %r" % isa)
    flags = cpu_flags()
    if flags is not None and "sse2" in flags:
        # The variant that ran is the best this CPU executes: the ISA levels
        # of the x86-64 psABI, as /proc/cpuinfo names the features.
        v2 = {"cx16", "lahf_lm", "popcnt", "sse4_1", "sse4_2", "ssse3"}
        v3 = v2 | {"avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "abm", "movbe", "xsave"}
        v4 = v3 | {"avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"}
        want = ("x86-64-v4" if v4 <= flags else "x86-64-v3" if v3 <= flags else "default")
        check(isa.startswith(want), "cpu_isa %r, but this CPU's best level is %s" % (isa, want))
    check(re.search(r"\d+\.\d+", a.get("compiler", "")), "compiler %r" % a.get("compiler"))
    for attr, module in (("hdf5_version", "hdf5-serial"), ("nlopt_version", "nlopt"),
                         ("libyaml_version", "yaml-0.1")):
        want = pc_version(module)
        if want:
            check(a.get(attr) == want, "%s %r, pkg-config %s says %r"
                  % (attr, a.get(attr), module, want))
    return out


def run(args, tmp):
    p = subprocess.run(args, capture_output=True, text=True, cwd=tmp)
    return p.returncode, p.stderr


def main():
    exe = os.environ["FPEG_BIN"]
    tmp = os.environ.get("FPEG_TEST_TMP") or "/tmp/fpeg_test_provenance"
    os.makedirs(tmp, exist_ok=True)
    fields = buildinfo_fields()
    fails = []

    with open(os.path.join(tmp, "sweep.yaml"), "w") as f:
        f.write("model: otto\nparameters: {eta_comb: 0.5}\n"
                "axes:\n  stroke: {from: 30 mm, to: 34 mm, num: 3}\n")
    rc, err = run([exe, "sweep", "sweep.yaml", "-o", "sweep.h5", "--force", "--quiet"], tmp)
    if rc == 0:
        fails += problems(os.path.join(tmp, "sweep.h5"), "sweep", fields)
    else:
        fails.append("fpeg sweep: rc %d: %s" % (rc, err))

    with open(os.path.join(tmp, "opt.yaml"), "w") as f:
        f.write("model: otto\nparameters: {eta_comb: 0.5}\n"
                "optimize:\n  maximize: power\n"
                "  variables:\n    load: {from: 300, to: 500}\n"
                "  max_evals: 12\n")
    rc, err = run([exe, "optimize", "opt.yaml", "-o", "opt.h5", "--force"], tmp)
    if rc in (0, 1) and os.path.exists(os.path.join(tmp, "opt.h5")):
        fails += problems(os.path.join(tmp, "opt.h5"), "optimize", fields)
    else:
        fails.append("fpeg optimize: rc %d: %s" % (rc, err))

    for msg in fails:
        print("FAILED:", msg)
    print("test_provenance: %d failed" % len(fails) if fails else "test_provenance: all checks passed")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
