#!/usr/bin/env bash
# Fetches ONNX Runtime for envlight's `ort` load-dynamic backend.
#
# The shared library comes from the pinned PyPI `onnxruntime` wheel (the only package index reachable
# from CI); its sha256 is checked before anything is unpacked, and a mismatch aborts the script.
# Result:
#   third_party/onnxruntime/lib/libonnxruntime.so.1.31.1 (+ libonnxruntime.so, a copy)
#   $CARGO_TARGET_DIR/{debug,release}/libonnxruntime.so (copies, so that the "next to the envlight
#   library / executable" lookup in src/runtime.rs finds it for tests, benches and the CLI)
# Idempotent: a present library with the right hash is not downloaded again.
# Tests can also be pointed at it with ENVLIGHT_ORT_PATH=third_party/onnxruntime/lib/libonnxruntime.so.
set -euo pipefail

ORT_VERSION="1.31.1"
WHEEL="onnxruntime-${ORT_VERSION}-cp311-cp311-manylinux_2_28_x86_64.whl"
WHEEL_SHA256="5752bd508126ae7c49894d3b9d2e83f0c3d487319246d04c444b393308d7ad7f"
LIB_NAME="libonnxruntime.so.${ORT_VERSION}"

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEST="${ROOT}/third_party/onnxruntime"
LIB_DIR="${DEST}/lib"
TARGET_DIR="${CARGO_TARGET_DIR:-${ROOT}/target}"
STAMP="${LIB_DIR}/.wheel_sha256"

sha256_of() { sha256sum "$1" | cut -d' ' -f1; }

install_copies() {
    cp -f "${LIB_DIR}/${LIB_NAME}" "${LIB_DIR}/libonnxruntime.so.tmp"
    mv -f "${LIB_DIR}/libonnxruntime.so.tmp" "${LIB_DIR}/libonnxruntime.so"
    local profile
    for profile in debug release; do
        mkdir -p "${TARGET_DIR}/${profile}"
        if ! cmp -s "${LIB_DIR}/libonnxruntime.so" "${TARGET_DIR}/${profile}/libonnxruntime.so" 2>/dev/null; then
            cp -f "${LIB_DIR}/libonnxruntime.so" "${TARGET_DIR}/${profile}/libonnxruntime.so.tmp"
            mv -f "${TARGET_DIR}/${profile}/libonnxruntime.so.tmp" "${TARGET_DIR}/${profile}/libonnxruntime.so"
        fi
    done
}

if [[ -f "${LIB_DIR}/${LIB_NAME}" && -f "${STAMP}" && "$(cat "${STAMP}")" == "${WHEEL_SHA256}" \
      && "$(sha256_of "${LIB_DIR}/${LIB_NAME}")" == "$(cat "${STAMP}.lib" 2>/dev/null)" ]]; then
    install_copies
    echo "onnxruntime ${ORT_VERSION} already present: ${LIB_DIR}/libonnxruntime.so"
    exit 0
fi

TMP="$(mktemp -d)"
trap 'rm -rf "${TMP}"' EXIT

PIP=(python3 -m pip)
"${PIP[@]}" download --quiet --no-deps --only-binary=:all: \
    --python-version 3.11 --implementation cp --abi cp311 \
    --platform manylinux_2_28_x86_64 \
    "onnxruntime==${ORT_VERSION}" -d "${TMP}"

if [[ ! -f "${TMP}/${WHEEL}" ]]; then
    echo "error: pip did not produce ${WHEEL}; got:" >&2
    ls -l "${TMP}" >&2
    exit 1
fi

GOT="$(sha256_of "${TMP}/${WHEEL}")"
if [[ "${GOT}" != "${WHEEL_SHA256}" ]]; then
    echo "error: sha256 mismatch for ${WHEEL}" >&2
    echo "  expected ${WHEEL_SHA256}" >&2
    echo "  got      ${GOT}" >&2
    exit 1
fi

mkdir -p "${LIB_DIR}"
python3 - "${TMP}/${WHEEL}" "onnxruntime/capi/${LIB_NAME}" "${LIB_DIR}/${LIB_NAME}" <<'EOF'
import shutil, sys, zipfile
wheel, member, out = sys.argv[1:4]
with zipfile.ZipFile(wheel) as z, z.open(member) as src, open(out + ".tmp", "wb") as dst:
    shutil.copyfileobj(src, dst)
import os
os.replace(out + ".tmp", out)
EOF
sha256_of "${LIB_DIR}/${LIB_NAME}" > "${STAMP}.lib"
echo "${WHEEL_SHA256}" > "${STAMP}"
install_copies
echo "onnxruntime ${ORT_VERSION} installed: ${LIB_DIR}/libonnxruntime.so (+ copies in ${TARGET_DIR}/{debug,release})"
