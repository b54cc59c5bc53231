#!/usr/bin/env bash
# Tests of the Unity package that run without a Unity editor (CI calls this after
# `cargo build --release`):
#   1. ABI layout: compile abi_layout.c against include/envlight.h (sizes/offsets for the C# test)
#   2. compile check: every UnityEngine-dependent source of unity-package/ against the API
#      stand-ins in tests/unity/stubs/ (catches syntax/type errors and hidden inherited members,
#      CS0108), with and without the optional AR Foundation / MRUK defines, plus iOS/Android/Editor
#      defines; self-checks prove the stand-in catches a hidden Component.tag (CS0108) and an
#      error-obsolete member (CS0619); every declared stand-in member must have its row in
#      stubs/CHECKED.md (check_stub_table.py); the package must not reference the test hooks
#   3. NUnit (mono, NUnit 2.6), against the real libenvlight.so (LD_LIBRARY_PATH):
#      a. the UnityEngine-free sources (EnvLight.Core) + the shared tests in unity-package/Tests/Runtime
#      b. tests/unity/stubtests: the Unity-side classes (manager lifecycle, lighting, image pipeline,
#         frame sources) run against the stand-ins' engine emulation (a model of Unity, not Unity)
#   4. the plugin checksum manifest (Runtime/Plugins/SHA256SUMS) for the binaries that are present
#   5. .meta check (scripts/check_unity_metas.py)
# Prints "N passed, N failed" (NUnit test cases) as its last line; exits non-zero on any failure.
#
# Needs Debian packages: mono-mcs libnunit-cil-dev nunit-console (and gcc, python3).
# Environment: ENVLIGHT_LIB_DIR (default <repo>/target/release) holds libenvlight.so.
set -uo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
PKG="$ROOT/unity-package"
OUT="${ENVLIGHT_UNITY_TEST_OUT:-$ROOT/target/unity-tests}"
LIBDIR="${ENVLIGHT_LIB_DIR:-$ROOT/target/release}"
NUNIT_DLL="${NUNIT_FRAMEWORK_DLL:-}"
fail=0

say() { printf '== %s\n' "$*"; }
die() { printf 'ERROR: %s\n' "$*" >&2; echo "0 passed, 1 failed"; exit 1; }

for tool in mcs mono nunit-console python3; do
  command -v "$tool" >/dev/null 2>&1 || die "$tool not found (apt-get install -y mono-mcs libnunit-cil-dev nunit-console python3)"
done
if [ -z "$NUNIT_DLL" ]; then
  for c in /usr/lib/cli/nunit.framework-2.6.3/nunit.framework.dll /usr/lib/mono/gac/nunit.framework/*/nunit.framework.dll; do
    [ -f "$c" ] && NUNIT_DLL="$c" && break
  done
fi
[ -f "$NUNIT_DLL" ] || die "nunit.framework.dll not found (libnunit-cil-dev)"
[ -f "$LIBDIR/libenvlight.so" ] || die "$LIBDIR/libenvlight.so missing: run 'cargo build --release --lib' first"

rm -rf "$OUT"; mkdir -p "$OUT/stubs" "$OUT/check" "$OUT/nunit"

# mcs over a file list, quiet unless it fails. -warnaserror keeps the package free of warnings
# (CS0649 "never assigned" is Unity's normal for [SerializeField] fields, so it is allowed).
MCS_FLAGS=(-nologo -langversion:7.2 -warn:4 -warnaserror -nowarn:649 -debug-)
compile() { # compile <label> <out.dll> <args...>
  local label="$1" out="$2"; shift 2
  if mcs "${MCS_FLAGS[@]}" -target:library -out:"$out" "$@" > "$OUT/mcs.log" 2>&1; then
    say "compiled $label"
  else
    cat "$OUT/mcs.log"; printf 'FAILED: %s\n' "$label"; fail=1
  fi
}
files() { find "$@" -name '*.cs' -print | LC_ALL=C sort; }

# ---------------------------------------------------------------- 1. ABI layout from the C header
LAYOUT="$OUT/abi_layout.txt"
if [ -f "$ROOT/include/envlight.h" ] && command -v cc >/dev/null 2>&1; then
  if cc -std=c11 -Wall -Werror -I"$ROOT/include" "$HERE/abi_layout.c" -o "$OUT/abi_layout" && "$OUT/abi_layout" > "$LAYOUT"; then
    say "C struct layout from include/envlight.h: $(wc -l < "$LAYOUT") entries"
    export ENVLIGHT_ABI_LAYOUT="$LAYOUT"
    export ENVLIGHT_HEADER="$ROOT/include/envlight.h"
  else
    echo "FAILED: abi_layout.c does not compile against include/envlight.h"; fail=1
  fi
else
  echo "FAILED: include/envlight.h or a C compiler is missing"; fail=1
fi

# ---------------------------------------------------------------- 2. compile check against the stubs
S="$OUT/stubs"
compile "stub UnityEngine"      "$S/UnityEngine.dll"            $(files "$HERE/stubs/UnityEngine")
compile "stub UnityEditor"      "$S/UnityEditor.dll"            -r:"$S/UnityEngine.dll" $(files "$HERE/stubs/UnityEditor")
# The optional packages' stand-ins carry the assembly names the packages ship (checked against the asmdefs below).
compile "stub AR Subsystems"    "$S/Unity.XR.ARSubsystems.dll"  -r:"$S/UnityEngine.dll" $(files "$HERE/stubs/ARSubsystems")
compile "stub AR Foundation"    "$S/Unity.XR.ARFoundation.dll"  -r:"$S/UnityEngine.dll" -r:"$S/Unity.XR.ARSubsystems.dll" $(files "$HERE/stubs/ARFoundation")
compile "stub MRUK"             "$S/meta.xr.mrutilitykit.dll"   -r:"$S/UnityEngine.dll" $(files "$HERE/stubs/MRUK")
# Every type and member the stand-ins declare must have its row in stubs/CHECKED.md (what it was checked
# against in Unity's / AR Foundation's / MRUK's published C#): list them from the built DLLs and compare.
if mcs -nologo -out:"$OUT/check/StubApi.exe" "$HERE/stubs/tools/StubApi.cs" > "$OUT/stubapi.log" 2>&1 \
   && ( cd "$S" && mono "$OUT/check/StubApi.exe" UnityEngine.dll UnityEditor.dll Unity.XR.ARSubsystems.dll Unity.XR.ARFoundation.dll meta.xr.mrutilitykit.dll ) > "$OUT/stub_api.txt" 2>> "$OUT/stubapi.log"; then
  if python3 "$HERE/check_stub_table.py" "$OUT/stub_api.txt" "$HERE/stubs/CHECKED.md"; then :; else echo "FAILED: stubs/CHECKED.md does not match the stand-ins"; fail=1; fi
else
  cat "$OUT/stubapi.log"; echo "FAILED: could not list the stand-ins' API"; fail=1
fi
ARF_REFS=(-r:"$S/Unity.XR.ARFoundation.dll" -r:"$S/Unity.XR.ARSubsystems.dll")

# Each optional-package asmdef must reference exactly the assemblies its code is compile-checked against
# (a wrong name, e.g. "Meta.XR.MRUtilityKit" for MRUK's "meta.xr.mrutilitykit", silently drops the assembly in Unity).
if python3 "$HERE/check_asmdef_refs.py" "$PKG" \
    "Runtime/ARFoundation/EnvLight.ARFoundation.asmdef=Unity.XR.ARFoundation,Unity.XR.ARSubsystems" \
    "Runtime/MetaQuest/EnvLight.MetaQuest.asmdef=meta.xr.mrutilitykit" > "$OUT/asmdef.log" 2>&1; then
  say "$(tail -n 1 "$OUT/asmdef.log")"
else
  cat "$OUT/asmdef.log"; echo "FAILED: asmdef references"; fail=1
fi

C="$OUT/check"
RT_FILES=$(files "$PKG/Runtime" | grep -v -e '/Runtime/Core/' -e '/Runtime/ARFoundation/' -e '/Runtime/MetaQuest/')
compile "EnvLight.Core"                    "$C/EnvLight.Core.dll" -unsafe $(files "$PKG/Runtime/Core")
compile "EnvLight.Core (UNITY_IOS)"        "$C/EnvLight.Core.ios.dll" -unsafe -define:UNITY_IOS $(files "$PKG/Runtime/Core")
compile "EnvLight (runtime)"               "$C/EnvLight.dll" -r:"$S/UnityEngine.dll" -r:"$C/EnvLight.Core.dll" $RT_FILES
compile "EnvLight (runtime, UNITY_EDITOR)" "$C/EnvLight.editor.dll" -define:UNITY_EDITOR -r:"$S/UnityEngine.dll" -r:"$C/EnvLight.Core.dll" $RT_FILES
compile "EnvLight (runtime, UNITY_ANDROID)" "$C/EnvLight.android.dll" -define:UNITY_ANDROID -r:"$S/UnityEngine.dll" -r:"$C/EnvLight.Core.dll" $RT_FILES
compile "EnvLight.ARFoundation (no package: empty)" "$C/EnvLight.ARFoundation.none.dll" -r:"$S/UnityEngine.dll" -r:"$C/EnvLight.dll" -r:"$C/EnvLight.Core.dll" $(files "$PKG/Runtime/ARFoundation")
compile "EnvLight.ARFoundation (ENVLIGHT_ARFOUNDATION)" "$C/EnvLight.ARFoundation.dll" -define:ENVLIGHT_ARFOUNDATION -r:"$S/UnityEngine.dll" "${ARF_REFS[@]}" -r:"$C/EnvLight.dll" -r:"$C/EnvLight.Core.dll" $(files "$PKG/Runtime/ARFoundation")
compile "EnvLight.MetaQuest (no package: empty)" "$C/EnvLight.MetaQuest.none.dll" -r:"$S/UnityEngine.dll" -r:"$C/EnvLight.dll" -r:"$C/EnvLight.Core.dll" $(files "$PKG/Runtime/MetaQuest")
compile "EnvLight.MetaQuest (ENVLIGHT_MRUK, UNITY_ANDROID)" "$C/EnvLight.MetaQuest.dll" -define:ENVLIGHT_MRUK -define:UNITY_ANDROID -r:"$S/UnityEngine.dll" -r:"$S/meta.xr.mrutilitykit.dll" -r:"$C/EnvLight.dll" -r:"$C/EnvLight.Core.dll" $(files "$PKG/Runtime/MetaQuest")
compile "EnvLight.MetaQuest (ENVLIGHT_MRUK, editor)" "$C/EnvLight.MetaQuest.ed.dll" -define:ENVLIGHT_MRUK -define:UNITY_EDITOR -r:"$S/UnityEngine.dll" -r:"$S/meta.xr.mrutilitykit.dll" -r:"$C/EnvLight.dll" -r:"$C/EnvLight.Core.dll" $(files "$PKG/Runtime/MetaQuest")
compile "EnvLight.Editor"                  "$C/EnvLight.Editor.dll" -define:UNITY_EDITOR -r:"$S/UnityEngine.dll" -r:"$S/UnityEditor.dll" -r:"$C/EnvLight.dll" -r:"$C/EnvLight.Core.dll" $(files "$PKG/Editor")
compile "EnvLight.Tests (Unity Test Framework, runtime)" "$C/EnvLight.Tests.dll" -unsafe -define:UNITY_INCLUDE_TESTS -r:"$S/UnityEngine.dll" -r:"$NUNIT_DLL" -r:"$C/EnvLight.dll" -r:"$C/EnvLight.Core.dll" $(files "$PKG/Tests/Runtime")
compile "EnvLight.Editor.Tests"            "$C/EnvLight.Editor.Tests.dll" -define:UNITY_EDITOR -define:UNITY_INCLUDE_TESTS -r:"$S/UnityEngine.dll" -r:"$S/UnityEditor.dll" -r:"$NUNIT_DLL" -r:"$C/EnvLight.dll" -r:"$C/EnvLight.Core.dll" $(files "$PKG/Tests/Editor")
compile "Samples~/Demo"                    "$C/EnvLight.Samples.dll" -r:"$S/UnityEngine.dll" -r:"$C/EnvLight.dll" -r:"$C/EnvLight.Core.dll" $(files "$PKG/Samples~")
compile "Samples~/Demo (ENABLE_LEGACY_INPUT_MANAGER)" "$C/EnvLight.Samples.input.dll" -define:ENABLE_LEGACY_INPUT_MANAGER -r:"$S/UnityEngine.dll" -r:"$C/EnvLight.dll" -r:"$C/EnvLight.Core.dll" $(files "$PKG/Samples~")

# The stand-in must catch what Unity's compiler reports. expect_error <file> <code> <what>: compiling the
# known offender <file> against the stand-in must fail with diagnostic <code>.
expect_error() {
  local name; name="$(basename "$1" .cs)"
  if mcs "${MCS_FLAGS[@]}" -target:library -out:"$OUT/check/$name.dll" -r:"$S/UnityEngine.dll" "$1" > "$OUT/$name.log" 2>&1; then
    echo "FAILED: the UnityEngine stand-in let $3 compile (it must report $2)"; fail=1
  elif grep -q "$2" "$OUT/$name.log"; then
    say "stand-in self-check: $3 is refused ($2)"
  else
    cat "$OUT/$name.log"; echo "FAILED: stand-in self-check $name did not fail with $2"; fail=1
  fi
}
# A package member hiding Component.tag is CS0108, an error under -warnaserror.
expect_error "$HERE/selfcheck/HidesComponentTag.cs" CS0108 "a hidden Component.tag"
# Members error-obsolete in a supported Unity are [Obsolete(..., true)] in the stand-in: using one fails as in Unity.
expect_error "$HERE/selfcheck/UsesGetInstanceID.cs" CS0619 "Object.GetInstanceID (error-obsolete from Unity 6000.5)"
if grep -rlE "StubControl|StubSampler|StubFragment|\.Stub[A-Z]" "$PKG" --include='*.cs' > "$OUT/hooks.txt"; then
  cat "$OUT/hooks.txt"; echo "FAILED: package sources use the stand-ins' test hooks"; fail=1
fi

# ---------------------------------------------------------------- 3. NUnit under mono, real native library
N="$OUT/nunit"
MONO_TESTS=$(files "$PKG/Tests/Runtime" | grep -v '/UnityOnly/')
compile "EnvLight.Core (mono)" "$N/EnvLight.Core.dll" -unsafe $(files "$PKG/Runtime/Core")
compile "EnvLight.Tests (mono)" "$N/EnvLight.Tests.dll" -r:"$NUNIT_DLL" -r:"$N/EnvLight.Core.dll" $MONO_TESTS
# 3b: the Unity-side assemblies exactly as compile-checked above (same stand-ins), plus their tests.
for d in UnityEngine.dll Unity.XR.ARSubsystems.dll Unity.XR.ARFoundation.dll meta.xr.mrutilitykit.dll; do cp "$S/$d" "$N/"; done
compile "EnvLight (stand-in engine)" "$N/EnvLight.dll" -r:"$N/UnityEngine.dll" -r:"$N/EnvLight.Core.dll" $RT_FILES
compile "EnvLight.ARFoundation (stand-in engine)" "$N/EnvLight.ARFoundation.dll" -define:ENVLIGHT_ARFOUNDATION -r:"$N/UnityEngine.dll" -r:"$N/Unity.XR.ARFoundation.dll" -r:"$N/Unity.XR.ARSubsystems.dll" -r:"$N/EnvLight.dll" -r:"$N/EnvLight.Core.dll" $(files "$PKG/Runtime/ARFoundation")
# Built as for the Quest player (UNITY_ANDROID): the permission calls run against the stand-in's counted Permission API.
compile "EnvLight.MetaQuest (stand-in engine, UNITY_ANDROID)" "$N/EnvLight.MetaQuest.dll" -define:ENVLIGHT_MRUK -define:UNITY_ANDROID -r:"$N/UnityEngine.dll" -r:"$N/meta.xr.mrutilitykit.dll" -r:"$N/EnvLight.dll" -r:"$N/EnvLight.Core.dll" $(files "$PKG/Runtime/MetaQuest")
compile "Samples~/Demo (stand-in engine)" "$N/EnvLight.Samples.dll" -r:"$N/UnityEngine.dll" -r:"$N/EnvLight.dll" -r:"$N/EnvLight.Core.dll" $(files "$PKG/Samples~")
compile "EnvLight.StubTests (mono)" "$N/EnvLight.StubTests.dll" -r:"$NUNIT_DLL" -r:"$N/UnityEngine.dll" -r:"$N/Unity.XR.ARFoundation.dll" -r:"$N/Unity.XR.ARSubsystems.dll" -r:"$N/meta.xr.mrutilitykit.dll" \
  -r:"$N/EnvLight.Core.dll" -r:"$N/EnvLight.dll" -r:"$N/EnvLight.ARFoundation.dll" -r:"$N/EnvLight.MetaQuest.dll" -r:"$N/EnvLight.Samples.dll" $(files "$HERE/stubtests")
cp "$NUNIT_DLL" "$N/" 2>/dev/null || true

passed=0; failed=0
[ -f "$ROOT/tests/fixtures/mean_color.onnx" ] && export ENVLIGHT_TEST_MODEL="$ROOT/tests/fixtures/mean_color.onnx"
export ENVLIGHT_PACKAGE_DIR="$PKG"
if [ -f "$N/EnvLight.Tests.dll" ] && [ -f "$N/EnvLight.StubTests.dll" ]; then
  say "NUnit: EnvLight.Tests.dll + EnvLight.StubTests.dll with LD_LIBRARY_PATH=$LIBDIR"
  ( cd "$N" && LD_LIBRARY_PATH="$LIBDIR${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
      nunit-console -nologo -labels -xml="$N/TestResult.xml" "$N/EnvLight.Tests.dll" "$N/EnvLight.StubTests.dll" ) > "$N/console.log" 2>&1
  nunit_rc=$?
  grep -v '^\*\*\*\*\*' "$N/console.log" | tail -n 60
  if [ -f "$N/TestResult.xml" ]; then
    read -r passed failed ignored < <(python3 - "$N/TestResult.xml" <<'PY'
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
p = f = i = 0
for tc in root.iter("test-case"):
    if tc.get("executed") == "True":
        if tc.get("success") == "True": p += 1
        else: f += 1
    else:
        i += 1
print(p, f, i)
PY
)
    [ "${ignored:-0}" != 0 ] && say "$ignored test(s) not run (ignored)"
  else
    echo "FAILED: no NUnit result XML (nunit-console exit $nunit_rc)"; failed=$((failed+1))
  fi
  [ "$nunit_rc" -ne 0 ] && [ "$failed" -eq 0 ] && { echo "FAILED: nunit-console exit $nunit_rc"; fail=1; }
  [ "$passed" -eq 0 ] && { echo "FAILED: no test passed"; fail=1; }
else
  echo "FAILED: a mono test assembly did not compile"; fail=1
fi

# ---------------------------------------------------------------- 4. plugin checksums
# scripts/build_unity_plugins.sh writes Runtime/Plugins/SHA256SUMS; every binary listed there that is
# present must match (binaries are not committed, so absent ones are skipped, and said so).
SUMS="$PKG/Runtime/Plugins/SHA256SUMS"
if [ -f "$SUMS" ]; then
  present=0; bad=0
  while read -r sum path; do
    [ -z "$sum" ] && continue
    case "$sum" in \#*) continue ;; esac
    f="$PKG/Runtime/Plugins/$path"
    [ -f "$f" ] || continue
    present=$((present+1))
    [ "$(sha256sum "$f" | cut -d' ' -f1)" = "$sum" ] || { echo "FAILED: $path does not match SHA256SUMS"; bad=1; }
  done < "$SUMS"
  if [ "$bad" = 0 ]; then say "plugin checksums: $present present binaries match SHA256SUMS ($(grep -cv '^#' "$SUMS") listed)"; else fail=1; fi
fi

# ---------------------------------------------------------------- 5. .meta files
if python3 "$ROOT/scripts/check_unity_metas.py" "$PKG"; then say "meta check passed"; else echo "FAILED: meta check"; fail=1; fi

[ "$failed" -ne 0 ] && fail=1
[ "$fail" -ne 0 ] && echo "UNITY PACKAGE TESTS FAILED (see above)"
echo "$passed passed, $failed failed"
exit "$fail"
