#!/usr/bin/env bash
# Builds the Unity package's native plugins that this (Linux x86-64) machine can build and puts
# them where Unity expects them (the committed .meta files hold the import settings):
#
#   Linux x86-64   Runtime/Plugins/Linux/x86_64/libenvlight.so      cargo build --release -p envlight --lib
#                  Runtime/Plugins/Linux/x86_64/libonnxruntime.so   scripts/fetch_onnxruntime.sh (pinned PyPI wheel)
#   Windows x64    Runtime/Plugins/Windows/x86_64/envlight.dll      cargo, target x86_64-pc-windows-gnu, MinGW-w64 linker
#                  Runtime/Plugins/Windows/x86_64/onnxruntime.dll   the pinned PyPI win_amd64 wheel (sha256 below)
#
# then checks that envlight.dll exports every function of include/envlight.h (objdump -p), writes
# Runtime/Plugins/SHA256SUMS for every plugin binary present (sha256sum format, paths relative to
# Runtime/Plugins; `cd unity-package/Runtime/Plugins && sha256sum -c --ignore-missing SHA256SUMS`
# verifies them, as tests/unity/run.sh does), and, with --wine, cross-compiles the C harness
# (tests/c/harness.c) and runs it under wine64 next to envlight.dll and onnxruntime.dll.
# The binaries are git-ignored (unity-package/.gitignore); the script, SHA256SUMS and the metas are
# committed. Android and Apple plugins need the NDK / Xcode: see unity-package/Documentation~/index.md.
#
# It also installs ONNX Runtime's ThirdPartyNotices.txt as Runtime/Plugins/onnxruntime-ThirdPartyNotices.txt.
#
#   scripts/build_unity_plugins.sh [--linux] [--windows] [--wine] [--no-build] [--verify]
#     no platform flag = --linux --windows; --no-build copies what cargo built before;
#     --verify only checks the present binaries against SHA256SUMS.
# Debian packages: gcc-mingw-w64-x86-64 (MinGW-w64), wine64 (for --wine); rustup target
# x86_64-pc-windows-gnu; python3 with pip (wheel download). Writes only under target/,
# third_party/ and unity-package/Runtime/Plugins/.
set -euo pipefail

ORT_VERSION="1.31.1"
WIN_WHEEL="onnxruntime-${ORT_VERSION}-cp311-cp311-win_amd64.whl"
# sha256 of the wheel as downloaded from PyPI with pip (which checks it against the index's digest).
WIN_WHEEL_SHA256="c3d91b5de31e2fc82d71bd65b2b22bddee8b49057a3a36338e9a868e0ea90c05"
WIN_TARGET="x86_64-pc-windows-gnu"

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TARGET_DIR="${CARGO_TARGET_DIR:-${ROOT}/target}"
PLUGINS="${ROOT}/unity-package/Runtime/Plugins"
WIN_CACHE="${ROOT}/third_party/onnxruntime-win"
SUMS="${PLUGINS}/SHA256SUMS"

LINUX=0; WINDOWS=0; WINE=0; BUILD=1; VERIFY=0
for a in "$@"; do
  case "$a" in
    --linux) LINUX=1 ;;
    --windows) WINDOWS=1 ;;
    --wine) WINE=1 ;;
    --no-build) BUILD=0 ;;
    --verify) VERIFY=1 ;;
    -h|--help) sed -n '2,26p' "$0"; exit 0 ;;
    *) echo "unknown option $a (see --help)" >&2; exit 2 ;;
  esac
done
[ "$LINUX$WINDOWS" = "00" ] && { LINUX=1; WINDOWS=1; }

say() { printf '== %s\n' "$*"; }
die() { printf 'error: %s\n' "$*" >&2; exit 1; }
sha() { sha256sum "$1" | cut -d' ' -f1; }
size() { stat -c %s "$1"; }

install_plugin() { # install_plugin <src> <path relative to Plugins> [strip-tool]
  local src="$1" rel="$2" strip_tool="${3:-}" dst="${PLUGINS}/$2"
  [ -f "${dst}.meta" ] || die "no committed meta for ${rel} (tests/unity/gen_metas.py knows the plugin slots)"
  mkdir -p "$(dirname "$dst")"
  cp -f "$src" "${dst}.tmp"
  # The release profile keeps debug info (debug = 1); the plugin does not need it. SOURCE_DATE_EPOCH=0
  # makes strip write a fixed PE timestamp, so the same input always gives the same bytes (SHA256SUMS).
  if [ -n "$strip_tool" ]; then SOURCE_DATE_EPOCH=0 "$strip_tool" --strip-debug "${dst}.tmp"; fi
  mv -f "${dst}.tmp" "$dst"
  printf '   %-42s %10s bytes  sha256 %s\n' "$rel" "$(size "$dst")" "$(sha "$dst")"
}

write_sums() {
  local tmp="${SUMS}.tmp"
  ( cd "$PLUGINS" && find . -type f \( -name '*.so' -o -name '*.dll' -o -name '*.a' -o -name '*.dylib' \) -printf '%P\n' | LC_ALL=C sort \
      | while read -r f; do printf '%s  %s\n' "$(sha "$f")" "$f"; done ) > "$tmp"
  mv -f "$tmp" "$SUMS"
  say "wrote ${SUMS#$ROOT/} ($(wc -l < "$SUMS") binaries)"
}

if [ "$VERIFY" = 1 ]; then
  [ -f "$SUMS" ] || die "no ${SUMS#$ROOT/}"
  ( cd "$PLUGINS" && sha256sum -c --ignore-missing "$(basename "$SUMS")" )
  exit $?
fi

# onnxruntime.dll, its LICENSE and ThirdPartyNotices.txt from the pinned win_amd64 wheel (cached under
# third_party/; the wheel's sha256 is checked before anything is unpacked).
fetch_win_ort() {
  mkdir -p "$WIN_CACHE"
  if [ -f "${WIN_CACHE}/onnxruntime.dll" ] && [ "$(cat "${WIN_CACHE}/.wheel_sha256" 2>/dev/null)" = "$WIN_WHEEL_SHA256" ]; then return 0; fi
  local tmp got
  tmp="$(mktemp -d)"
  python3 -m pip download --quiet --no-deps --only-binary=:all: --platform win_amd64 --python-version 3.11 \
    --implementation cp --abi cp311 "onnxruntime==${ORT_VERSION}" -d "$tmp"
  [ -f "${tmp}/${WIN_WHEEL}" ] || { rm -rf "$tmp"; die "pip did not produce ${WIN_WHEEL}"; }
  got="$(sha "${tmp}/${WIN_WHEEL}")"
  [ "$got" = "$WIN_WHEEL_SHA256" ] || { rm -rf "$tmp"; die "sha256 mismatch for ${WIN_WHEEL}: expected ${WIN_WHEEL_SHA256}, got ${got}"; }
  python3 - "${tmp}/${WIN_WHEEL}" "$WIN_CACHE" <<'PY'
import os, shutil, sys, zipfile
wheel, out = sys.argv[1:3]
with zipfile.ZipFile(wheel) as z:
    for member, name in (("onnxruntime/capi/onnxruntime.dll", "onnxruntime.dll"), ("onnxruntime/LICENSE", "LICENSE"),
                         ("onnxruntime/ThirdPartyNotices.txt", "ThirdPartyNotices.txt")):
        with z.open(member) as src, open(os.path.join(out, name + ".tmp"), "wb") as dst:
            shutil.copyfileobj(src, dst)
        os.replace(os.path.join(out, name + ".tmp"), os.path.join(out, name))
PY
  rm -rf "$tmp"
  echo "$WIN_WHEEL_SHA256" > "${WIN_CACHE}/.wheel_sha256"
}

header_functions() { grep -oE '^[a-z_ 0-9]+[ *]+(envlight_[a-z_0-9]+)\(' "${ROOT}/include/envlight.h" | grep -oE 'envlight_[a-z_0-9]+' | LC_ALL=C sort -u; }

# ---------------------------------------------------------------- Linux x86-64
if [ "$LINUX" = 1 ]; then
  say "Linux x86-64"
  if [ "$BUILD" = 1 ]; then cargo build --release -p envlight --lib; fi
  [ -f "${TARGET_DIR}/release/libenvlight.so" ] || die "${TARGET_DIR}/release/libenvlight.so missing"
  "${ROOT}/scripts/fetch_onnxruntime.sh" > /dev/null
  install_plugin "${TARGET_DIR}/release/libenvlight.so" Linux/x86_64/libenvlight.so strip
  install_plugin "${ROOT}/third_party/onnxruntime/lib/libonnxruntime.so" Linux/x86_64/libonnxruntime.so
fi

# ---------------------------------------------------------------- Windows x64
if [ "$WINDOWS" = 1 ]; then
  say "Windows x64 (${WIN_TARGET}, MinGW-w64)"
  command -v x86_64-w64-mingw32-gcc > /dev/null || die "x86_64-w64-mingw32-gcc not found: apt-get install gcc-mingw-w64-x86-64"
  if [ "$BUILD" = 1 ]; then
    rustup target list --installed 2>/dev/null | grep -qx "$WIN_TARGET" || die "Rust target missing: rustup target add ${WIN_TARGET}"
    # No .cargo/config.toml: the linker is chosen here, for this build only.
    CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc cargo build --release --target "$WIN_TARGET" -p envlight --lib
  fi
  DLL="${TARGET_DIR}/${WIN_TARGET}/release/envlight.dll"
  [ -f "$DLL" ] || die "$DLL missing"

  fetch_win_ort
  install_plugin "$DLL" Windows/x86_64/envlight.dll x86_64-w64-mingw32-strip
  install_plugin "${WIN_CACHE}/onnxruntime.dll" Windows/x86_64/onnxruntime.dll

  # The DLL must export the whole C ABI (and is checked against the header, not a hand-written list).
  EXPORTS="${TARGET_DIR}/unity-plugins/envlight.dll.exports"
  mkdir -p "$(dirname "$EXPORTS")"
  x86_64-w64-mingw32-objdump -p "${PLUGINS}/Windows/x86_64/envlight.dll" > "${EXPORTS}.objdump"
  grep -oE '\] envlight_[a-z_0-9]+' "${EXPORTS}.objdump" | cut -c3- | LC_ALL=C sort -u > "$EXPORTS"
  missing="$(LC_ALL=C comm -23 <(header_functions) "$EXPORTS")"
  [ -z "$missing" ] || die "envlight.dll does not export: ${missing}"
  say "envlight.dll exports all $(header_functions | wc -l) functions of include/envlight.h ($(wc -l < "$EXPORTS") envlight_* exports)"
  say "envlight.dll imports: $(grep -oE 'DLL Name: .*' "${EXPORTS}.objdump" | cut -c11- | LC_ALL=C sort -fu | tr '\n' ' ')"
fi

# ONNX Runtime's own third-party notices travel with its binaries (Third Party Notices.md points here).
fetch_win_ort
cp -f "${WIN_CACHE}/ThirdPartyNotices.txt" "${PLUGINS}/onnxruntime-ThirdPartyNotices.txt"
write_sums

# ---------------------------------------------------------------- the C harness under Wine
if [ "$WINE" = 1 ]; then
  say "C harness (tests/c/harness.c) for Windows, under Wine"
  WINE_BIN="$(command -v wine64 || command -v wine || true)"
  [ -n "$WINE_BIN" ] || die "wine64 not found: apt-get install wine64"
  RUN="${TARGET_DIR}/unity-plugins/wine-run"
  rm -rf "$RUN"; mkdir -p "$RUN"
  cp "${PLUGINS}/Windows/x86_64/envlight.dll" "${PLUGINS}/Windows/x86_64/onnxruntime.dll" "$RUN/"
  # Linked against envlight.dll through cargo's import library (not the static libenvlight.a), with the
  # C runtime and winpthreads static, so only envlight.dll (and system DLLs) must be found at run time.
  x86_64-w64-mingw32-gcc -std=c11 -Wall -Wextra -Werror -O1 -I"${ROOT}/include" "${ROOT}/tests/c/harness.c" \
    "${TARGET_DIR}/${WIN_TARGET}/release/libenvlight.dll.a" -static -lpthread -lm -o "${RUN}/envlight_c_harness.exe"
  export WINEPREFIX="${WINEPREFIX:-${TARGET_DIR}/wine-prefix}" WINEDEBUG="${WINEDEBUG:-err+module,-all}" WINEDLLOVERRIDES="${WINEDLLOVERRIDES:-mscoree,mshtml=}"
  # envlight.dll imports bcryptprimitives.dll (ProcessPrng, used by Rust's std; Windows 10+). Wine 8.0
  # lacks it: a test-only shim goes next to the harness then, and the log says so. Never shipped.
  "$WINE_BIN" wineboot -u > /dev/null 2>&1 || true
  if [ ! -f "${WINEPREFIX}/drive_c/windows/system32/bcryptprimitives.dll" ]; then
    x86_64-w64-mingw32-gcc -shared -O1 -o "${RUN}/bcryptprimitives.dll" "${ROOT}/tests/unity/wine/bcryptprimitives_shim.c" -lbcrypt
    say "this Wine ($("$WINE_BIN" --version 2>/dev/null)) has no bcryptprimitives.dll: using the test-only shim tests/unity/wine/bcryptprimitives_shim.c"
  fi
  set +e
  ( cd "$RUN" && timeout 600 "$WINE_BIN" envlight_c_harness.exe --fixture "${ROOT}/tests/fixtures/mean_color.onnx" \
      --nonfinite-model "${ROOT}/tests/c/nonfinite.onnx" ) > "${RUN}/harness.log" 2>&1
  rc=$?
  set -e
  tail -n 25 "${RUN}/harness.log"
  say "harness under Wine: exit ${rc} (full log: ${RUN#$ROOT/}/harness.log)"
  exit "$rc"
fi
