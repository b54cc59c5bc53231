#!/usr/bin/env bash
# Builds libenvlight.so (unless --no-build) and the C harness (tests/c/harness*.c) against
# include/envlight.h, then runs it. The harness's last line is "N passed, N failed"; the script
# exits non-zero when anything failed.
#
#   tests/c/run.sh [--profile debug|release] [--valgrind] [--no-build] [--no-ort]
#
#   --valgrind  run under valgrind memcheck (--error-exitcode=1 --leak-check=full
#               --errors-for-leak-kinds=definite); the use-after-free probe is skipped there.
#   --no-ort    hide ONNX Runtime (ENVLIGHT_ORT_PATH=/nonexistent) to test the fallback path.
# ONNX Runtime, when fetched by scripts/fetch_onnxruntime.sh, lies next to the library in
# target/<profile>/ and the harness reports which path (CNN via ORT, or fallback) it took.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "${ROOT}"
PROFILE=debug
VALGRIND=0
BUILD=1
for arg in "$@"; do
    case "${arg}" in
        --valgrind) VALGRIND=1 ;;
        --no-build) BUILD=0 ;;
        --no-ort) export ENVLIGHT_ORT_PATH=/nonexistent/libonnxruntime.so ;;
        --profile=*) PROFILE="${arg#--profile=}" ;;
        --profile) PROFILE=__next__ ;;
        debug|release) [[ "${PROFILE}" == __next__ ]] && PROFILE="${arg}" || { echo "unexpected ${arg}" >&2; exit 2; } ;;
        *) echo "usage: $0 [--profile debug|release] [--valgrind] [--no-build] [--no-ort]" >&2; exit 2 ;;
    esac
done
case "${PROFILE}" in debug|release) ;; *) echo "bad --profile" >&2; exit 2 ;; esac

TARGET_DIR="${CARGO_TARGET_DIR:-${ROOT}/target}"
LIB_DIR="${TARGET_DIR}/${PROFILE}"
if [[ "${BUILD}" == 1 ]]; then
    if [[ "${PROFILE}" == release ]]; then cargo build -p envlight --lib --release; else cargo build -p envlight --lib; fi
fi
[[ -f "${LIB_DIR}/libenvlight.so" ]] || { echo "error: ${LIB_DIR}/libenvlight.so not found" >&2; exit 1; }

CC="${CC:-cc}"
EXE="${LIB_DIR}/envlight_c_harness"
"${CC}" -std=c11 -Wall -Wextra -Werror -pedantic -O1 -g -I"${ROOT}/include" "${ROOT}"/tests/c/harness*.c \
    -L"${LIB_DIR}" -Wl,-rpath,"${LIB_DIR}" -lenvlight -lpthread -lm -o "${EXE}"

# libenvlight.so itself serves as a real shared library that is not ONNX Runtime (by absolute path).
ARGS=(--fixture "${ROOT}/tests/fixtures/mean_color.onnx" --nonfinite-model "${ROOT}/tests/c/nonfinite.onnx"
      --non-ort-lib "${LIB_DIR}/libenvlight.so" --bound-models "${ROOT}/tests/c/models")
# A second file holding ONNX Runtime (a copy of the one the harness loads, at another path): once a
# runtime is loaded, a runtime_path naming another file must be refused.
ORT_FILE="${ENVLIGHT_ORT_PATH:-${LIB_DIR}/libonnxruntime.so}"
[[ -d "${ORT_FILE}" ]] && ORT_FILE="${ORT_FILE}/libonnxruntime.so"
if [[ -f "${ORT_FILE}" ]]; then
    mkdir -p "${LIB_DIR}/ort-copy"
    cp -L "${ORT_FILE}" "${LIB_DIR}/ort-copy/libonnxruntime.so"
    ARGS+=(--ort-copy "${LIB_DIR}/ort-copy/libonnxruntime.so")
fi
if [[ "${VALGRIND}" == 1 ]]; then
    ARGS+=(--no-uaf)
    exec valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
        --suppressions="${ROOT}/tests/c/valgrind.supp" -q "${EXE}" "${ARGS[@]}"
fi
exec "${EXE}" "${ARGS[@]}"
