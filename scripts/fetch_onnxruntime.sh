#!/usr/bin/env bash
# Fetches ONNX Runtime for envlight's `ort` load-dynamic backend, for one target.
#
#   scripts/fetch_onnxruntime.sh [--target TRIPLE] [--print-path]
#
# The shared library comes from the pinned PyPI `onnxruntime` wheel of that platform (the only
# package index reachable from CI); the wheel's sha256 is checked before anything is unpacked, and
# a mismatch aborts the script. Targets and results:
#   x86_64-unknown-linux-gnu (default, the host)   manylinux_2_28_x86_64 wheel
#       third_party/onnxruntime/lib/libonnxruntime.so.1.31.1 (+ libonnxruntime.so, a copy) and copies
#       in $CARGO_TARGET_DIR/{debug,release}/, so that the "next to the envlight library /
#       executable" lookup (src/runtime/) finds it for tests, benches and the CLI
#   aarch64-unknown-linux-gnu                       manylinux_2_28_aarch64 wheel
#       third_party/onnxruntime/aarch64-unknown-linux-gnu/libonnxruntime.so and a copy in
#       $CARGO_TARGET_DIR/aarch64-unknown-linux-gnu/release/
#   x86_64-pc-windows-gnu                           win_amd64 wheel
#       third_party/onnxruntime/x86_64-pc-windows-gnu/onnxruntime.dll and a copy in
#       $CARGO_TARGET_DIR/x86_64-pc-windows-gnu/release/
# Every target directory also gets the wheel's LICENSE and ThirdPartyNotices.txt.
# --print-path prints the library's path (nothing else) once it is in place.
# Idempotent: a present library with the right hash is not downloaded again.
# Tests can also be pointed at it with ENVLIGHT_ORT_PATH=<the library's absolute path>.
set -euo pipefail

ORT_VERSION="1.31.1"
TARGET="x86_64-unknown-linux-gnu"
PRINT=0
while [[ $# -gt 0 ]]; do
    case "$1" in
        --target) TARGET="$2"; shift 2 ;;
        --target=*) TARGET="${1#--target=}"; shift ;;
        --print-path) PRINT=1; shift ;;
        *) echo "usage: $0 [--target TRIPLE] [--print-path]" >&2; exit 2 ;;
    esac
done

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TARGET_DIR="${CARGO_TARGET_DIR:-${ROOT}/target}"
# Per target: the wheel's platform tag and sha256 (as pip downloads it from PyPI, which checks it
# against the index's digest), the library inside the wheel, where it goes, and where cargo's
# output for that target is.
case "$TARGET" in
    x86_64-unknown-linux-gnu)
        PLATFORM=manylinux_2_28_x86_64
        WHEEL_SHA256="5752bd508126ae7c49894d3b9d2e83f0c3d487319246d04c444b393308d7ad7f"
        MEMBER="onnxruntime/capi/libonnxruntime.so.${ORT_VERSION}"
        DEST="${ROOT}/third_party/onnxruntime/lib"
        LIB="libonnxruntime.so.${ORT_VERSION}"   # plus the copy libonnxruntime.so
        COPIES=("${TARGET_DIR}/debug" "${TARGET_DIR}/release") ;;
    aarch64-unknown-linux-gnu)
        PLATFORM=manylinux_2_28_aarch64
        WHEEL_SHA256="da05378364c44d4407e463982d2bf8d5e4cfea873283757e48beeb41df97b7f3"
        MEMBER="onnxruntime/capi/libonnxruntime.so.${ORT_VERSION}"
        DEST="${ROOT}/third_party/onnxruntime/${TARGET}"
        LIB="libonnxruntime.so"
        COPIES=("${TARGET_DIR}/${TARGET}/release") ;;
    x86_64-pc-windows-gnu)
        PLATFORM=win_amd64
        WHEEL_SHA256="c3d91b5de31e2fc82d71bd65b2b22bddee8b49057a3a36338e9a868e0ea90c05"
        MEMBER="onnxruntime/capi/onnxruntime.dll"
        DEST="${ROOT}/third_party/onnxruntime/${TARGET}"
        LIB="onnxruntime.dll"
        COPIES=("${TARGET_DIR}/${TARGET}/release") ;;
    *) echo "error: no pinned ONNX Runtime wheel for target ${TARGET}" >&2; exit 2 ;;
esac
WHEEL="onnxruntime-${ORT_VERSION}-cp311-cp311-${PLATFORM}.whl"
STAMP="${DEST}/.wheel_sha256"
# The name the library is loaded by (src/runtime/: LIBRARY_NAME).
LOAD_NAME="${LIB/.so.${ORT_VERSION}/.so}"

sha256_of() { sha256sum "$1" | cut -d' ' -f1; }
say() { [[ "$PRINT" == 1 ]] || echo "$@"; }

install_copies() {
    if [[ "$LIB" != "$LOAD_NAME" ]]; then
        cp -f "${DEST}/${LIB}" "${DEST}/${LOAD_NAME}.tmp"
        mv -f "${DEST}/${LOAD_NAME}.tmp" "${DEST}/${LOAD_NAME}"
    fi
    local dir
    for dir in "${COPIES[@]}"; do
        mkdir -p "$dir"
        if ! cmp -s "${DEST}/${LOAD_NAME}" "${dir}/${LOAD_NAME}" 2>/dev/null; then
            cp -f "${DEST}/${LOAD_NAME}" "${dir}/${LOAD_NAME}.tmp"
            mv -f "${dir}/${LOAD_NAME}.tmp" "${dir}/${LOAD_NAME}"
        fi
    done
    [[ "$PRINT" == 1 ]] && echo "${DEST}/${LOAD_NAME}"
    return 0
}

if [[ -f "${DEST}/${LIB}" && -f "${STAMP}" && "$(cat "${STAMP}")" == "${WHEEL_SHA256}" \
      && "$(sha256_of "${DEST}/${LIB}")" == "$(cat "${STAMP}.lib" 2>/dev/null)" ]]; then
    install_copies
    say "onnxruntime ${ORT_VERSION} (${TARGET}) already present: ${DEST}/${LOAD_NAME}"
    exit 0
fi

TMP="$(mktemp -d)"
trap 'rm -rf "${TMP}"' EXIT

python3 -m pip download --quiet --no-deps --only-binary=:all: \
    --python-version 3.11 --implementation cp --abi cp311 \
    --platform "${PLATFORM}" \
    "onnxruntime==${ORT_VERSION}" -d "${TMP}" >&2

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

mkdir -p "${DEST}"
python3 - "${TMP}/${WHEEL}" "${DEST}" "${MEMBER}" "${LIB}" <<'EOF'
import os, shutil, sys, zipfile
wheel, dest, member, lib = sys.argv[1:5]
with zipfile.ZipFile(wheel) as z:
    for m, name in ((member, lib), ("onnxruntime/LICENSE", "LICENSE"),
                    ("onnxruntime/ThirdPartyNotices.txt", "ThirdPartyNotices.txt")):
        out = os.path.join(dest, name)
        with z.open(m) as src, open(out + ".tmp", "wb") as dst:
            shutil.copyfileobj(src, dst)
        os.replace(out + ".tmp", out)
EOF
sha256_of "${DEST}/${LIB}" > "${STAMP}.lib"
echo "${WHEEL_SHA256}" > "${STAMP}"
install_copies
say "onnxruntime ${ORT_VERSION} (${TARGET}) installed: ${DEST}/${LOAD_NAME} (+ copies in ${COPIES[*]})"
