#!/usr/bin/env bash
# The bash completion src/cli/fpeg.bash-completion, driven as bash drives it
# (COMP_WORDS/COMP_CWORD/COMP_LINE/COMP_POINT, then _fpeg): subcommands,
# options, models, `--set NAME=` parameter names, spec (.yaml) and output
# (.h5) file names; and its lists equal what `fpeg CMD --help` prints, so
# they cannot drift.  Needs Debian's bash-completion (.ci/install-deps).
set -u
BIN=${FPEG_BIN:?}
SRC=${FPEG_SOURCE_DIR:?}
TMP=${FPEG_TEST_TMP:-/tmp/fpeg_completion}
. "$(dirname "$0")/testlib.sh"
. "$SRC/tests/cli_help.sh"

BC=/usr/share/bash-completion/bash_completion
if [ ! -r "$BC" ]; then
    echo "test_completion: $BC missing: apt-get install bash-completion (.ci/install-deps)"
    exit 1
fi
# bash_completion expects an interactive-like shell; its errors would show.
. "$BC"
. "$SRC/src/cli/fpeg.bash-completion"
complete -p fpeg >/dev/null 2>&1 && ok || bad "no 'complete -F _fpeg fpeg' registered"

# complete_line LINE: the sorted completions of LINE (cursor at its end),
# split into COMP_WORDS as bash does with '=' in COMP_WORDBREAKS.
complete_line() {
    local line=$1 w
    COMP_WORDS=()
    for w in $line; do
        while [[ $w == *=* ]]; do
            [[ -n ${w%%=*} ]] && COMP_WORDS+=("${w%%=*}")
            COMP_WORDS+=("=")
            w=${w#*=}
        done
        [[ -n $w ]] && COMP_WORDS+=("$w")
    done
    [[ $line == *" " ]] && COMP_WORDS+=("")
    COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
    COMP_LINE=$line
    COMP_POINT=${#line}
    COMPREPLY=()
    _fpeg fpeg "${COMP_WORDS[COMP_CWORD]}" "${COMP_WORDS[COMP_CWORD-1]}" 2>/dev/null
    printf '%s\n' "${COMPREPLY[@]}" | sed '/^$/d' | sort | tr '\n' ' ' | sed 's/ $//'
}
# expect LINE WANT: the completions of LINE are exactly WANT (sorted, spaced)
expect() {
    local got; got=$(complete_line "$1")
    [ "$got" = "$2" ] && ok || bad "completing '$1': got '$got', want '$2'"
}

expect "fpeg " "--help --version -V -h optimize run sweep"
expect "fpeg sw" "sweep"
expect "fpeg run --mo" "--model"
expect "fpeg run --model " "ideal linear otto realgas"
expect "fpeg run -m re" "realgas"
expect "fpeg run --model=ot" "otto"
expect "fpeg run --set str" "stroke="
expect "fpeg run -s eta" "eta_comb="
expect "fpeg run --set=comp" "compression_ratio="
expect "fpeg run --set=com" "combustion= compression_ratio="
expect "fpeg run --set stroke=" ""
expect "fpeg run --set T_" "T_intake= T_wall="
expect "fpeg run --set T_i" "T_intake="
expect "fpeg run --gamma-model " "constant nasa"
expect "fpeg run --no-" "--no-accelerate --no-time-transform"
expect "fpeg run --steps-per-cycle " ""
expect "fpeg optimize --th" "--threads"
expect "fpeg sweep --f" "--force"
n=$(complete_line "fpeg run --set " | wc -w)
[ "$n" -eq "$(help_params | wc -l)" ] && ok || bad "--set offers $n names, fpeg run --help lists $(help_params | wc -l)"

# File names: specs (.yaml, .yml) and outputs (.h5), directories to descend.
rm -rf "$TMP" && mkdir -p "$TMP/specs" && cd "$TMP" || exit 1
touch a.yaml b.yml out.h5 trace.csv notes.txt
expect "fpeg sweep " "a.yaml b.yml check specs"
expect "fpeg sweep ch" "check"
expect "fpeg sweep check " "a.yaml b.yml specs"
expect "fpeg sweep -j 2 check a" "a.yaml"
expect "fpeg sweep check a.yaml " ""
expect "fpeg sweep a.yaml -o " "out.h5 specs"
expect "fpeg sweep --output o" "out.h5"
expect "fpeg optimize " "a.yaml b.yml specs"
expect "fpeg optimize a.yaml -o " "out.h5 specs"
expect "fpeg run --trace " "specs trace.csv"

# The lists in the completion file are the program's.
same() {  # same WHAT LIST1 LIST2: equal as sets
    local a b
    a=$(tr ' ' '\n' <<<"$2" | sed '/^$/d' | sort -u | tr '\n' ' ')
    b=$(tr ' ' '\n' <<<"$3" | sed '/^$/d' | sort -u | tr '\n' ' ')
    [ "$a" = "$b" ] && ok || bad "$1: completion has '$a', fpeg --help says '$b'"
}
flat() { tr '\n' ' ' | tr -s ' \t' ' '; }
same "parameters" "$(flat <<<"$_fpeg_params")" "$(help_params | flat)"
same "models" "$_fpeg_models" "$(help_models | flat)"
same "commands" "$_fpeg_commands" "$(help_commands | flat)"
same "run options" "$(flat <<<"$_fpeg_run_opts")" "$(help_options run | flat)"
same "sweep options" "$(flat <<<"$_fpeg_sweep_opts")" "$(help_options sweep | flat)"
same "optimize options" "$(flat <<<"$_fpeg_optimize_opts")" "$(help_options optimize | flat)"

finish test_completion
