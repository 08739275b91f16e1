# bench/timing.sh: wall-time helpers of the bench scripts, sourced.
#   row LABEL COMMAND...   runs COMMAND $reps times (after `rm -f $tmp/o.h5*`)
#                          and prints the median wall time and every run's
wall() { # wall seconds of one command
    local t0 t1
    t0=$(date +%s.%N); "$@" >/dev/null 2>&1; t1=$(date +%s.%N)
    echo "$t1 - $t0" | bc -l
}
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
row() { # label, command...
    local label=$1; shift
    local times=() t
    for _ in $(seq "$reps"); do
        rm -f "$tmp"/o.h5*
        t=$(wall "$@")
        times+=("$t")
    done
    printf '%-44s %8.2f s   (runs: %s)\n' "$label" \
        "$(printf '%s\n' "${times[@]}" | median)" \
        "$(printf '%.2f ' "${times[@]}")"
}
