#!/usr/bin/env bash
# fpeg run through the binary: exit statuses, messages, JSON keys, traces.
set -u
BIN=${FPEG_BIN:?}
TMP=${FPEG_TEST_TMP:-/tmp/fpeg_cli_run}
mkdir -p "$TMP"
. "$(dirname "$0")/testlib.sh"


expect_fail 2 "clearance"      run --set clearance=40mm
expect_fail 2 "bore"           run --set bore=-1mm
expect_fail 2 "mass"           run --set mass=0
expect_fail 2 "stroke"         run --set stroke=0
expect_fail 2 "gamma"          run --set gamma=1
expect_fail 2 "load"           run --set load=-3
expect_fail 2 "x0"             run --set x0=36mm
expect_fail 2 "mass"           run --set mass=nan
expect_fail 2 "p_intake"       run --set p_intake=inf
expect_fail 2 "did you mean 'stroke'" run --set strok=35mm
expect_fail 2 "length"         run --set stroke=35bar
expect_fail 2 "unknown model"  run --model otto2
expect_fail 2 "unrecognized option" run --frobnicate
expect_fail 2 "steps_per_cycle" run --steps-per-cycle 3
expect_fail 2 "unknown command" frobnicate

# GNU behaviour
"$BIN" --help | grep -q "Usage: fpeg" && ok || bad "--help"
"$BIN" run --help | grep -q -- "--steps-per-cycle" && ok || bad "run --help"
"$BIN" --version | grep -qE "^fpeg [0-9]+\.[0-9]+" && ok || bad "--version"

# units at the edge: 35mm == 0.035
a=$("$BIN" run --set stroke=35mm --set "load=395 N s/m" --set T_intake=25degC --set p_intake=1.01325bar --json)
b=$("$BIN" run --json)
[ "$a" = "$b" ] && ok || bad "units: 35mm/395 N s/m/25degC/1.01325bar differ from SI defaults"

# JSON: exactly MODEL.md's outputs (losses section included) plus model,
# status, dp_comb, q_comb
keys=$("$BIN" run --set eta_comb=0.5 --json | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); print(" ".join(d.keys()))')
want="model status f_n f_air f_d zeta f x_tdc_r x_tdc_l amplitude cr_eff gap p_max v_max power efficiency cycles t_conv dp_comb q_comb p_indicated p_wall p_exhaust p_friction p_copper i_rms i_peak eta_indicated burn_fraction"
[ "$keys" = "$want" ] && ok || bad "JSON keys: '$keys'"
# NaN as null (linear has no pressure)
"$BIN" run --model linear --json | grep -q '"p_max": null' && ok || bad "linear p_max null"
# a case that fails numerically still exits 0 with its status
"$BIN" run --set load=1500 --json | grep -q '"status": "stalled"' && ok || bad "stalled status"
"$BIN" run --set load=1500 >/dev/null; [ $? -eq 0 ] && ok || bad "stalled exit"

# trace
rm -f "$TMP/tr.csv"
"$BIN" run --set eta_comb=0.5 --trace "$TMP/tr.csv" >/dev/null
if [ -s "$TMP/tr.csv" ] && grep -q "^t,x,v,p_l,p_r$" "$TMP/tr.csv" && grep -q "^# model: otto" "$TMP/tr.csv"; then
    rows=$(grep -vc '^#' "$TMP/tr.csv")
    [ "$rows" -gt 1000 ] && ok || bad "trace rows $rows"
else
    bad "trace file"
fi
ls "$TMP"/tr.csv.tmp* >/dev/null 2>&1 && bad "trace tmp left behind" || ok
# a symlinked T.csv.tmp: the trace is written to T.csv only, the link's
# target keeps its contents (issue 14)
printf 'victim\n' > "$TMP/victim.txt"
rm -f "$TMP/tr2.csv" "$TMP/tr2.csv.tmp"
ln -s "$TMP/victim.txt" "$TMP/tr2.csv.tmp"
"$BIN" run --set eta_comb=0.5 --trace "$TMP/tr2.csv" >/dev/null && ok || bad "trace beside a symlinked tmp"
[ "$(cat "$TMP/victim.txt")" = "victim" ] && ok || bad "trace written through a symlinked tmp"
[ -L "$TMP/tr2.csv.tmp" ] && ok || bad "trace tmp link replaced"
[ -f "$TMP/tr2.csv" ] && [ ! -L "$TMP/tr2.csv" ] && grep -q "^t,x,v,p_l,p_r$" "$TMP/tr2.csv" && ok || bad "trace beside a symlink not written"

# sweep and optimize refuse an output that is a directory before any work
mkdir -p "$TMP/a_directory"
expect_fail 2 "not a regular file" sweep "$FPEG_SOURCE_DIR/sweeps/fig3.yaml" -o "$TMP/a_directory" --force
expect_fail 2 "not a regular file" optimize "$FPEG_SOURCE_DIR/sweeps/optimize_prototype.yaml" -o "$TMP/a_directory" --force

finish test_cli_run
