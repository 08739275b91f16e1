# Shared by the shell tests (tests/test_*.sh), sourced after BIN is set:
# pass/fail counters, ok, bad MESSAGE, expect_fail, finish NAME.
fail=0 pass=0
ok() { pass=$((pass+1)); }
bad() { fail=$((fail+1)); echo "FAILED: $*" >&2; }

# expect_fail EXIT PATTERN ARGS...: fpeg ARGS exits EXIT and says PATTERN
expect_fail() {
    local want=$1 pat=$2; shift 2
    local err; err=$("$BIN" "$@" 2>&1 >/dev/null); local rc=$?
    if [ "$rc" -ne "$want" ]; then bad "fpeg $* exited $rc, want $want ($err)"; return; fi
    if ! grep -q -- "$pat" <<<"$err"; then bad "fpeg $*: message '$err' lacks '$pat'"; return; fi
    ok
}

# finish NAME: the summary line; the status of the test
finish() {
    echo "$1: $pass passed, $fail failed"
    [ "$fail" -eq 0 ]
}
