#!/usr/bin/env bash
# `fpeg optimize` over MPI ranks (issue 12 item 5): wall time on
# bench/mpi/optimize_losses.yaml (the prototype's maximum-power problem with
# the losses on: 1,000 sample cases, then 9 local searches) of the MPI build
# on 1 process x 1 and x 2 threads, on 2 ranks x 1 thread, and (when given)
# of an older MPI build on 2 ranks x 1 thread, median of REPS runs each;
# then what each rank ran (FPEG_MPI_STATS=1).  Then the same with 32 starts
# and 12,000 cases.
#   bench/bench_mpi_optimize.sh MPI_FPEG [REPS [OLD_MPI_FPEG]]
# e.g. bench/bench_mpi_optimize.sh build-mpi/fpeg 3 /tmp/old/build-mpi/fpeg
set -euo pipefail
mpi=$(realpath "$1") reps=${2:-3} old=${3:+$(realpath "$3")}
here=$(cd "$(dirname "$0")" && pwd)
. "$here/timing.sh"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
spec=$here/mpi/optimize_losses.yaml
# the same problem with 32 starts and 12,000 cases: more searches than the
# lanes of one rank's round
wide=$tmp/optimize_losses_32.yaml
sed -e 's/^  starts: .*/  starts: 32/' -e 's/^  max_evals: .*/  max_evals: 12000/' \
    "$spec" >"$wide"
np2=(mpirun -np 2 --bind-to none)
for s in "$spec" "$wide"; do
    args=(optimize "$s" -o "$tmp/o.h5" --force -T)
    echo "$(basename "$s"); $reps runs each; load: $(cut -d' ' -f1-3 /proc/loadavg)"
    row "1 process, 1 thread" "$mpi" "${args[@]}" 1
    row "1 process, 2 threads" "$mpi" "${args[@]}" 2
    row "mpirun -np 2 --bind-to none, 1 thread each" "${np2[@]}" "$mpi" "${args[@]}" 1
    if [ -n "$old" ]; then
        row "the same, the old build" "${np2[@]}" "$old" "${args[@]}" 1
    fi
    echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
    FPEG_MPI_STATS=1 "${np2[@]}" "$mpi" "${args[@]}" 1 2>&1 |
        grep -E "fpeg: optimize|evaluations"
done
