#!/usr/bin/env bash
# The C harness (tests/c/harness*.c) on Windows x64, under Wine: envlight.dll cross-built with
# MinGW-w64 (target x86_64-pc-windows-gnu), ONNX Runtime's onnxruntime.dll from its pinned
# win_amd64 wheel next to it (scripts/fetch_onnxruntime.sh), the harness built with MinGW-w64 and
# run by wine64 in a private prefix under target/. Its last line is "N passed, N failed".
#
#   tests/c/wine.sh [--no-build]
#
# Debian packages: gcc-mingw-w64-x86-64-posix (or gcc-mingw-w64-x86-64), wine64; rustup target
# x86_64-pc-windows-gnu. Writes only under target/ and third_party/.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
T=x86_64-pc-windows-gnu
TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
OUT="$TARGET_DIR/$T/release"
WINE_BIN="$(command -v wine64 || command -v wine || ls /usr/lib/wine/wine64 2>/dev/null || true)"
[[ -n "$WINE_BIN" ]] || { echo "error: wine64 not found (apt-get install wine64)" >&2; exit 1; }
command -v x86_64-w64-mingw32-gcc > /dev/null || { echo "error: x86_64-w64-mingw32-gcc not found (apt-get install gcc-mingw-w64-x86-64)" >&2; exit 1; }
if [[ "${1:-}" != --no-build ]]; then
    # No .cargo/config.toml: the linker is chosen here, for this build only.
    CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc cargo build -q --release --target "$T" -p envlight --lib
fi
bash scripts/fetch_onnxruntime.sh --target "$T" > /dev/null
RUN="$OUT/wine-run"
rm -rf "$RUN"; mkdir -p "$RUN/ort-copy"
cp "$OUT/envlight.dll" "$OUT/onnxruntime.dll" "$RUN/"
cp "$OUT/onnxruntime.dll" "$RUN/ort-copy/"
# Linked through cargo's import library, the C runtime and winpthreads static: only envlight.dll
# (and Windows' own DLLs) must be found at run time.
x86_64-w64-mingw32-gcc -std=c11 -Wall -Wextra -Werror -pedantic -O1 -Iinclude tests/c/harness*.c \
    "$OUT/libenvlight.dll.a" -static -lpthread -lm -o "$RUN/envlight_c_harness.exe"
export WINEPREFIX="${WINEPREFIX:-$TARGET_DIR/wine-prefix}" WINEDEBUG="${WINEDEBUG:--all}" WINEDLLOVERRIDES="mscoree,mshtml="
"$WINE_BIN" wineboot -u > /dev/null 2>&1 || true
# Rust's std (1.78+) imports ProcessPrng from bcryptprimitives.dll, which Windows 10+ has and Wine
# 8.0 lacks: a test-only shim then goes next to the harness (never shipped).
if [[ ! -f "$WINEPREFIX/drive_c/windows/system32/bcryptprimitives.dll" ]]; then
    x86_64-w64-mingw32-gcc -shared -O1 -o "$RUN/bcryptprimitives.dll" tests/unity/wine/bcryptprimitives_shim.c -lbcrypt
    echo "wine: $("$WINE_BIN" --version 2>/dev/null) has no bcryptprimitives.dll; using the test-only shim (tests/unity/wine/)"
fi
win() { "$WINE_BIN" winepath -w "$1" 2>/dev/null; }
cd "$RUN"
# ENVLIGHT_ORT_PATH (a Linux path, when the caller set one) means nothing to Windows: the harness
# finds onnxruntime.dll next to envlight.dll (search step 3), as a Unity player does.
# --no-uaf: the harness's deliberate use of a freed handle (detected "where cheap, not
# guaranteed", envlight_estimator_free) reads memory Wine's heap may already have unmapped: in
# library 1.2.3, with a heap layout that moved by a few allocations, it faulted there
# (2026-12-24). Linux and qemu still run it; under Wine it is undefined behaviour, not a check.
set +e
env -u ENVLIGHT_ORT_PATH timeout 900 "$WINE_BIN" envlight_c_harness.exe --no-uaf \
    --fixture "$(win "$ROOT/tests/fixtures/mean_color.onnx")" --nonfinite-model "$(win "$ROOT/tests/c/nonfinite.onnx")" \
    --non-ort-lib "$(win "$RUN/envlight.dll")" --bound-models "$(win "$ROOT/tests/c/models")" \
    --ort-copy "$(win "$RUN/ort-copy/onnxruntime.dll")" > harness.log 2>&1
rc=$?
set -e
tr -d '\r' < harness.log | grep -E "^FAIL|^  |passed" | tail -n 40
echo "harness under Wine ($("$WINE_BIN" --version 2>/dev/null)): exit $rc (full log: ${RUN#$ROOT/}/harness.log)"
exit "$rc"
