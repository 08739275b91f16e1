#!/usr/bin/env bash
# The loss sub-models through the binary: choices by name, bad input with
# exit 2 and a message naming it, the new outputs in --json.
set -u
BIN=${FPEG_BIN:?}
. "$(dirname "$0")/testlib.sh"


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

# specs: choices by name, model checks at load naming file:line:col
TMP=${FPEG_TEST_TMP:-/tmp/fpeg_losses_cli}
mkdir -p "$TMP"
spec() { printf '%s\n' "$2" > "$TMP/$1.yaml"; }
spec linear 'model: linear
parameters:
  mass: 5 kg
  combustion: wiebe
axes:
  load: {values: [300, 400]}'
expect_fail 2 "linear.yaml:4:3: combustion = wiebe: the loss sub-models apply to models otto and realgas; model linear has none" \
    sweep "$TMP/linear.yaml" -o "$TMP/x.h5" --force
spec load 'model: realgas
parameters:
  load: 300
  generator: circuit
axes:
  mass: {values: [4, 5]}'
expect_fail 2 "load.yaml:3:3: load: not an input with generator: circuit" \
    sweep "$TMP/load.yaml" -o "$TMP/x.h5" --force
spec typo 'model: realgas
axes:
  combustion: {values: [instant, wibe]}'
expect_fail 2 "typo.yaml:3:34: combustion: unknown choice 'wibe' (did you mean 'wiebe'?" \
    sweep "$TMP/typo.yaml" -o "$TMP/x.h5" --force
spec ideal 'model: ideal
axes:
  heat_transfer: {values: [none, hohenberg]}'
expect_fail 2 "ideal.yaml:3:3: heat_transfer = hohenberg: the loss sub-models apply" \
    sweep "$TMP/ideal.yaml" -o "$TMP/x.h5" --force
spec range 'model: realgas
axes:
  heat_transfer: {from: 0, to: 2, num: 3}'
expect_fail 2 "range.yaml:3:3: axis 'heat_transfer' is a sub-model choice, not a number" \
    sweep "$TMP/range.yaml" -o "$TMP/x.h5" --force
spec burn 'model: realgas
parameters:
  combustion: wiebe
  burn_duration: 40 ms
axes:
  mass: {values: [4, 5]}'
expect_fail 2 "burn.yaml:4:3: burn_duration = 0.04 s is longer than half a cycle" \
    sweep "$TMP/burn.yaml" -o "$TMP/x.h5" --force
spec var 'model: realgas
optimize:
  maximize: power
  variables:
    combustion: {from: 0, to: 1}'
expect_fail 2 "var.yaml:5:5: variable 'combustion' is a sub-model choice, not a number: it cannot be optimized" \
    optimize "$TMP/var.yaml" -o "$TMP/x.h5" --force

# a sweep over a choice: an int8 coordinate with CF flags; the cells match
# fpeg run
spec choice 'model: realgas
parameters:
  eta_comb: 0.5
  heat_transfer: hohenberg
  ignition_gap: 10 mm
axes:
  combustion: {values: [instant, wiebe]}
  mass: {values: [4, 5]}'
"$BIN" sweep "$TMP/choice.yaml" -o "$TMP/choice.h5" --force -q || bad "choice sweep exited $?"
run=$("$BIN" run --model realgas --set eta_comb=0.5 --set heat_transfer=hohenberg \
      --set ignition_gap=10mm --set combustion=wiebe --set mass=5 --json)
/usr/bin/python3 - "$TMP/choice.h5" "$run" <<'PY' && ok || bad "choice axis in HDF5"
import json, sys
import h5py
f = h5py.File(sys.argv[1], "r")
c = f["combustion"]
assert c.dtype == "int8", c.dtype
assert list(c[()]) == [0, 1]
assert list(c.attrs["flag_values"]) == [0, 1]
m = c.attrs["flag_meanings"]
assert (m.decode() if isinstance(m, bytes) else m) == "instant wiebe", m
d = json.loads(sys.argv[2])
assert f["power"][1, 1] == d["power"], (f["power"][1, 1], d["power"])
assert f["status"][1, 1] == 0
PY

# a cases CSV names choices too
printf 'combustion,mass\ninstant,4\nwibe,5\n' > "$TMP/c.csv"
spec csv 'model: realgas
cases: c.csv'
expect_fail 2 "c.csv:3:1: combustion: unknown choice 'wibe' (did you mean 'wiebe'?" \
    sweep "$TMP/csv.yaml" -o "$TMP/x.h5" --force

# i_peak as a constraint: a coil current limit the optimizer respects
spec ipeak 'model: realgas
parameters:
  eta_comb: 0.5
  generator: circuit
optimize:
  maximize: power
  variables:
    k_e: {from: 60, to: 200}
    r_load: {from: 5 ohm, to: 60 ohm}
  constraints:
    i_peak: {max: 12 A}
    gap: {min: 1 mm}
  max_evals: 120'
out=$("$BIN" optimize "$TMP/ipeak.yaml" -o "$TMP/ipeak.h5" --force --json) || bad "i_peak optimize exited $?"
/usr/bin/python3 - "$out" <<'PY' && ok || bad "i_peak constraint: $out"
import json, sys
d = json.loads(sys.argv[1])
assert d["feasible"]
o = d["outputs"]
assert o["i_peak"] <= 12.0 * (1 + 1e-6), o["i_peak"]
assert "i_peak" in d["active_constraints"], d["active_constraints"]
PY

# calibration: fit: instead of maximize/minimize
out=$("$BIN" optimize "$FPEG_SOURCE_DIR/sweeps/calibrate_prototype.yaml" -o "$TMP/cal.h5" --force --json) \
    || bad "calibrate_prototype exited $?"
/usr/bin/python3 - "$out" "$TMP/cal.h5" <<'PY' && ok || bad "fit: $out"
import json, sys
import h5py
d = json.loads(sys.argv[1])
assert d["objective"] == "fit" and d["sense"] == "minimize", d["objective"]
fit = d["fit"]["f"]
assert fit["target"] == 20.8 and fit["weight"] == 1, fit
assert abs(fit["rel_error"]) < 1e-4, fit
assert abs(fit["value"] - d["outputs"]["f"]) == 0
assert abs(d["objective_value"] - fit["rel_error"] ** 2) <= 1e-12 * max(1e-30, fit["rel_error"] ** 2) + 1e-300
assert d["active_constraints"] == [] or "f" not in d["active_constraints"]
f = h5py.File(sys.argv[2], "r")
h = f["fit_f"]
assert h.attrs["fit_target"] == 20.8 and h.attrs["fit_weight"] == 1.0
a = f.attrs["objective"]
assert (a.decode() if isinstance(a, bytes) else a) == "fit"
assert h.shape == f["objective"].shape
PY
spec fit2 'model: realgas
optimize:
  maximize: power
  fit:
    f: {target: 20 Hz}
  variables:
    mass: {from: 3, to: 6}'
expect_fail 2 "fit2.yaml:4:3: optimize: give one of maximize, minimize or fit" \
    optimize "$TMP/fit2.yaml" -o "$TMP/x.h5" --force
spec fit0 'model: realgas
optimize:
  fit:
    f: {target: 0 Hz}
  variables:
    mass: {from: 3, to: 6}'
expect_fail 2 "fit0.yaml:4:17: fit output 'f': the target must not be 0" \
    optimize "$TMP/fit0.yaml" -o "$TMP/x.h5" --force
spec fit3 'model: realgas
optimize:
  fit:
    frequency: {target: 20 Hz}
  variables:
    mass: {from: 3, to: 6}'
expect_fail 2 "fit3.yaml:4:5: unknown output 'frequency'" \
    optimize "$TMP/fit3.yaml" -o "$TMP/x.h5" --force

finish test_losses_cli
