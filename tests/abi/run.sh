#!/usr/bin/env bash
# The struct_size rule from C (README "Versions and compatibility"): tests/abi/struct_size.c,
# compiled against the saved 1.0 header (an application built for release 1.0) and against the
# current header, run against the current release libenvlight.so. Each run ends with
# "N passed, N failed"; the script fails when either does.
#   tests/abi/run.sh [--no-build]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
LIB="${CARGO_TARGET_DIR:-$ROOT/target}/release"
[[ "${1:-}" == --no-build ]] || cargo build -q --release -p envlight --lib
[[ -f "$LIB/libenvlight.so" ]] || { echo "error: $LIB/libenvlight.so not found" >&2; exit 1; }
OUT="$LIB/abi"
mkdir -p "$OUT"
CC="${CC:-cc}"
status=0
for hdr in tests/abi/1.0 include; do
    name="$(basename "$hdr")"
    exe="$OUT/struct_size-$name"
    "$CC" -std=c11 -Wall -Wextra -Werror -pedantic -O1 -g -I"$hdr" tests/abi/struct_size.c \
        -L"$LIB" -Wl,-rpath,"$LIB" -lenvlight -lm -o "$exe"
    echo "-- header $hdr/envlight.h"
    "$exe" || status=1
done
# The initialiser macros in C++ as well (a lambda there: no designated initialisers before C++20).
if command -v "${CXX:-c++}" > /dev/null; then
    "${CXX:-c++}" -std=c++11 -Wall -Wextra -Werror -pedantic -Iinclude tests/abi/init_macros.cpp \
        -L"$LIB" -Wl,-rpath,"$LIB" -lenvlight -o "$OUT/init_macros"
    if "$OUT/init_macros"; then echo "C++ initialiser macros: 1 passed, 0 failed"; else echo "C++ initialiser macros: 0 passed, 1 failed"; status=1; fi
else
    echo "C++ initialiser macros: skipped (no C++ compiler; apt-get install g++)"
fi
exit $status
