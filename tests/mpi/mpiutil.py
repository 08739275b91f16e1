"""What the MPI tests share: check() and its failures, the binaries, the
scratch directory, an environment that lets OpenMPI run as root (as CI
does) and no launcher variables of an outer job."""
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from fpeg_testlib import FAILS, check  # noqa: E402,F401


def finish():
    if FAILS:
        print(f"{len(FAILS)} checks failed")
        sys.exit(1)
    print("all checks passed")


BIN = os.environ["FPEG_BIN"]
MPIEXEC = os.environ.get("FPEG_MPIEXEC") or "mpiexec"
SRC = os.environ.get("FPEG_SOURCE_DIR") or os.path.dirname(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1",
           OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
for _k in ("OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"):
    ENV.pop(_k, None)


def scratch(default):
    tmp = os.environ.get("FPEG_TEST_TMP", default)
    os.makedirs(tmp, exist_ok=True)
    return tmp


def mpirun(n, args):
    """mpiexec -np n [--oversubscribe past 2] fpeg ARGS."""
    return [MPIEXEC, "-np", str(n)] + (["--oversubscribe"] if n > 2 else []) \
        + [BIN] + args


def rank_pid(mpirun_pid, rank):
    """The pid of one rank: a child of mpirun with that rank in its
    environment (None when none shows up within a few seconds)."""
    for _ in range(500):
        for c in subprocess.run(["pgrep", "-P", str(mpirun_pid)],
                                capture_output=True, text=True).stdout.split():
            try:
                with open(f"/proc/{c}/environ", "rb") as f:
                    env = f.read().split(b"\0")
            except OSError:
                continue
            if f"OMPI_COMM_WORLD_RANK={rank}".encode() in env:
                return int(c)
        time.sleep(0.01)
    return None


def run(cmd, cwd):
    return subprocess.run(cmd, capture_output=True, text=True, env=ENV,
                          cwd=cwd, timeout=300)


def serial(spec, out):
    """The serial run of spec into out: the reference."""
    p = run([BIN, "sweep", spec, "-o", out, "--force", "-q"],
            os.path.dirname(out))
    check(p.returncode == 0, f"serial {spec}: {p.stderr}")
    return out


def same(what, a, b):
    """Checks files a and b hold the same sweep (h5same)."""
    import h5same
    diff = h5same.differences(a, b)
    check(not diff, f"{what}: {diff}")
