#!/usr/bin/env bash
# cmake --install into a scratch prefix, then use it as an outside user would:
# a C program calling fpeg_run_case built with find_package(fpeg) (shared and
# static targets) and with pkg-config (shared, and --static against
# libfpeg.a), each run and compared with the installed `fpeg run --json`;
# the soname; the installed fpeg, fpeg-plot, man pages and completion.
set -u
BUILD=${FPEG_BUILD_DIR:?}
SRC=${FPEG_SOURCE_DIR:?}
PY=${FPEG_PYTHON:-/usr/bin/python3}
TMP=${FPEG_TEST_TMP:-/tmp/fpeg_install}
rm -rf "$TMP"
mkdir -p "$TMP"
P=$TMP/prefix
. "$(dirname "$0")/testlib.sh"
# run_logged LOG CMD...: a step whose output is shown only when it fails
run_logged() {
    local log=$1; shift
    if "$@" >"$log" 2>&1; then return 0; fi
    echo "--- $* failed:" >&2; cat "$log" >&2; return 1
}

if ! run_logged "$TMP/install.log" cmake --install "$BUILD" --prefix "$P"; then
    echo "test_install: cmake --install failed"; exit 1
fi
LIBDIR=$(dirname "$(find "$P" -name libfpeg.a | head -1)")
[ -f "$LIBDIR/libfpeg.a" ] && ok || bad "no libfpeg.a under $P"

# Soname from the project version: libfpeg.so.MAJOR, before 1.0 .so.0.MINOR.
version=$(sed -n 's/^project(fpeg VERSION \([0-9.]*\).*/\1/p' "$SRC/CMakeLists.txt")
IFS=. read -r vmaj vmin _ <<<"$version"
if [ "$vmaj" = 0 ]; then want_soname=libfpeg.so.0.$vmin; else want_soname=libfpeg.so.$vmaj; fi
soname=$(readelf -d "$LIBDIR/libfpeg.so" 2>/dev/null | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
[ "$soname" = "$want_soname" ] && ok || bad "soname '$soname', want '$want_soname' (version $version)"
[ -f "$LIBDIR/libfpeg.so.$version" ] && [ -L "$LIBDIR/$want_soname" ] && ok \
    || bad "libfpeg.so.$version or the $want_soname link missing"
for h in "$SRC"/include/fpeg/*.h; do
    [ -f "$P/include/fpeg/$(basename "$h")" ] || bad "header $(basename "$h") not installed"
done

# The installed program, and the answer the library must reproduce.
json=$("$P/bin/fpeg" run --set eta_comb=0.5 --json) && ok || bad "installed fpeg run failed"
want_f=$("$PY" -c 'import json,sys; d=json.load(sys.stdin); assert d["status"]=="ok"; print(repr(d["f"]))' <<<"$json") \
    || { bad "fpeg run --json: no ok status / f"; want_f=nan; }
"$P/bin/fpeg" --version | grep -q "^fpeg $version" && ok || bad "installed fpeg --version"

# check_run NAME EXE [shared|static]: output "ok F VERSION", F = fpeg run's
# f within 1e-9 relative, and linked to libfpeg.so or not as asked.
check_run() {
    local name=$1 exe=$2 how=$3 out
    if [ ! -x "$exe" ]; then bad "$name: not built"; return; fi
    if ! out=$("$exe"); then bad "$name: exited $? ($out)"; return; fi
    read -r st f v <<<"$out"
    [ "$st" = ok ] || bad "$name: status '$st'"
    [ "$v" = "$version" ] || bad "$name: fpeg_version '$v', want $version"
    "$PY" -c "import sys; f,w=float(sys.argv[1]),float(sys.argv[2]); sys.exit(not abs(f-w)<=1e-9*abs(w))" "$f" "$want_f" \
        && ok || bad "$name: f=$f, fpeg run --json says $want_f"
    local needed; needed=$(readelf -d "$exe" | grep NEEDED)
    if [ "$how" = shared ]; then
        grep -q "\[$want_soname\]" <<<"$needed" && ok || bad "$name: does not load $want_soname"
    else
        grep -q libfpeg <<<"$needed" && bad "$name: loads libfpeg.so, want libfpeg.a" || ok
    fi
}

# 1. CMake: find_package(fpeg) -> fpeg::fpeg, fpeg::fpeg_static
if run_logged "$TMP/cmake.log" cmake -S "$SRC/tests/data/install" -B "$TMP/ext" \
        -DCMAKE_PREFIX_PATH="$P" -DCMAKE_BUILD_TYPE=Release \
   && run_logged "$TMP/cmake-build.log" cmake --build "$TMP/ext"; then
    ok
else
    bad "the find_package(fpeg) project did not build"
fi
check_run "cmake fpeg::fpeg" "$TMP/ext/run_otto_shared" shared
check_run "cmake fpeg::fpeg_static" "$TMP/ext/run_otto_static" static

# 2. pkg-config: shared, and static (every dependency from Libs.private and
# Requires.private; -l:libfpeg.a picks the archive beside the .so)
export PKG_CONFIG_PATH=$LIBDIR/pkgconfig
CC=${CC:-cc}
if flags=$(pkg-config --cflags --libs fpeg) \
   && run_logged "$TMP/pc.log" $CC -o "$TMP/pc_shared" "$SRC/tests/data/install/run_otto.c" \
        $flags -Wl,-rpath,"$LIBDIR"; then
    ok
else
    bad "pkg-config --cflags --libs fpeg: the program did not build"
fi
check_run "pkg-config shared" "$TMP/pc_shared" shared
if sflags=$(pkg-config --static --cflags --libs fpeg) \
   && run_logged "$TMP/pc-static.log" $CC -o "$TMP/pc_static" "$SRC/tests/data/install/run_otto.c" \
        ${sflags//-lfpeg /-l:libfpeg.a }; then
    ok
else
    bad "pkg-config --static: the program did not build against libfpeg.a"
fi
check_run "pkg-config static" "$TMP/pc_static" static
# The HDF5 flavour libfpeg links: serial, or MPI in the MPI build (issue 12).
flavour=hdf5-serial
ldd "$LIBDIR"/libfpeg.so | grep -q "libhdf5_openmpi" && flavour=hdf5-openmpi
pkg-config --print-requires-private fpeg | grep -q "^$flavour" && ok \
    || bad "fpeg.pc does not require the HDF5 libfpeg links ($flavour)"

# 3. fpeg-plot from the prefix, with the package installed beside it (run
# from elsewhere, so the source tree's postproc/ cannot be what it finds).
plot_help=$(cd "$TMP" && "$P/bin/fpeg-plot" --help 2>&1) && ok || bad "fpeg-plot --help: $plot_help"
grep -q "usage: fpeg-plot" <<<"$plot_help" && ok || bad "fpeg-plot --help prints no usage"
[ -f "$P/share/fpeg/postproc/fpegplot/cli.py" ] && ok || bad "fpegplot package not installed"

# 4. Man pages, readable by man from the prefix.
for page in man1/fpeg.1 man1/fpeg-run.1 man1/fpeg-sweep.1 man1/fpeg-optimize.1 man5/fpeg-spec.5; do
    if [ -f "$P/share/man/$page" ]; then
        MANWIDTH=80 man -l "$P/share/man/$page" 2>/dev/null | grep -q "^NAME" && ok \
            || bad "man -l $P/share/man/$page renders nothing"
    else
        bad "man page $page not installed"
    fi
done

# 5. The bash completion, where bash-completion looks for it.
bc=$P/share/bash-completion/completions/fpeg
if [ -f "$bc" ] && [ -r /usr/share/bash-completion/bash_completion ]; then
    got=$(bash -c '. /usr/share/bash-completion/bash_completion; . "$1"
        COMP_WORDS=(fpeg ru); COMP_CWORD=1; COMP_LINE="fpeg ru"; COMP_POINT=7
        _fpeg; echo "${COMPREPLY[*]}"' _ "$bc" 2>/dev/null)
    [ "$got" = run ] && ok || bad "installed completion: 'fpeg ru' gives '$got'"
else
    bad "bash completion not installed at $bc (or bash-completion missing)"
fi

finish test_install
