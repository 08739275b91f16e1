# Sourced by tests/test_man.sh and tests/test_completion.sh: the lists that
# `fpeg ... --help` prints, one item a line, so documents and completions
# can be checked against the program.  Needs BIN (the fpeg binary).

# help_options [CMD]: every -x and --long option in `fpeg [CMD] --help`
help_options() {
    "$BIN" "$@" --help | grep -oE -- '(^|[ ,[|])--?[A-Za-z][A-Za-z0-9-]*' \
        | sed -E 's/^[ ,[|]//' | sort -u
}
# help_commands: the first word of each line under "Commands:" in fpeg --help
help_commands() {
    "$BIN" --help | sed -n '/^Commands:/,/^$/p' | sed 1d \
        | awk 'NF > 1 {print $1}' | sort -u
}
# help_params: the names of the parameter table of fpeg run --help
help_params() {
    "$BIN" run --help | sed -n '/^Parameters/,/^$/p' | sed 1d | awk 'NF > 1 {print $1}'
}
# help_models: the models of "--model a|b|c" in fpeg run --help
help_models() {
    "$BIN" run --help | grep -oE -- '--model [a-z|]+' | head -1 | cut -d' ' -f2 | tr '|' '\n'
}
