#!/usr/bin/env python3
"""Checks the .meta files of the Unity package (unity-package/ by default).

* every asset file and folder Unity imports has exactly one .meta (hidden names and names ending
  in '~' are not imported; the contents of Samples~ are copied into projects with their metas, so
  they need metas too);
* every .meta belongs to an asset, except the native-plugin metas whose binaries are built and
  git-ignored (listed in unity-package/.gitignore);
* every GUID is 32 lowercase hex digits and unique in the package;
* native plugins (.so .a .dll .dylib .bundle) use PluginImporter with an explicit platform block
  for Editor, Standalone Linux64, Standalone Win64, Android and iOS, and the platforms each
  folder is for are enabled (Linux/x86_64: Editor on Linux + Linux64 x86_64; Windows/x86_64:
  Editor on Windows + Win64; Android/arm64-v8a: Android ARM64 only; iOS: iOS only);
* no native binary is tracked by git;
* scenes reference only script GUIDs that exist in the package;
* asmdef names are unique, package.json has the required fields.

Exit status 0 when everything holds; prints each problem otherwise.
"""
import json
import os
import re
import subprocess
import sys

PLUGIN_EXT = (".so", ".a", ".dll", ".dylib", ".bundle")
GUID_RE = re.compile(r"^guid: ([0-9a-f]{32})\s*$", re.M)

EXPECTED = {
    "Runtime/Plugins/Linux/x86_64/": {"editor": "Linux", "on": {"Standalone: Linux64": "x86_64"}},
    "Runtime/Plugins/Windows/x86_64/": {"editor": "Windows", "on": {"Standalone: Win64": "x86_64"}},
    "Runtime/Plugins/Android/arm64-v8a/": {"editor": None, "on": {"Android: Android": "ARM64"}},
    "Runtime/Plugins/iOS/": {"editor": None, "on": {"iPhone: iOS": None}},
}
REQUIRED_BLOCKS = ["Editor: Editor", "Standalone: Linux64", "Standalone: Win64", "Android: Android", "iPhone: iOS"]


def imported(name):
    return not (name.startswith(".") or name.endswith("~"))


def platform_blocks(text):
    """{"Editor: Editor": (enabled, {setting: value})} from a PluginImporter meta."""
    blocks = {}
    for m in re.finditer(r"  - first:\n      ([^\n]*)\n    second:\n      enabled: (\d)\n      settings:(.*?)(?=\n  - first:|\n  userData:)", text, re.S):
        key = m.group(1).strip()
        settings = dict(re.findall(r"\n        ([^:\n]+): ?([^\n]*)", m.group(3)))
        blocks[key] = (m.group(2) == "1", settings)
    return blocks


def main(argv):
    root = os.path.abspath(argv[0] if argv else os.path.join(os.path.dirname(__file__), "..", "unity-package"))
    problems = []
    ignored_binaries = set()
    gi = os.path.join(root, ".gitignore")
    if os.path.exists(gi):
        for line in open(gi):
            line = line.strip()
            if line and not line.startswith("#"):
                ignored_binaries.add(line.lstrip("/"))

    assets, metas = set(), set()
    for dirpath, dirnames, filenames in os.walk(root):
        at_root = os.path.abspath(dirpath) == root
        rel_dir = os.path.relpath(dirpath, root).replace(os.sep, "/")
        dirnames[:] = [d for d in dirnames if imported(d) or (at_root and d == "Samples~")]
        for d in dirnames:
            rel = d if rel_dir == "." else rel_dir + "/" + d
            if rel != "Samples~":
                assets.add(rel)
        for f in filenames:
            rel = f if rel_dir == "." else rel_dir + "/" + f
            if f.endswith(".meta"):
                metas.add(rel[:-5])
            elif imported(f):
                assets.add(rel)

    for a in sorted(assets - metas):
        problems.append("missing .meta: " + a)
    for m in sorted(metas - assets):
        if m in ignored_binaries:
            continue
        problems.append("orphan .meta (no asset): " + m + ".meta")

    guids = {}
    for m in sorted(metas):
        text = open(os.path.join(root, m + ".meta"), encoding="utf-8").read()
        g = GUID_RE.findall(text)
        if len(g) != 1:
            problems.append("no valid guid in " + m + ".meta")
            continue
        if g[0] in guids:
            problems.append("duplicate guid %s: %s.meta and %s.meta" % (g[0], guids[g[0]], m))
        guids[g[0]] = m
        if not text.startswith("fileFormatVersion: 2\n"):
            problems.append("unexpected header in " + m + ".meta")
        is_dir = os.path.isdir(os.path.join(root, m))
        if is_dir and "folderAsset: yes" not in text:
            problems.append("folder meta without folderAsset: " + m + ".meta")
        if m.endswith(".cs") and "MonoImporter:" not in text:
            problems.append("script meta is not a MonoImporter: " + m + ".meta")
        if m.endswith(".asmdef") and "AssemblyDefinitionImporter:" not in text:
            problems.append("asmdef meta is not an AssemblyDefinitionImporter: " + m + ".meta")
        if m.endswith(PLUGIN_EXT):
            check_plugin(m, text, problems)

    plugin_count = sum(1 for m in metas if m.endswith(PLUGIN_EXT))
    if not any(m.startswith("Runtime/Plugins/Linux/x86_64/libenvlight.so") for m in metas):
        problems.append("no plugin meta for Runtime/Plugins/Linux/x86_64/libenvlight.so")

    # binaries must not be committed
    try:
        tracked = subprocess.run(["git", "ls-files", "--", "."], cwd=root, capture_output=True, text=True, check=True).stdout.split()
        for t in tracked:
            if t.endswith(PLUGIN_EXT):
                problems.append("native binary tracked by git: " + t)
    except (OSError, subprocess.CalledProcessError):
        pass

    # scenes: script and material GUIDs must resolve to package assets
    for a in sorted(assets):
        if a.endswith((".unity", ".prefab")):
            text = open(os.path.join(root, a), encoding="utf-8").read()
            for g in set(re.findall(r"m_Script: \{fileID: 11500000, guid: ([0-9a-f]{32}), type: 3\}", text)):
                if g not in guids or not guids[g].endswith(".cs"):
                    problems.append("%s references a script guid %s that is not in the package" % (a, g))
            for g in set(re.findall(r"\{fileID: 2100000, guid: ([0-9a-f]{32}), type: 2\}", text)):
                if g not in guids or not guids[g].endswith(".mat"):
                    problems.append("%s references a material guid %s that is not in the package" % (a, g))
        if a.endswith(".shader") and a in metas and "ShaderImporter:" not in open(os.path.join(root, a + ".meta"), encoding="utf-8").read():
            problems.append("shader meta is not a ShaderImporter: " + a + ".meta")

    # asmdefs and package.json
    names = {}
    for a in sorted(assets):
        if a.endswith(".asmdef"):
            try:
                n = json.load(open(os.path.join(root, a)))["name"]
            except (ValueError, KeyError) as e:
                problems.append("bad asmdef %s: %s" % (a, e))
                continue
            if n in names:
                problems.append("asmdef name %s used twice (%s, %s)" % (n, names[n], a))
            names[n] = a
    try:
        pkg = json.load(open(os.path.join(root, "package.json")))
        for k in ("name", "version", "displayName", "description", "unity", "license", "samples"):
            if k not in pkg:
                problems.append("package.json lacks " + k)
        for s in pkg.get("samples", []):
            if not os.path.isdir(os.path.join(root, s.get("path", ""))):
                problems.append("package.json sample path missing: " + s.get("path", ""))
    except (OSError, ValueError) as e:
        problems.append("package.json unreadable: %s" % e)

    for p in problems:
        print("meta check: " + p)
    print("meta check: %d assets, %d metas (%d native plugin slots), %d unique guids, %d asmdefs: %s"
          % (len(assets), len(metas), plugin_count, len(guids), len(names), "OK" if not problems else "%d problem(s)" % len(problems)))
    return 1 if problems else 0


def check_plugin(m, text, problems):
    if "PluginImporter:" not in text:
        problems.append("plugin meta is not a PluginImporter: " + m + ".meta")
        return
    blocks = platform_blocks(text)
    for b in REQUIRED_BLOCKS:
        if b not in blocks:
            problems.append("%s.meta: no platform settings for %s" % (m, b))
    folder = next((f for f in EXPECTED if m.startswith(f)), None)
    if folder is None:
        problems.append("%s: native plugin outside the documented Plugins/<platform>/ folders" % m)
        return
    exp = EXPECTED[folder]
    ed = blocks.get("Editor: Editor")
    if ed:
        if exp["editor"]:
            if not ed[0] or ed[1].get("OS") != exp["editor"]:
                problems.append("%s.meta: Editor must be enabled with OS %s" % (m, exp["editor"]))
        elif ed[0]:
            problems.append("%s.meta: must not load in the Editor" % m)
    for key in REQUIRED_BLOCKS[1:]:
        if key not in blocks:
            continue
        enabled, settings = blocks[key]
        if key in exp["on"]:
            if not enabled:
                problems.append("%s.meta: %s must be enabled" % (m, key))
            cpu = exp["on"][key]
            if cpu and settings.get("CPU") != cpu:
                problems.append("%s.meta: %s CPU must be %s (is %s)" % (m, key, cpu, settings.get("CPU")))
        elif enabled:
            problems.append("%s.meta: %s must be disabled" % (m, key))
    any_block = blocks.get(": Any")
    if any_block and any_block[0]:
        problems.append("%s.meta: 'Any Platform' must be off" % m)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
