#!/usr/bin/env bash
# Decoys: a fake libonnxruntime.so (decoy_ort.c, which leaves a marker when anything loads it) is
# planted in every place envlight must NOT search for ONNX Runtime, and a C host (client.c) linked
# against a copy of libenvlight.so that has no runtime beside it creates a CNN estimator:
#   the working directory, the executable's directory, its parent, a deps/ folder beside the
#   executable's directory and beside envlight's directory, and a directory of LD_LIBRARY_PATH
#   (where a bare-name dlopen would look).
# Expected: ENVLIGHT_ERR_RUNTIME_NOT_FOUND and no marker, also for a bare-name runtime_path
# (ENVLIGHT_ERR_INVALID_ARGUMENT) and a relative ENVLIGHT_ORT_PATH. Two controls show that a decoy
# is detected when it is loaded: with runtime_search_system = 1 the loader's search finds the
# LD_LIBRARY_PATH decoy, and a decoy beside envlight's own library (a documented place) is found;
# both are then ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE.
#   tests/c/decoys/run.sh [--profile debug|release]   (libenvlight.so must be built)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
PROFILE=release
[[ "${1:-}" == --profile ]] && PROFILE="$2"
LIB="${CARGO_TARGET_DIR:-${ROOT}/target}/${PROFILE}/libenvlight.so"
[[ -f "${LIB}" ]] || { echo "error: ${LIB} not found (cargo build -p envlight --lib --${PROFILE})" >&2; exit 1; }
CC="${CC:-cc}"
T="$(mktemp -d /tmp/envlight-decoys.XXXXXX)"
trap 'rm -rf "${T}"' EXIT
mkdir -p "${T}/lib" "${T}/app/bin" "${T}/app/deps" "${T}/deps" "${T}/cwd" "${T}/ldpath"
cp "${LIB}" "${T}/lib/"
"${CC}" -std=c11 -Wall -Wextra -Werror -I"${ROOT}/include" "${ROOT}/tests/c/decoys/client.c" \
    -L"${T}/lib" -Wl,-rpath,"${T}/lib" -lenvlight -o "${T}/app/bin/client"
plant() { "${CC}" -shared -fPIC -DDECOY_TAG="\"$1\"" "${ROOT}/tests/c/decoys/decoy_ort.c" -o "${T}/$1/libonnxruntime.so"; }
for place in cwd app/bin app app/deps deps ldpath; do plant "${place}"; done
MODEL="${ROOT}/tests/fixtures/mean_color.onnx"
passed=0 failed=0
# run_case NAME EXPECTED_STATUS EXPECTED_DECOYS(- = none) SEARCH_SYSTEM [RUNTIME_PATH]; ORT_ENV = ENVLIGHT_ORT_PATH
run_case() { local name="$1" want="$2" mk="$3" ss="$4"; shift 4
    rm -f "${T}/marker"
    local got marker
    got="$(cd "${T}/cwd" && env -u ENVLIGHT_ORT_PATH ${ORT_ENV:+ENVLIGHT_ORT_PATH="${ORT_ENV}"} \
        LD_LIBRARY_PATH="${T}/ldpath" ENVLIGHT_DECOY_MARKER="${T}/marker" "${T}/app/bin/client" "${ss}" "${MODEL}" "$@" 2>/dev/null)" || got="crashed"
    marker="$( if [[ -f "${T}/marker" ]]; then tr '\n' ' ' < "${T}/marker" | sed 's/ $//'; else echo -; fi )"
    if [[ "${got}" == "${want}" && "${marker}" == "${mk}" ]]; then
        passed=$((passed + 1)); echo "ok   ${name}: ${got}, decoys loaded: ${marker}"
    else
        failed=$((failed + 1)); echo "FAIL ${name}: ${got} (expected ${want}), decoys loaded: ${marker} (expected ${mk})"
    fi
}
ORT_ENV=
run_case "default search, decoys everywhere else" ENVLIGHT_ERR_RUNTIME_NOT_FOUND - 0
run_case "bare-name runtime_path" ENVLIGHT_ERR_INVALID_ARGUMENT - 0 libonnxruntime.so
run_case "relative runtime_path" ENVLIGHT_ERR_INVALID_ARGUMENT - 0 ./libonnxruntime.so
ORT_ENV=libonnxruntime.so run_case "relative ENVLIGHT_ORT_PATH" ENVLIGHT_ERR_RUNTIME_NOT_FOUND - 0
ORT_ENV=
run_case "control: runtime_search_system = 1 finds the LD_LIBRARY_PATH decoy" ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE ldpath 1
mkdir -p "${T}/lib"; plant lib
run_case "control: a decoy beside envlight's library is found" ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE lib 0
echo "${passed} passed, ${failed} failed"
[[ "${failed}" == 0 ]]
