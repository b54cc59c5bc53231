#!/usr/bin/env python3
"""Writes the Unity .meta file of every asset and folder in unity-package/ that lacks one.

GUIDs are deterministic and stable: md5("com.envlight.lighting/" + path relative to the package
root), so regenerating never changes an existing GUID and two checkouts agree. Existing .meta files
are left alone unless --force is given (then everything except GUIDs is rewritten). Plugin metas
(PluginImporter with per-platform settings) are written for the native-library slots listed in
PLUGINS even when the binary is not present (binaries are built, not committed).

Usage: tests/unity/gen_metas.py [--force] [unity-package-dir]
"""
import hashlib
import os
import re
import sys

PACKAGE = "com.envlight.lighting"
COMMON_TAIL = "  userData: \n  assetBundleName: \n  assetBundleVariant: \n"

# Native plugin slots: path -> (editor OS or None, {platform key: cpu} enabled)
PLUGINS = {
    "Runtime/Plugins/Linux/x86_64/libenvlight.so": ("Linux", "x86_64", {("Standalone", "Linux64"): "x86_64"}),
    "Runtime/Plugins/Linux/x86_64/libonnxruntime.so": ("Linux", "x86_64", {("Standalone", "Linux64"): "x86_64"}),
    "Runtime/Plugins/Windows/x86_64/envlight.dll": ("Windows", "x86_64", {("Standalone", "Win64"): "x86_64"}),
    "Runtime/Plugins/Windows/x86_64/onnxruntime.dll": ("Windows", "x86_64", {("Standalone", "Win64"): "x86_64"}),
    "Runtime/Plugins/Android/arm64-v8a/libenvlight.so": (None, None, {("Android", "Android"): "ARM64"}),
    "Runtime/Plugins/Android/arm64-v8a/libonnxruntime.so": (None, None, {("Android", "Android"): "ARM64"}),
    "Runtime/Plugins/iOS/libenvlight.a": (None, None, {("iPhone", "iOS"): "AnyCPU"}),
}

ALL_PLATFORMS = [("Android", "Android"), ("Standalone", "Linux64"), ("Standalone", "OSXUniversal"),
                 ("Standalone", "Win"), ("Standalone", "Win64"), ("iPhone", "iOS")]
EXCLUDE_KEYS = {("Android", "Android"): "Android", ("Standalone", "Linux64"): "Linux64",
                ("Standalone", "OSXUniversal"): "OSXUniversal", ("Standalone", "Win"): "Win",
                ("Standalone", "Win64"): "Win64", ("iPhone", "iOS"): "iOS"}


def guid_for(rel):
    return hashlib.md5((PACKAGE + "/" + rel).encode("utf-8")).hexdigest()


def plugin_meta(guid, rel):
    editor_os, editor_cpu, enabled = PLUGINS[rel]
    out = ["fileFormatVersion: 2", "guid: " + guid, "PluginImporter:", "  externalObjects: {}",
           "  serializedVersion: 2", "  iconMap: {}", "  executionOrder: {}", "  defineConstraints: []",
           "  isPreloaded: 0", "  isOverridable: 1", "  isExplicitlyReferenced: 0", "  validateReferences: 1",
           "  platformData:"]
    # "Any" block with explicit excludes, as Unity writes it when "Any Platform" is off
    out += ["  - first:", "      : Any", "    second:", "      enabled: 0", "      settings:"]
    excludes = {"Editor": 0 if editor_os else 1}
    for p in ALL_PLATFORMS:
        excludes[EXCLUDE_KEYS[p]] = 0 if p in enabled else 1
    for k in sorted(excludes):
        out.append("        Exclude %s: %d" % (k, excludes[k]))
    out += ["  - first:", "      Any: ", "    second:", "      enabled: 0", "      settings: {}"]
    out += ["  - first:", "      Editor: Editor", "    second:", "      enabled: %d" % (1 if editor_os else 0),
            "      settings:", "        CPU: %s" % (editor_cpu or "AnyCPU"), "        DefaultValueInitialized: true",
            "        OS: %s" % (editor_os or "AnyOS")]
    for p in ALL_PLATFORMS:
        on = p in enabled
        out += ["  - first:", "      %s: %s" % p, "    second:", "      enabled: %d" % (1 if on else 0), "      settings:"]
        if p == ("iPhone", "iOS"):
            out += ["        AddToEmbeddedBinaries: false", "        CPU: AnyCPU", "        CompileFlags: ",
                    "        FrameworkDependencies: "]
        elif p == ("Android", "Android"):
            out += ["        CPU: %s" % (enabled[p] if on else "ARMv7")]
        else:
            out += ["        CPU: %s" % (enabled[p] if on else "None")]
    return "\n".join(out) + "\n" + COMMON_TAIL


def meta_for(rel, is_dir):
    guid = guid_for(rel)
    head = "fileFormatVersion: 2\nguid: %s\n" % guid
    if is_dir:
        return head + "folderAsset: yes\nDefaultImporter:\n  externalObjects: {}\n" + COMMON_TAIL
    if rel in PLUGINS:
        return plugin_meta(guid, rel)
    ext = os.path.splitext(rel)[1].lower()
    if ext == ".cs":
        return head + ("MonoImporter:\n  externalObjects: {}\n  serializedVersion: 2\n  defaultReferences: []\n"
                       "  executionOrder: 0\n  icon: {instanceID: 0}\n") + COMMON_TAIL
    if ext == ".asmdef":
        return head + "AssemblyDefinitionImporter:\n  externalObjects: {}\n" + COMMON_TAIL
    if ext == ".shader":
        return head + ("ShaderImporter:\n  externalObjects: {}\n  defaultTextures: []\n  nonModifiableTextures: []\n"
                       "  preprocessorOverride: 0\n") + COMMON_TAIL
    if ext == ".mat":
        return head + "NativeFormatImporter:\n  externalObjects: {}\n  mainObjectFileID: 2100000\n" + COMMON_TAIL
    if rel == "package.json":
        return head + "PackageManifestImporter:\n  externalObjects: {}\n" + COMMON_TAIL
    if ext in (".md", ".txt", ".json", ".xml", ".bytes"):
        return head + "TextScriptImporter:\n  externalObjects: {}\n" + COMMON_TAIL
    return head + "DefaultImporter:\n  externalObjects: {}\n" + COMMON_TAIL


def ignored(name):
    # Unity ignores hidden names and names ending in '~' (Samples~, Documentation~), and their contents.
    return name.startswith(".") or name.endswith("~") or name.endswith(".meta")


def main(argv):
    force = "--force" in argv
    args = [a for a in argv if not a.startswith("--")]
    root = os.path.abspath(args[0] if args else os.path.join(os.path.dirname(__file__), "..", "..", "unity-package"))
    wanted = set(PLUGINS)
    for dirpath, dirnames, filenames in os.walk(root):
        # Samples~ is copied into Assets/ on import WITH its .meta files (scenes reference scripts by
        # GUID), so its contents get metas; the Samples~ folder itself and Documentation~ do not.
        at_root = os.path.abspath(dirpath) == root
        dirnames[:] = sorted(d for d in dirnames if not ignored(d) or (at_root and d == "Samples~"))
        for name in dirnames + sorted(f for f in filenames if not ignored(f)):
            full = os.path.join(dirpath, name)
            rel = os.path.relpath(full, root).replace(os.sep, "/")
            if rel != "Samples~":
                wanted.add(rel)
    # folders of plugin slots
    for p in PLUGINS:
        parts = p.split("/")
        for i in range(1, len(parts)):
            wanted.add("/".join(parts[:i]))
    written = 0
    for rel in sorted(wanted):
        full = os.path.join(root, rel)
        meta = full + ".meta"
        is_dir = os.path.isdir(full) or (rel not in PLUGINS and "." not in os.path.basename(rel) and not os.path.isfile(full))
        if is_dir:
            os.makedirs(full, exist_ok=True)
        if os.path.exists(meta) and not force:
            continue
        text = meta_for(rel, is_dir)
        if os.path.exists(meta):
            old = open(meta).read()
            m = re.search(r"^guid: ([0-9a-f]{32})$", old, re.M)
            if m:
                text = re.sub(r"^guid: [0-9a-f]{32}$", "guid: " + m.group(1), text, count=1, flags=re.M)
            if old == text:
                continue
        with open(meta, "w", newline="\n") as f:
            f.write(text)
        written += 1
    print("gen_metas: wrote %d .meta file(s) under %s" % (written, root))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
