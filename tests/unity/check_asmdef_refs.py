#!/usr/bin/env python3
"""Checks that an optional-package asmdef references exactly the assemblies its code is compiled
against in run.sh's compile check (the stand-ins carry the real packages' assembly names).

Unity resolves asmdef references by assembly NAME; a name no assembly has is dropped, so a typo
("Meta.XR.MRUtilityKit" for MRUK's "meta.xr.mrutilitykit") leaves the code unable to see the
package, and it fails to compile in a real project while the stand-in compile check passes.

Usage: check_asmdef_refs.py <package dir> <asmdef path>=<assembly>[,<assembly>...] ...
"""
import json
import os
import sys


def main(argv):
    root = argv[0]
    own = set()
    for dirpath, _, files in os.walk(root):
        for f in files:
            if f.endswith(".asmdef"):
                own.add(json.load(open(os.path.join(dirpath, f)))["name"])
    problems = 0
    checked = 0
    for spec in argv[1:]:
        path, wanted = spec.split("=", 1)
        wanted = set(w for w in wanted.split(",") if w)
        refs = json.load(open(os.path.join(root, path))).get("references", [])
        external = set(r for r in refs if r not in own)
        if any(r.startswith("GUID:") for r in refs):
            print("%s: GUID references cannot be checked by name" % path)
            problems += 1
        if external != wanted:
            print("%s references %s; its code is compiled against %s" % (path, sorted(external), sorted(wanted)))
            problems += 1
        checked += 1
    print("asmdef references: %d optional-package asmdefs, %s" % (checked, "OK" if not problems else "%d problem(s)" % problems))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
