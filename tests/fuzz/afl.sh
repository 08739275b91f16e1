#!/usr/bin/env bash
# A long AFL++ run of one fuzz harness (Debian's afl++ package).
#
#   tests/fuzz/afl.sh spec [SECONDS]    # the spec parser  (fuzz_spec.c)
#   tests/fuzz/afl.sh csv  [SECONDS]    # the cases reader (fuzz_csv.c)
#
# Builds build-afl/ with afl-clang-fast and AddressSanitizer (AFL_USE_ASAN),
# then runs afl-fuzz on one core at nice 19 for SECONDS (default 600) from
# the committed seed corpus tests/fuzz/corpus/TARGET.  Findings land in
# build-afl/afl-TARGET/default/crashes and .../hangs; replay one with
#   build/tests/fuzz_TARGET FILE
# and, once fixed, add it to the corpus so the CTest replay keeps it fixed.
# Results of past runs: bench/RESULTS.md ("Fuzzing").
set -euo pipefail
cd "$(dirname "$0")/../.."
target=${1:-spec}
secs=${2:-600}
case $target in spec|csv) ;; *) echo "usage: $0 spec|csv [SECONDS]" >&2; exit 2;; esac
export AFL_USE_ASAN=1
CC=afl-clang-fast cmake -S . -B build-afl -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-afl -j1 --target fuzz_"$target" >/dev/null
out=$PWD/build-afl/afl-$target
dict=()
[ -f tests/fuzz/$target.dict ] && dict=(-x "$PWD/tests/fuzz/$target.dict")
# The spec harness resolves `cases:` files in the CSV corpus.
cd tests/fuzz/corpus/csv
AFL_SKIP_CPUFREQ=1 AFL_NO_UI=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 \
    nice -n 19 afl-fuzz -V "$secs" -m none -i "../$target" -o "$out" \
    "${dict[@]}" -- "$OLDPWD/build-afl/tests/fuzz_$target"
echo "stats: $out/default/fuzzer_stats"
