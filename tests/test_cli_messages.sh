#!/usr/bin/env bash
# fpeg run's messages and table (issue 13, 2.1, 2.2, 2.8, 2.11): a one-line
# why for every status that is not ok, whose hint, when followed, runs;
# warnings for implausible bare numbers (exit 0); the table in display units
# agreeing with --json; --si; -j for --json.
set -u
BIN=${FPEG_BIN:?}
PY=${FPEG_PYTHON:-/usr/bin/python3}
TMP=${FPEG_TEST_TMP:-/tmp/fpeg_cli_messages}
mkdir -p "$TMP"
. "$(dirname "$0")/testlib.sh"
# has TEXT REGEX DESCRIPTION
has() { grep -Eq -- "$2" <<<"$1" && ok || bad "$3: '$1' lacks /$2/"; }
# hint NOTE: the --set assignments of a note's hint, one per line
hints() { grep -Eo -- "--set [a-z_A-Z0-9]+=[^ )]+" <<<"$1" | sed 's/^--set //'; }
status_of() { "$BIN" run "$@" --json | "$PY" -c 'import json,sys; print(json.load(sys.stdin)["status"])'; }

# 2.1: the prototype without --set collides; the note says why and what to try.
out=$("$BIN" run); rc=$?
[ $rc -eq 0 ] && ok || bad "fpeg run exited $rc"
has "$out" '^status +collision$' "default status"
has "$out" '^note: collision: the rod reached the right head: gap 0\.4[0-9]* mm < min_clearance 0\.5 mm; less fuel \(--set eta_comb=50%\) or more load \(--set load=790\)$' "collision note"
for h in $(hints "$out"); do
    [ "$(status_of --set "$h")" = ok ] && ok || bad "collision hint --set $h does not run ok"
done
# the JSON keeps its keys and adds "message" last, only when not ok
keys=$("$BIN" run --json | "$PY" -c 'import json,sys; d=json.load(sys.stdin); print(" ".join(d)); print(d["message"])')
want="$("$BIN" run --set eta_comb=0.5 --json | "$PY" -c 'import json,sys; print(" ".join(json.load(sys.stdin)))') message"
[ "$(head -1 <<<"$keys")" = "$want" ] && ok || bad "JSON keys with a message: $(head -1 <<<"$keys")"
has "$(tail -1 <<<"$keys")" '^the rod reached the right head: gap ' "JSON message"
"$BIN" run --set eta_comb=0.5 --json | grep -q '"message"' && bad "message for an ok case" || ok
"$BIN" run --set eta_comb=0.5 | grep -q '^note:' && bad "note for an ok case" || ok

# stalled: too much load
out=$("$BIN" run --set load=1500)
has "$out" '^note: stalled: the rod stopped swinging after [0-9.e+-]+ s \(damping ratio zeta = 1\.4[0-9]*, overdamped\): .*less load \(--set load=750\)' "stalled note"
[ "$(status_of --set load=750)" = ok ] && ok || bad "stalled hint --set load=750 does not run ok"

# not_converged: too few cycles allowed; the hint's --max-cycles runs ok
out=$("$BIN" run --set eta_comb=0.5 --max-cycles 3)
has "$out" '^note: not_converged: no limit cycle to rtol 1e-10 within 3 cycles \([0-9.e+-]+ s simulated; limits --max-cycles 3, --t-max 2000/f_n\); try --max-cycles 30 or --rtol 1e-08$' "not_converged note"
[ "$(status_of --set eta_comb=0.5 --max-cycles 30)" = ok ] && ok || bad "not_converged hint"

# out_of_range (realgas): too much heat per firing, or too cold an intake
out=$("$BIN" run --model realgas --set afr=2)
has "$out" '^note: out_of_range: the gas temperature left the range of the NASA air polynomials \(200-6000 K\) at t = .*: q_comb = 1973\.[0-9]* J per firing heats the charge beyond it; less fuel' "out_of_range note"
[ "$(status_of --model realgas --set afr=2 --gamma-model constant)" != out_of_range ] && ok || bad "out_of_range hint --gamma-model constant"
out=$("$BIN" run --model realgas --set T_intake=150)
has "$out" 'T_intake = 150 K is below it' "cold out_of_range note"

# a rod that reaches a head still moving has no gap: the note says so
out=$("$BIN" run --steps-per-cycle 8 --set afr=2)
has "$out" '^note: collision: the rod reached a head \(a cylinder volume fell to zero\); less fuel \(--set eta_comb=50%\) or more load \(--set load=790\)$' "volume collision note"

# 2.2: implausible bare numbers warn on stderr (exit 0); with a unit, quiet
err=$("$BIN" run --set stroke=30 --set eta_comb=0.5 2>&1 >/dev/null); rc=$?
[ $rc -eq 0 ] && ok || bad "stroke=30 exited $rc"
has "$err" '^fpeg: warning: --set stroke=30: stroke = 30 m; did you mean 30 mm\?$' "stroke warning"
err=$("$BIN" run --set p_intake=1.2 --set T_intake=25 --set lhv=44 2>&1 >/dev/null)
has "$err" 'p_intake = 1\.2 Pa; did you mean 1\.2 bar\?' "p_intake warning"
has "$err" 'T_intake = 25 K; did you mean 25 degC\?' "T_intake warning"
has "$err" 'lhv = 44 J/kg; did you mean 44 MJ/kg\?' "lhv warning"
err=$("$BIN" run --set stroke=30mm --set p_intake=1.2bar --set T_intake=25degC --set stroke=0.03 --set mass=5 2>&1 >/dev/null)
[ -z "$err" ] && ok || bad "warnings for values with units or plausible SI: '$err'"

# 2.8: the table in display units, 6 significant digits, agreeing with --json;
# --si prints SI with every digit, equal to --json
"$BIN" run --set eta_comb=0.5 >"$TMP/table.txt"
"$BIN" run --set eta_comb=0.5 --si >"$TMP/si.txt"
"$BIN" run --set eta_comb=0.5 -j >"$TMP/run.json"
"$PY" - "$TMP" <<'PYEOF' && ok || bad "table vs JSON"
import json, sys
d = sys.argv[1]
js = json.load(open(d + "/run.json"))
scale = {"mm": 1e-3, "bar": 1e5, "kW": 1e3, "%": 1e-2, "Hz": 1, "s": 1, "m/s": 1, "J": 1, "W": 1, "": 1}
want_units = {"x_tdc_r": "mm", "gap": "mm", "p_max": "bar", "power": "kW",
              "efficiency": "%", "dp_comb": "bar", "f": "Hz", "cycles": ""}
def rows(path):
    out = {}
    for line in open(path):
        parts = line.split()
        if len(parts) >= 2 and parts[0] in js and parts[0] not in ("model", "status"):
            unit = parts[2] if len(parts) > 2 and parts[2] in scale else ""
            out[parts[0]] = (parts[1], unit)
    return out
bad = []
t = rows(d + "/table.txt")
for name, (text, unit) in t.items():
    if js[name] is None:
        if text != "nan":
            bad.append("%s: %s for a null" % (name, text))
        continue
    v = float(text) * scale[unit]
    if abs(v - js[name]) > 5e-6 * abs(js[name]):
        bad.append("%s: %s %s vs %r" % (name, text, unit, js[name]))
    digits = len(text.lstrip("-").replace(".", "").lstrip("0"))
    if name != "cycles" and digits > 6:
        bad.append("%s: %s has more than 6 significant digits" % (name, text))
for name, unit in want_units.items():
    if t.get(name, (None, None))[1] != unit:
        bad.append("%s in %r, want %r" % (name, t.get(name), unit))
if set(t) != set(js) - {"model", "status"}:
    bad.append("table rows %s" % sorted(t))
for name, (text, unit) in rows(d + "/si.txt").items():
    if (text != "nan" or js[name] is not None) and float(text) != js[name]:
        bad.append("--si %s: %s vs %r" % (name, text, js[name]))
print("\n".join(bad), file=sys.stderr)
sys.exit(1 if bad else 0)
PYEOF
"$BIN" run --help | grep -q -- "--si " && ok || bad "run --help lacks --si"

# 2.11: -j is --json in run
[ "$("$BIN" run -j --set eta_comb=0.5)" = "$("$BIN" run --json --set eta_comb=0.5)" ] && ok || bad "run -j"

finish test_cli_messages
