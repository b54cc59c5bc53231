#!/usr/bin/env bash
# CI: replays every committed fuzz corpus (fuzz/corpus/<target>/) through its target, built as
# `cargo fuzz run -O` builds it (AddressSanitizer), with -runs=0: each file runs once, no new
# inputs are generated. A crash, an assertion of the target or a sanitizer report fails the
# script. The replay itself takes seconds; building the targets takes minutes on a cold cache.
# Needs nightly Rust and cargo-fuzz: installed here when missing; when that is impossible (no
# network) it prints a loud WARNING and exits 0, so the rest of CI still runs.
set -euo pipefail
cd "$(dirname "$0")/.."
warn() {
    echo "WARNING: ======================================================================" >&2
    echo "WARNING: $*" >&2
    echo "WARNING: the fuzz corpora were NOT replayed" >&2
    echo "WARNING: ======================================================================" >&2
    exit 0
}
if ! rustup run nightly rustc --version >/dev/null 2>&1; then
    rustup toolchain install nightly --profile minimal || warn "rustup could not install the nightly toolchain"
fi
if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
    cargo install cargo-fuzz --locked || warn "cargo-fuzz is missing and could not be installed"
fi
export ENVLIGHT_ORT_PATH="${ENVLIGHT_ORT_PATH:-$PWD/third_party/onnxruntime/lib/libonnxruntime.so}"
cargo +nightly fuzz build -O
triple="$(rustc +nightly -vV | sed -n 's/^host: //p')"
bin="fuzz/target/${triple}/release"
start=$(date +%s)
n=0
for t in $(cargo +nightly fuzz list); do
    corpus="fuzz/corpus/${t}"
    [[ -d "${corpus}" ]] || { echo "error: no corpus for fuzz target ${t} (${corpus})" >&2; exit 1; }
    files=$(find "${corpus}" -type f | wc -l)
    "${bin}/${t}" -runs=0 -rss_limit_mb=4096 "${corpus}" > "/tmp/envlight-replay-${t}.log" 2>&1 \
        || { tail -n 40 "/tmp/envlight-replay-${t}.log" >&2; echo "error: replaying ${corpus} failed" >&2; exit 1; }
    echo "fuzz replay: ${t}: ${files} corpus files, no failure"
    n=$((n + files))
done
echo "fuzz replay: ${n} files in $(( $(date +%s) - start )) s"
