#!/usr/bin/env bash
# CI: replays every committed fuzz corpus (fuzz/corpus/<target>/) through its target's body.
#
#   scripts/fuzz_replay.sh          stable Rust, no sanitizer (`fuzz/tests/replay.rs`): the bodies'
#                                   own contract checks on every corpus file; what CI runs
#   scripts/fuzz_replay.sh --asan   the libFuzzer targets as `cargo fuzz run -O` builds them
#                                   (AddressSanitizer), -runs=0; needs nightly + cargo-fuzz and a
#                                   long cold build (about 25 minutes on 2 cores), so not in CI
set -euo pipefail
cd "$(dirname "$0")/.."
export ENVLIGHT_ORT_PATH="${ENVLIGHT_ORT_PATH:-$PWD/third_party/onnxruntime/lib/libonnxruntime.so}"
if [[ "${1:-}" != "--asan" ]]; then
    # The workspace's target folder and release settings, so the envlight and lab crates that the
    # main build compiled are reused.
    log=$(mktemp)
    rc=0
    CARGO_TARGET_DIR="$PWD/target" CARGO_PROFILE_RELEASE_DEBUG=0 CARGO_PROFILE_RELEASE_CODEGEN_UNITS=4 \
        cargo test --release --manifest-path fuzz/Cargo.toml --no-default-features --test replay -- --nocapture \
        > "$log" 2>&1 || rc=$?
    if [[ $rc -ne 0 ]]; then tail -n 60 "$log" >&2; echo "error: the fuzz corpus replay failed" >&2; fi
    grep -E "^fuzz replay|^test result" "$log" || true
    rm -f "$log"
    exit "$rc"
fi
warn() {
    echo "WARNING: ======================================================================" >&2
    echo "WARNING: $*" >&2
    echo "WARNING: the fuzz corpora were NOT replayed under AddressSanitizer" >&2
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
