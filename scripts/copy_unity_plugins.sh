#!/usr/bin/env bash
# Copies the native libraries into unity-package/Runtime/Plugins/<platform>/. The binaries are
# git-ignored (unity-package/.gitignore); their .meta files, which hold the PluginImporter
# platform settings, are committed. Run it BEFORE opening the package in Unity: Unity deletes a
# .meta whose asset is missing and would then re-import the library with default settings.
#
#   Linux x86-64 (always):  $CARGO_TARGET_DIR/release/libenvlight.so          (cargo build --release --lib)
#                           third_party/onnxruntime/lib/libonnxruntime.so     (scripts/fetch_onnxruntime.sh)
#   Android arm64 (if built): target/aarch64-linux-android/release/libenvlight.so
#                           + $ORT_ANDROID_LIB (arm64-v8a libonnxruntime.so from the onnxruntime-android AAR), optional
#   Windows x64 (if built):  target/x86_64-pc-windows-msvc/release/envlight.dll + $ORT_WINDOWS_DLL (onnxruntime.dll), optional
#   iOS (if built):          target/aarch64-apple-ios/release/libenvlight.a
#
# Options: --no-strip (keep debug info; by default the Linux/Android .so are stripped of debug
# sections, the release profile builds them with debug=1), --linux-only.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
PLUGINS="$ROOT/unity-package/Runtime/Plugins"
STRIP=1
LINUX_ONLY=0
for a in "$@"; do
  case "$a" in
    --no-strip) STRIP=0 ;;
    --linux-only) LINUX_ONLY=1 ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "unknown option $a" >&2; exit 2 ;;
  esac
done

copy() { # copy <src> <dest-relative-to-Plugins> [strip]
  local src="$1" dst="$PLUGINS/$2" strip="${3:-0}"
  [ -f "$dst.meta" ] || { echo "no committed meta for $2 (run tests/unity/gen_metas.py)" >&2; exit 1; }
  mkdir -p "$(dirname "$dst")"
  cp -f "$src" "$dst.tmp"
  if [ "$strip" = 1 ] && [ "$STRIP" = 1 ] && command -v strip >/dev/null 2>&1; then
    strip --strip-debug "$dst.tmp" 2>/dev/null || true
  fi
  mv -f "$dst.tmp" "$dst"
  printf '  %-52s <- %s (%s bytes)\n' "$2" "${src#$ROOT/}" "$(stat -c %s "$dst")"
}

echo "Copying native plugins into ${PLUGINS#$ROOT/}:"
LIB="$TARGET/release/libenvlight.so"
ORT="$ROOT/third_party/onnxruntime/lib/libonnxruntime.so"
[ -f "$LIB" ] || { echo "missing $LIB: run 'cargo build --release --lib'" >&2; exit 1; }
[ -f "$ORT" ] || { echo "missing $ORT: run scripts/fetch_onnxruntime.sh" >&2; exit 1; }
copy "$LIB" Linux/x86_64/libenvlight.so 1
copy "$ORT" Linux/x86_64/libonnxruntime.so 0

if [ "$LINUX_ONLY" = 0 ]; then
  A="$TARGET/aarch64-linux-android/release/libenvlight.so"
  if [ -f "$A" ]; then
    copy "$A" Android/arm64-v8a/libenvlight.so 0
    if [ -n "${ORT_ANDROID_LIB:-}" ]; then copy "$ORT_ANDROID_LIB" Android/arm64-v8a/libonnxruntime.so 0
    else echo "  (Android: ORT_ANDROID_LIB not set; the Android build will use the classical fallback)"; fi
  fi
  W="$TARGET/x86_64-pc-windows-msvc/release/envlight.dll"
  if [ -f "$W" ]; then
    copy "$W" Windows/x86_64/envlight.dll 0
    [ -n "${ORT_WINDOWS_DLL:-}" ] && copy "$ORT_WINDOWS_DLL" Windows/x86_64/onnxruntime.dll 0
  fi
  I="$TARGET/aarch64-apple-ios/release/libenvlight.a"
  [ -f "$I" ] && copy "$I" iOS/libenvlight.a 0
fi
echo "Done. Other platforms: see unity-package/Documentation~/index.md, 'Building the native library'."
