#!/usr/bin/env bash
# The man pages in docs/man/: each renders without a warning (groff -man -ww,
# man -l, and mandoc -T lint where installed), and none can drift from the
# program: every option `fpeg CMD --help` prints appears in fpeg-CMD(1),
# every command of `fpeg --help` in fpeg(1), every parameter of the
# `fpeg run --help` table in fpeg-run(1) and fpeg-spec(5), every model name
# in fpeg-run(1), every top-level and optimize key src/spec*.c accept in
# fpeg-spec(5).
set -u
BIN=${FPEG_BIN:?}
SRC=${FPEG_SOURCE_DIR:?}
MAN=$SRC/docs/man
. "$(dirname "$0")/testlib.sh"
. "$SRC/tests/cli_help.sh"

pages=(fpeg.1 fpeg-run.1 fpeg-sweep.1 fpeg-optimize.1 fpeg-spec.5)
for p in "${pages[@]}"; do
    f=$MAN/$p
    if [ ! -f "$f" ]; then bad "$p missing"; continue; fi
    w=$(groff -man -ww -z "$f" 2>&1) && [ -z "$w" ] && ok || bad "groff -man -ww $p: $w"
    out=$(MANWIDTH=80 man --warnings -l "$f" 2>&1 >/dev/null) && [ -z "$out" ] && ok \
        || bad "man -l $p: $out"
    txt=$(MANWIDTH=80 man -l "$f" 2>/dev/null)
    grep -q "^NAME" <<<"$txt" && grep -q "^SEE ALSO" <<<"$txt" && ok \
        || bad "man -l $p renders no NAME / SEE ALSO section"
    if command -v mandoc >/dev/null; then
        w=$(mandoc -T lint -W warning "$f" 2>&1) && [ -z "$w" ] && ok || bad "mandoc -T lint $p: $w"
    fi
done

# plain PAGE: the page's source with roff escapes for -, fonts and spacing removed
plain() { sed -e 's/\\-/-/g' -e 's/\\f[BIRP]//g' -e 's/\\&//g' "$MAN/$1"; }
# has PAGE WORD...: each WORD occurs in PAGE, not inside a longer name
has() {
    local page=$1; shift
    local text; text=$(plain "$page")
    for w in "$@"; do
        grep -qE -- "(^|[^A-Za-z0-9_-])$(sed 's/[.+*]/\\&/g' <<<"$w")([^A-Za-z0-9_-]|$)" <<<"$text" \
            && ok || bad "$page does not mention '$w'"
    done
}
for cmd in run sweep optimize; do
    opts=$(help_options "$cmd")
    [ "$(wc -l <<<"$opts")" -ge 5 ] && ok || bad "fpeg $cmd --help: too few options found: $opts"
    # shellcheck disable=SC2086
    has "fpeg-$cmd.1" $opts
done
has fpeg.1 $(help_options)
cmds=$(help_commands)
[ -n "$cmds" ] && ok || bad "fpeg --help lists no commands"
has fpeg.1 $cmds check
params=$(help_params)
[ "$(wc -l <<<"$params")" -ge 15 ] && ok || bad "fpeg run --help: too few parameters: $params"
has fpeg-run.1 $params
has fpeg-spec.5 $params
has fpeg-run.1 $(help_models)

# The keys src/spec*.c accept (their `keys[]` tables: the top level, integrator,
# axes, design, ranges, variables, constraints, optimize), and the kinds.
keys=$(cat "$SRC"/src/spec*.c | awk '/const r?keys\[\] = \{/ {on = 1} on {print} /\};/ {on = 0}' \
       | grep -oE '"[a-z_]+"' | tr -d '"' | sort -u)
[ "$(wc -l <<<"$keys")" -ge 30 ] && ok || bad "too few spec keys found in src/spec*.c: $keys"
has fpeg-spec.5 $keys lhs sobol random log linear nasa constant

finish test_man
