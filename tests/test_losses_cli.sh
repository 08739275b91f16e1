#!/usr/bin/env bash
# The loss sub-models through the binary: choices by name, bad input with
# exit 2 and a message naming it, the new outputs in --json.
set -u
BIN=${FPEG_BIN:?}
fail=0 pass=0
ok() { pass=$((pass+1)); }
bad() { fail=$((fail+1)); echo "FAILED: $*" >&2; }

expect_fail() {
    local want=$1 pat=$2; shift 2
    local err; err=$("$BIN" "$@" 2>&1 >/dev/null); local rc=$?
    if [ "$rc" -ne "$want" ]; then bad "fpeg $* exited $rc, want $want ($err)"; return; fi
    if ! grep -q -- "$pat" <<<"$err"; then bad "fpeg $*: message '$err' lacks '$pat'"; return; fi
    ok
}

expect_fail 2 "combustion = wiebe: the loss sub-models apply to models otto and realgas; model linear" \
    run --model linear --set combustion=wiebe
expect_fail 2 "model ideal has none" run --model ideal --set f_coulomb=80N
expect_fail 2 "load: not an input with generator: circuit" \
    run --model realgas --set generator=circuit --set load=300
expect_fail 2 "r_load must not be negative" run --model realgas --set r_load=-2ohm
expect_fail 2 "r_coil must not be negative" run --model realgas --set r_coil=-1
expect_fail 2 "burn_duration = 0.05 s is longer than half a cycle" \
    run --model realgas --set combustion=wiebe --set burn_duration=50ms
expect_fail 2 "combustion: unknown choice 'wibe' (did you mean 'wiebe'?" \
    run --model realgas --set combustion=wibe
expect_fail 2 "heat_transfer: unknown choice 'hohenburg' (did you mean 'hohenberg'?" \
    run --model realgas --set heat_transfer=hohenburg
expect_fail 2 "generator: unknown choice 'alternator' (one of damper | circuit)" \
    run --model realgas --set generator=alternator
expect_fail 2 "l_coil: unit 'ohm' is a resistance, but an inductance is needed" \
    run --model realgas --set l_coil=3ohm
expect_fail 2 "ignition_gap" run --model realgas --set ignition_gap=40mm

# a good case: units at the edge, choices by name, the outputs in JSON
out=$("$BIN" run --model realgas --set eta_comb=0.5 --set heat_transfer=hohenberg \
      --set generator=circuit --set 'k_e=90 V s/m' --set r_coil=2ohm --set l_coil=8mH \
      --set f_coulomb=60N --json) || bad "good case exited $?"
/usr/bin/python3 - "$out" <<'PY' && ok || bad "JSON of a loss case: $out"
import json, sys
d = json.loads(sys.argv[1])
assert d["status"] == "ok", d["status"]
fuel = 2 * d["f"] * d["q_comb"]
assert abs(d["p_indicated"] + d["p_wall"] + d["p_exhaust"] - fuel) < 1e-6 * fuel
assert abs(d["p_indicated"] - d["power"] - d["p_copper"] - d["p_friction"]) < 1e-6 * fuel
assert d["p_wall"] > 0 and d["p_friction"] > 0 and d["p_copper"] > 0
assert 0 < d["i_rms"] < d["i_peak"]
assert d["burn_fraction"] == 1
PY
"$BIN" run --help | grep -q "combustion *instant .*(instant | wiebe)" && ok || bad "help lists the choices"

echo "test_losses_cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
