#!/usr/bin/env bash
# ThreadSanitizer over the C ABI: libenvlight.so built with nightly `-Zsanitizer=thread
# -Zbuild-std` (std itself instrumented, so that its locks are seen) and tests/stress/reset_race.c
# (threads sharing one estimator while others reset it) compiled with -fsanitize=thread and linked
# with the toolchain's own TSan runtime (gcc's libtsan lacks __tsan_memcpy, which LLVM-instrumented
# code calls). Fails on any ThreadSanitizer report.
#
# history_size=7: with the default, TSan v3 recycles its per-thread trace so often on a busy 2-core
# machine (threads interleaved by the scheduler, each running long instrumented stretches) that it
# misses races (a two-thread counter race with 10^5 increments each was found in 2 of 6 runs at
# the default, 6 of 6 at 7). Checked by hand on this code: reset() taking the probe's lock only to
# get a pointer and resetting the probe after releasing it gave 72 reports (8 threads x 60
# iterations, CNN); the code as it is gives 0.
#
#   tests/stress/tsan.sh [threads] [iterations] [cnn|classical]     default 8 60 cnn
#
# Needs: rustup toolchain nightly with rust-src (installed when missing), gcc. Writes target/tsan/.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
T="$(rustc -vV | sed -n 's/^host: //p')"
TD="${CARGO_TARGET_DIR:-$ROOT/target}/tsan"
if ! rustup run nightly rustc --version > /dev/null 2>&1; then
    rustup toolchain install nightly --profile minimal --component rust-src
fi
rustup component list --toolchain nightly --installed 2>/dev/null | grep -q '^rust-src' \
    || rustup component add rust-src --toolchain nightly
# RUSTFLAGS reach only the target crates (with --target, build scripts and proc macros are host
# code, built without the sanitizer).
RUSTFLAGS="-Zsanitizer=thread" cargo +nightly build -q --release -Zbuild-std --target "$T" --target-dir "$TD" \
    -p envlight --lib
LIB="$TD/$T/release"
RT="$(rustc +nightly --print sysroot)/lib/rustlib/$T/lib/librustc-nightly_rt.tsan.a"
[[ -f "$RT" ]] || { echo "error: no TSan runtime at $RT" >&2; exit 1; }
EXE="$LIB/reset_race"
cc -std=c11 -O1 -g -fsanitize=thread -Wall -Wextra -Werror -Iinclude -c tests/stress/reset_race.c -o "$EXE.o"
# The runtime goes into the executable and is exported, so that libenvlight.so's __tsan_* calls
# bind to it; -fsanitize is left off the link so that gcc's own libtsan stays out.
cc "$EXE.o" -o "$EXE" -Wl,--whole-archive "$RT" -Wl,--no-whole-archive -Wl,--export-dynamic \
    -L"$LIB" -Wl,-rpath,"$LIB" -lenvlight -lpthread -ldl -lm -lrt -lstdc++
LOG="$LIB/reset_race.tsan.log"
set +e
TSAN_OPTIONS="halt_on_error=0 exitcode=66 history_size=7 ${TSAN_OPTIONS:-}" "$EXE" "${1:-8}" "${2:-60}" "${3:-cnn}" > "$LOG" 2>&1
rc=$?
set -e
reports=$(grep -c '^WARNING: ThreadSanitizer' "$LOG" || true)
grep -E '^reset_race|passed' "$LOG" || true
if [[ "$reports" != 0 || $rc != 0 ]]; then
    grep -A30 -m3 '^WARNING: ThreadSanitizer' "$LOG" | head -n 100
    echo "ThreadSanitizer: $reports reports, exit $rc (log: ${LOG#$ROOT/})"
    exit 1
fi
echo "ThreadSanitizer: 0 reports (log: ${LOG#$ROOT/})"
