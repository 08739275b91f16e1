#!/usr/bin/env bash
# MPI scaling on one machine (issue 12): wall time of `fpeg sweep` for the
# serial build on 1 thread, the MPI build on 1 rank and on 2 ranks x 1
# thread, median of REPS runs each, on bench/mpi/otto_grid.yaml; then the
# lead's per-slab costs (FPEG_MPI_STATS=1) on that grid and on the cheap
# linear grid bench/mpi/linear_grid.yaml.
#   bench/bench_mpi.sh SERIAL_FPEG MPI_FPEG [REPS]
# e.g. bench/bench_mpi.sh build/fpeg build-mpi/fpeg 3
set -euo pipefail
serial=$(realpath "$1") mpi=$(realpath "$2") reps=${3:-3}
here=$(cd "$(dirname "$0")" && pwd)
. "$here/timing.sh"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
grid=$here/mpi/otto_grid.yaml lin=$here/mpi/linear_grid.yaml

echo "otto grid: $(grep -c . "$grid") spec lines, 300000 cases; $reps runs each"
row "serial build, 1 thread" "$serial" sweep "$grid" -o "$tmp/o.h5" -j 1 -q
row "MPI build, mpirun -np 1, 1 thread" mpirun -np 1 "$mpi" sweep "$grid" -o "$tmp/o.h5" -j 1 -q
row "MPI build, mpirun -np 2, 1 thread" mpirun -np 2 "$mpi" sweep "$grid" -o "$tmp/o.h5" -j 1 -q
row "serial build, 2 threads" "$serial" sweep "$grid" -o "$tmp/o.h5" -j 2 -q
for spec in "$grid" "$lin"; do
    rm -f "$tmp"/o.h5*
    echo "per-slab costs, mpirun -np 2 -j 1, $(basename "$spec"):"
    FPEG_MPI_STATS=1 mpirun -np 2 "$mpi" sweep "$spec" -o "$tmp/o.h5" -j 1 2>&1 |
        grep -E "lead:|ranks x|wrote"
done
