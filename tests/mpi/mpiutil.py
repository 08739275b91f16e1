"""What the MPI tests share: check() and its failures, the binaries, the
scratch directory, an environment that lets OpenMPI run as root (as CI
does) and no launcher variables of an outer job."""
import os
import sys

FAILS = []


def check(cond, msg):
    if not cond:
        FAILS.append(msg)
        print("FAILED:", msg, flush=True)
    return cond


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
