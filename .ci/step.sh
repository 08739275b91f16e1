# Sourced by .ci/demo and .ci/test.  step TITLE CMD...: prints one line
# "TITLE ..." and runs CMD with its output kept in a log; when CMD fails the
# whole log is shown and the script stops with CMD's status.
step_log_dir=${TMPDIR:-/tmp}
step() {
    local title=$1; shift
    local log; log=$(mktemp "$step_log_dir/fpeg-step.XXXXXX")
    printf '%s ... ' "$title"
    local rc=0
    "$@" >"$log" 2>&1 || rc=$?
    if [ "$rc" -eq 0 ]; then
        echo ok
        rm -f "$log"
        return 0
    fi
    echo "FAILED (exit $rc): $*"
    cat "$log"
    rm -f "$log"
    exit "$rc"
}
