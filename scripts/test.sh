#!/usr/bin/env bash
# The test command (README, CI): every suite of the project, on this machine's CPU.
#   1. Rust unit + integration tests of both crates: the library (SH closed forms, frames, ONNX
#      Runtime inference through the analytic fixture and the shipped model, stability, header
#      freshness) and the lab (dataset, synth, eval, model stability on real panoramas)
#   2. the C harness against the release cdylib, under valgrind memcheck, the runtime-search
#      decoys (a fake ONNX Runtime planted where envlight must not look) and the struct_size
#      client built against the saved 1.0 header and the current one (tests/abi/)
#   3. the C stress test (16 threads) and a short run of it under memcheck
#   4. the Unity package's mono/NUnit tests, stub compile checks and .meta checks
#   5. the Python training pipeline's tests and its 2-process DDP (gloo) smoke run
# Each suite prints its own "N passed, N failed" line and one line saying what it skipped; the
# script stops at the first failure. A clone without ../shared (the HDR panoramas beside the
# repository) skips the tests that need them, naming them; CI, which has them, sets
# ENVLIGHT_REQUIRE_SHARED=1 so that those tests fail there if the panoramas are missing.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export ENVLIGHT_ORT_PATH="${ENVLIGHT_ORT_PATH:-$PWD/third_party/onnxruntime/lib/libonnxruntime.so}"
# Tests that skip append their names here (lab/tests/common/mod.rs); cargo captures their output.
ENVLIGHT_SKIP_LOG="$(mktemp)"
export ENVLIGHT_SKIP_LOG
trap 'rm -f "$ENVLIGHT_SKIP_LOG"' EXIT
skipped() { # skipped SUITE [WHY]: the suite's one line about what it skipped
    if [[ -s "$ENVLIGHT_SKIP_LOG" ]]; then
        echo "== $1 skipped: $(sort -u "$ENVLIGHT_SKIP_LOG" | paste -sd ' ') (${2:-need ../shared/hdri, absent in this clone})"
    else
        echo "== $1 skipped: nothing"
    fi
    : > "$ENVLIGHT_SKIP_LOG"
}

echo "== 1/5 cargo test"
cargo test --release --workspace
cargo build --release --workspace
skipped "1/5 cargo test"

echo "== 2/5 C harness (valgrind memcheck)"
bash tests/c/run.sh --profile release --valgrind --no-build
bash tests/c/decoys/run.sh --profile release
bash tests/abi/run.sh --no-build
skipped "2/5 C harness"

echo "== 3/5 C stress"
bash tests/stress/run.sh 16 2000
bash tests/stress/run.sh --valgrind 4 100 classical
skipped "3/5 C stress"

echo "== 4/5 Unity package"
bash tests/unity/run.sh
skipped "4/5 Unity package"

echo "== 5/5 training pipeline"
python3 -m pytest -q -rs -p no:cacheprovider training/tests | tee "$ENVLIGHT_SKIP_LOG.pytest"
grep -oE '^SKIPPED \[[0-9]+\] [^ ]+' "$ENVLIGHT_SKIP_LOG.pytest" | cut -d' ' -f3 | sed 's/:$//' > "$ENVLIGHT_SKIP_LOG" || true
rm -f "$ENVLIGHT_SKIP_LOG.pytest"
bash training/smoke.sh
skipped "5/5 training pipeline" "reasons above"
echo "all suites passed"
