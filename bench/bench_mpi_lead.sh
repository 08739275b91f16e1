#!/usr/bin/env bash
# Rank 0's costs under MPI (issue 12), two builds alternating in one session
# (this machine is shared and noisy: compare medians of the same run):
# `FPEG_MPI_STATS=1 mpirun -np 2 FPEG sweep SPEC -T 1` for each, REPS times,
# printing the wall time, the final HDF5 write on rank 0 (from strace's
# timestamps: the creation of OUT.h5.tmp.* to its rename over OUT.h5) and
# the lead's per-slab line (receive, record or journal per worker slab).
#   bench/bench_mpi_lead.sh OLD_FPEG NEW_FPEG SPEC [REPS]
# e.g. bench/bench_mpi_lead.sh /tmp/fpeg_main build-mpi/fpeg \
#          bench/mpi/otto_grid.yaml 3
set -euo pipefail
old=$(realpath "$1") new=$(realpath "$2") spec=$(realpath "$3") reps=${4:-3}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export FPEG_MPI_STATS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/rank0.sh" <<'EOS'
#!/bin/sh
# rank 0 under strace (creations and renames, with times), the others plain
if [ "$OMPI_COMM_WORLD_RANK" = 0 ]; then
    exec strace -o "$FPEG_STRACE" -tt -e trace=openat,rename "$@"
fi
exec "$@"
EOS
chmod +x "$tmp/rank0.sh"
for _ in $(seq "$reps"); do
    for b in old new; do
        bin=$old
        [ "$b" = new ] && bin=$new
        rm -f "$tmp"/o.h5*
        t0=$(date +%s.%N)
        FPEG_STRACE=$tmp/st mpirun -np 2 "$tmp/rank0.sh" "$bin" sweep "$spec" \
            -o "$tmp/o.h5" -T 1 --force -q >/dev/null 2>"$tmp/err"
        t1=$(date +%s.%N)
        fw=$(awk '/o\.h5\.tmp\..*O_EXCL/ {split($1, a, ":"); s = a[1] * 3600 + a[2] * 60 + a[3]}
                  /rename\(/ {split($1, a, ":"); e = a[1] * 3600 + a[2] * 60 + a[3]}
                  END {printf "%.3f", e - s}' "$tmp/st")
        printf '%s wall %.2f s, final write %s s | %s\n' "$b" \
            "$(echo "$t1 - $t0" | bc -l)" "$fw" \
            "$(grep 'lead:' "$tmp/err" | sed 's/.*lead: //')"
    done
done
