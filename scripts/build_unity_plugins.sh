#!/usr/bin/env bash
# Builds the Unity package's native plugins that this (Linux x86-64) machine can build and puts
# them where Unity expects them (the committed .meta files hold the import settings):
#
#   Linux x86-64   Runtime/Plugins/Linux/x86_64/libenvlight.so      cargo build --release -p envlight --lib
#                  Runtime/Plugins/Linux/x86_64/libonnxruntime.so   scripts/fetch_onnxruntime.sh (pinned PyPI wheel)
#   Windows x64    Runtime/Plugins/Windows/x86_64/envlight.dll      cargo, target x86_64-pc-windows-gnu, MinGW-w64 linker
#                  Runtime/Plugins/Windows/x86_64/onnxruntime.dll   the pinned PyPI win_amd64 wheel (sha256 below)
#
# then checks that envlight.dll exports every function of include/envlight.h (objdump -p), updates
# Runtime/Plugins/SHA256SUMS for the plugin binaries it installed, keeping every other platform's
# entries (sha256sum format, paths relative to Runtime/Plugins, `#` comment lines saying what built
# them; `cd unity-package/Runtime/Plugins && sha256sum -c --ignore-missing SHA256SUMS` verifies
# them, as tests/unity/run.sh does), and, with --wine, runs the C harness under Wine
# (tests/c/wine.sh). The binaries are git-ignored (unity-package/.gitignore); the script,
# SHA256SUMS and the metas are committed. Android and Apple plugins need the NDK / Xcode: see
# unity-package/Documentation~/index.md.
#
# Reproducible: envlight's binaries are built in their own target folder, at a fixed absolute path
# ($ENVLIGHT_PLUGIN_BUILD_DIR, default /tmp/envlight-unity-plugins: GNU ld orders a DLL's import
# tables by the paths of its input libraries, and rustc writes the raw-dylib import libraries of
# windows-sys there, so the folder must not depend on where the repository is), with fixed flags (release profile, no debug info, 4 codegen units, debug info stripped by rustc),
# every build path remapped (--remap-path-prefix: the repository, $CARGO_HOME, the Rust sysroot),
# no PE timestamp (-Wl,--no-insert-timestamp) and SOURCE_DATE_EPOCH=0, so that the same commit
# built with the same toolchain (rustc and MinGW-w64 versions are recorded in SHA256SUMS) gives the
# same bytes in any directory. ONNX Runtime's binaries are the pinned wheels' own files.
#
# It also installs ONNX Runtime's ThirdPartyNotices.txt as Runtime/Plugins/onnxruntime-ThirdPartyNotices.txt.
#
#   scripts/build_unity_plugins.sh [--linux] [--windows] [--wine] [--no-build] [--verify]
#     no platform flag = --linux --windows; --no-build copies what the script built before;
#     --verify only checks the present binaries against SHA256SUMS.
# Debian packages: gcc-mingw-w64-x86-64 (MinGW-w64), wine64 (for --wine); rustup target
# x86_64-pc-windows-gnu; python3 with pip (wheel download). Writes only under the build folder,
# target/, third_party/ and unity-package/Runtime/Plugins/.
set -euo pipefail

WIN_TARGET="x86_64-pc-windows-gnu"

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${ENVLIGHT_PLUGIN_BUILD_DIR:-/tmp/envlight-unity-plugins}"
PLUGINS="${ROOT}/unity-package/Runtime/Plugins"
SUMS="${PLUGINS}/SHA256SUMS"

LINUX=0; WINDOWS=0; WINE=0; BUILD=1; VERIFY=0
for a in "$@"; do
  case "$a" in
    --linux) LINUX=1 ;;
    --windows) WINDOWS=1 ;;
    --wine) WINE=1 ;;
    --no-build) BUILD=0 ;;
    --verify) VERIFY=1 ;;
    -h|--help) sed -n '2,34p' "$0"; exit 0 ;;
    *) echo "unknown option $a (see --help)" >&2; exit 2 ;;
  esac
done
[ "$LINUX$WINDOWS" = "00" ] && { LINUX=1; WINDOWS=1; }

say() { printf '== %s\n' "$*"; }
die() { printf 'error: %s\n' "$*" >&2; exit 1; }
sha() { sha256sum "$1" | cut -d' ' -f1; }
size() { stat -c %s "$1"; }

INSTALLED=()   # paths (relative to Plugins) installed by this run
install_plugin() { # install_plugin <src> <path relative to Plugins>
  local src="$1" rel="$2" dst="${PLUGINS}/$2"
  [ -f "${dst}.meta" ] || die "no committed meta for ${rel} (tests/unity/gen_metas.py knows the plugin slots)"
  mkdir -p "$(dirname "$dst")"
  cp -f "$src" "${dst}.tmp"
  mv -f "${dst}.tmp" "$dst"
  INSTALLED+=("$rel")
  printf '   %-42s %10s bytes  sha256 %s\n' "$rel" "$(size "$dst")" "$(sha "$dst")"
}

# The same bytes for the same commit and toolchain, wherever the repository lies (header).
reproducible_cargo() { # reproducible_cargo <debuginfo|symbols> <extra rustflags> <cargo build args...>
  local strip="$1" extra="$2"; shift 2
  local sysroot; sysroot="$(rustc --print sysroot)"
  RUSTFLAGS="--remap-path-prefix=${ROOT}=/envlight --remap-path-prefix=${CARGO_HOME:-$HOME/.cargo}=/cargo \
--remap-path-prefix=${sysroot}=/rust ${extra}" \
  CARGO_PROFILE_RELEASE_DEBUG=0 CARGO_PROFILE_RELEASE_STRIP="$strip" CARGO_PROFILE_RELEASE_CODEGEN_UNITS=4 \
  CARGO_PROFILE_RELEASE_INCREMENTAL=false SOURCE_DATE_EPOCH=0 \
    cargo build --release --target-dir "$BUILD_DIR" -p envlight --lib "$@"
}

# Updates the entries of the binaries this run installed and keeps every other line (other
# platforms' binaries, built elsewhere or earlier), then the comment lines saying what built them.
write_sums() {
  local tmp="${SUMS}.tmp" rel
  : > "$tmp"
  for rel in "${INSTALLED[@]}"; do
    printf '%s  %s\n' "$(sha "${PLUGINS}/${rel}")" "$rel" >> "$tmp"
  done
  if [ -f "$SUMS" ]; then
    while read -r sum path; do
      [ -z "$sum" ] && continue
      case "$sum" in \#*) continue ;; esac
      printf '%s\n' "${INSTALLED[@]}" | grep -qxF "$path" || printf '%s  %s\n' "$sum" "$path" >> "$tmp"
    done < "$SUMS"
  fi
  { LC_ALL=C sort -k2 "$tmp"
    printf '# envlight binaries: scripts/build_unity_plugins.sh (reproducible) at %s, %s' \
      "$(git -C "$ROOT" describe --always --dirty 2>/dev/null || echo unknown)" "$(rustc --version)"
    if [ "$WINDOWS" = 1 ]; then printf ', %s' "$(x86_64-w64-mingw32-gcc --version | head -1)"; fi
    printf '\n# onnxruntime binaries: the pinned PyPI wheels of scripts/fetch_onnxruntime.sh\n'
  } > "${tmp}.sorted"
  mv -f "${tmp}.sorted" "$SUMS"; rm -f "$tmp"
  say "updated ${SUMS#$ROOT/}: ${#INSTALLED[@]} binaries from this run, $(grep -cv '^#' "$SUMS") listed"
}

if [ "$VERIFY" = 1 ]; then
  [ -f "$SUMS" ] || die "no ${SUMS#$ROOT/}"
  ( cd "$PLUGINS" && sha256sum -c --ignore-missing "$(basename "$SUMS")" )
  exit $?
fi

header_functions() { grep -oE '^[a-z_ 0-9]+[ *]+(envlight_[a-z_0-9]+)\(' "${ROOT}/include/envlight.h" | grep -oE 'envlight_[a-z_0-9]+' | LC_ALL=C sort -u; }

# ---------------------------------------------------------------- Linux x86-64
if [ "$LINUX" = 1 ]; then
  say "Linux x86-64"
  HOST="$(rustc -vV | sed -n 's/^host: //p')"
  if [ "$BUILD" = 1 ]; then reproducible_cargo debuginfo "" --target "$HOST"; fi
  SO="${BUILD_DIR}/${HOST}/release/libenvlight.so"
  [ -f "$SO" ] || die "$SO missing"
  ORT_SO="$("${ROOT}/scripts/fetch_onnxruntime.sh" --print-path)"
  install_plugin "$SO" Linux/x86_64/libenvlight.so
  install_plugin "$ORT_SO" Linux/x86_64/libonnxruntime.so
fi

# ---------------------------------------------------------------- Windows x64
if [ "$WINDOWS" = 1 ]; then
  say "Windows x64 (${WIN_TARGET}, MinGW-w64)"
  command -v x86_64-w64-mingw32-gcc > /dev/null || die "x86_64-w64-mingw32-gcc not found: apt-get install gcc-mingw-w64-x86-64"
  if [ "$BUILD" = 1 ]; then
    rustup target list --installed 2>/dev/null | grep -qx "$WIN_TARGET" || die "Rust target missing: rustup target add ${WIN_TARGET}"
    # No .cargo/config.toml: the linker is chosen here, for this build only.
    CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc \
      reproducible_cargo symbols "-Clink-arg=-Wl,--no-insert-timestamp" --target "$WIN_TARGET"
  fi
  DLL="${BUILD_DIR}/${WIN_TARGET}/release/envlight.dll"
  [ -f "$DLL" ] || die "$DLL missing"

  ORT_DLL="$("${ROOT}/scripts/fetch_onnxruntime.sh" --target "$WIN_TARGET" --print-path)"
  install_plugin "$DLL" Windows/x86_64/envlight.dll
  install_plugin "$ORT_DLL" Windows/x86_64/onnxruntime.dll

  # The DLL must export the whole C ABI (and is checked against the header, not a hand-written list).
  EXPORTS="${BUILD_DIR}/envlight.dll.exports"
  mkdir -p "$(dirname "$EXPORTS")"
  x86_64-w64-mingw32-objdump -p "${PLUGINS}/Windows/x86_64/envlight.dll" > "${EXPORTS}.objdump"
  grep -oE '\] envlight_[a-z_0-9]+' "${EXPORTS}.objdump" | cut -c3- | LC_ALL=C sort -u > "$EXPORTS"
  missing="$(LC_ALL=C comm -23 <(header_functions) "$EXPORTS")"
  [ -z "$missing" ] || die "envlight.dll does not export: ${missing}"
  say "envlight.dll exports all $(header_functions | wc -l) functions of include/envlight.h ($(wc -l < "$EXPORTS") envlight_* exports)"
  say "envlight.dll imports: $(grep -oE 'DLL Name: .*' "${EXPORTS}.objdump" | cut -c11- | LC_ALL=C sort -fu | tr '\n' ' ')"
fi

# ONNX Runtime's own third-party notices travel with its binaries (Third Party Notices.md points here).
ORT_NOTICES="$(dirname "$("${ROOT}/scripts/fetch_onnxruntime.sh" --target "$WIN_TARGET" --print-path)")/ThirdPartyNotices.txt"
cp -f "$ORT_NOTICES" "${PLUGINS}/onnxruntime-ThirdPartyNotices.txt"
write_sums

# ---------------------------------------------------------------- the C harness under Wine
if [ "$WINE" = 1 ]; then
  say "C harness (tests/c/harness*.c) for Windows, under Wine"
  exec bash "${ROOT}/tests/c/wine.sh"
fi
