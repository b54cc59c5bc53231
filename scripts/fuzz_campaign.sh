#!/usr/bin/env bash
# One bounded fuzzing campaign: each named target in turn (never in parallel), one libFuzzer
# process on one core, for SECONDS, then the corpus minimised (libFuzzer -merge=1, what
# `cargo fuzz cmin` runs) into fuzz/corpus/<target>/. The log of each run is kept, trimmed, in
# fuzz/logs/<target>.txt (first and last lines plus libFuzzer's final stats).
#
#   scripts/fuzz_campaign.sh SECONDS target...
#
# Needs the targets built first: `cargo +nightly fuzz build -O` (AddressSanitizer, release with
# debug assertions off, as `cargo fuzz run -O` uses).
set -uo pipefail
cd "$(dirname "$0")/.."
secs="$1"; shift
export ENVLIGHT_ORT_PATH="${ENVLIGHT_ORT_PATH:-$PWD/third_party/onnxruntime/lib/libonnxruntime.so}"
bin=fuzz/target/x86_64-unknown-linux-gnu/release
work="${FUZZ_WORK:-/tmp/envlight-fuzz-work}"
for t in "$@"; do
    mkdir -p "fuzz/corpus/$t" fuzz/logs "$work/$t/new" "$work/$t/min" "fuzz/artifacts/$t"
    rm -rf "$work/$t/min"/*
    seeds=()
    extra=()
    case "$t" in
        model_loader)
            mkdir -p "$work/$t/seeds"
            cp tests/fixtures/*.onnx tests/c/*.onnx tests/c/models/*.onnx "$work/$t/seeds/"
            seeds=("$work/$t/seeds"); extra=(-max_len=65536) ;;
    esac
    full="$work/$t/full.log"
    cmd=("$bin/$t" -max_total_time="$secs" -print_final_stats=1 -rss_limit_mb=4096
         -artifact_prefix="fuzz/artifacts/$t/" "${extra[@]}" "$work/$t/new" "fuzz/corpus/$t" "${seeds[@]}")
    start=$(date -u +%FT%TZ)
    "${cmd[@]}" > "$full" 2>&1
    rc=$?
    "$bin/$t" -merge=1 -rss_limit_mb=4096 "${extra[@]}" "$work/$t/min" "fuzz/corpus/$t" "$work/$t/new" "${seeds[@]}" \
        > "$work/$t/merge.log" 2>&1
    mrc=$?
    {
        echo "date: $start  host: $(nproc) CPUs (shared), one libFuzzer process"
        echo "command: ${cmd[*]}"
        echo "exit: $rc   merge exit: $mrc   corpus after merge: $(ls "$work/$t/min" | wc -l) files, $(du -sk "$work/$t/min" | cut -f1) KiB"
        echo "--- first lines"
        head -n 25 "$full"
        echo "--- last lines"
        grep -v '^stat::' "$full" | tail -n 25
        echo "--- final stats"
        grep '^stat::' "$full"
        echo "--- merge"
        tail -n 3 "$work/$t/merge.log"
    } > "fuzz/logs/$t.txt"
    if [ "$mrc" = 0 ] && [ "$(ls "$work/$t/min" | wc -l)" -gt 0 ]; then
        rm -rf "fuzz/corpus/$t"
        cp -r "$work/$t/min" "fuzz/corpus/$t"
    fi
    echo "$t: exit $rc, $(grep -m1 'stat::number_of_executed_units' "$full")"
done
