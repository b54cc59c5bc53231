#!/usr/bin/env bash
# arm64 (aarch64-unknown-linux-gnu, the headsets' and phones' architecture): libenvlight.so
# cross-built with Debian's aarch64-linux-gnu-gcc, ONNX Runtime from its pinned
# manylinux_2_28_aarch64 wheel next to it (scripts/fetch_onnxruntime.sh --target), and the C
# harness run under qemu-aarch64-static; then the embedded CNN's SH27 of three fixed frames
# (tests/c/cnn_sh.c) compared with the same program on x86-64 (the host's release build).
#
#   tests/c/qemu_arm64.sh [--no-build] [--max-diff TOL]     default TOL 1e-5 (relative to max |c|)
#
# qemu-user passes the host's /proc/cpuinfo through, which ONNX Runtime's cpuinfo cannot parse on
# arm64; qemu looks up absolute paths in its prefix (-L) first, so the prefix here holds an ARM
# /proc/cpuinfo (tests/c/arm64_cpuinfo.txt: 2 Neoverse-N1 cores, as Linux prints them) next to the
# cross toolchain's libraries.
# Debian packages: gcc-aarch64-linux-gnu, libc6-dev-arm64-cross, qemu-user-static; rustup target
# aarch64-unknown-linux-gnu.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
T=aarch64-unknown-linux-gnu
TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
OUT="$TARGET_DIR/$T/release"
BUILD=1; TOL=1e-5
while [[ $# -gt 0 ]]; do
    case "$1" in
        --no-build) BUILD=0; shift ;;
        --max-diff) TOL="$2"; shift 2 ;;
        *) echo "usage: $0 [--no-build] [--max-diff TOL]" >&2; exit 2 ;;
    esac
done
for tool in aarch64-linux-gnu-gcc qemu-aarch64-static; do
    command -v "$tool" > /dev/null || { echo "error: $tool not found (apt-get install gcc-aarch64-linux-gnu qemu-user-static)" >&2; exit 1; }
done
SYSROOT=/usr/aarch64-linux-gnu
if [[ "$BUILD" == 1 ]]; then
    CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc cargo build -q --release --target "$T" -p envlight --lib
fi
bash scripts/fetch_onnxruntime.sh --target "$T" > /dev/null   # also copies it next to $OUT/libenvlight.so
# qemu's prefix: the cross libraries where the arm64 loader looks, and an ARM /proc/cpuinfo.
PREFIX="$OUT/qemu-prefix"
rm -rf "$PREFIX"; mkdir -p "$PREFIX/proc"
ln -s "$SYSROOT/lib" "$PREFIX/lib"
cp tests/c/arm64_cpuinfo.txt "$PREFIX/proc/cpuinfo"
# The host's ENVLIGHT_ORT_PATH names the x86-64 runtime: the arm64 one is found next to libenvlight.so.
qemu() { env -u ENVLIGHT_ORT_PATH QEMU_LD_PREFIX="$PREFIX" qemu-aarch64-static "$@"; }

CC=aarch64-linux-gnu-gcc
"$CC" -std=c11 -Wall -Wextra -Werror -pedantic -O1 -g -Iinclude tests/c/harness*.c \
    -L"$OUT" -Wl,-rpath,"$OUT" -lenvlight -lpthread -lm -o "$OUT/envlight_c_harness"
"$CC" -std=c11 -Wall -Wextra -Werror -pedantic -O1 -Iinclude tests/c/cnn_sh.c \
    -L"$OUT" -Wl,-rpath,"$OUT" -lenvlight -lm -o "$OUT/cnn_sh"
mkdir -p "$OUT/ort-copy"
cp -L "$OUT/libonnxruntime.so" "$OUT/ort-copy/libonnxruntime.so"
set +e
qemu "$OUT/envlight_c_harness" \
    --fixture tests/fixtures/mean_color.onnx --nonfinite-model tests/c/nonfinite.onnx \
    --non-ort-lib "$OUT/libenvlight.so" --bound-models tests/c/models --ort-copy "$OUT/ort-copy/libonnxruntime.so" \
    > "$OUT/harness.log" 2>&1
rc=$?
set -e
grep -E "^FAIL|^  |passed" "$OUT/harness.log" | tail -n 30
echo "harness on arm64 under $(qemu-aarch64-static --version | head -1): exit $rc (log: ${OUT#$ROOT/}/harness.log)"
[[ $rc == 0 ]] || exit $rc

# The CNN on arm64 against x86-64.
HOST_LIB="$TARGET_DIR/release"
[[ -f "$HOST_LIB/libenvlight.so" ]] || cargo build -q --release -p envlight --lib
cc -std=c11 -Wall -Wextra -Werror -O1 -Iinclude tests/c/cnn_sh.c -L"$HOST_LIB" -Wl,-rpath,"$HOST_LIB" -lenvlight -lm \
    -o "$HOST_LIB/cnn_sh"
"$HOST_LIB/cnn_sh" > "$OUT/cnn_sh.x86_64.txt"
qemu "$OUT/cnn_sh" > "$OUT/cnn_sh.aarch64.txt"
python3 - "$OUT/cnn_sh.x86_64.txt" "$OUT/cnn_sh.aarch64.txt" "$TOL" <<'PY'
import sys
a = [float(l.split()[2]) for l in open(sys.argv[1])]
b = [float(l.split()[2]) for l in open(sys.argv[2])]
tol = float(sys.argv[3])
assert len(a) == len(b) == 81, (len(a), len(b))
scale = max(abs(v) for v in a)
diff = max(abs(x - y) for x, y in zip(a, b))
ok = diff <= tol * scale
print(f"CNN SH27, 3 frames, arm64 vs x86-64: max |diff| {diff:.3g} (max |c| {scale:.3g}, relative {diff / scale:.3g}; "
      f"bound {tol:g}): {1 if ok else 0} passed, {0 if ok else 1} failed")
sys.exit(0 if ok else 1)
PY
