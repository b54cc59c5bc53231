#!/usr/bin/env python3
"""Every type and member the stand-ins declare must have its row in tests/unity/stubs/CHECKED.md.

usage: check_stub_table.py <StubApi output> <CHECKED.md>

The StubApi output has one "Type<TAB>member" line per declared member ("(type)" for the type itself).
A table row is `| `Type` | `member` `member` ... | source | result |`. The check fails when a declared
type has no row, a declared member is missing from its type's row, a row names a type or member the
stand-ins no longer declare, or a row has no source or result. This keeps the record of what was checked
against Unity's published C# in step with the stand-ins themselves.
"""
import re
import sys


def main(api_path, table_path):
    declared = {}
    for line in open(api_path, encoding="utf-8"):
        line = line.rstrip("\n")
        if not line:
            continue
        t, m = line.split("\t")
        declared.setdefault(t, set())
        if m != "(type)":
            declared[t].add(m)

    rows = {}
    errors = []
    for n, line in enumerate(open(table_path, encoding="utf-8"), 1):
        if not line.startswith("| `"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 4:
            errors.append("CHECKED.md:%d: a row needs 4 cells (type, members, checked against, result)" % n)
            continue
        t = cells[0].strip("`")
        if t in rows:
            errors.append("CHECKED.md:%d: second row for %s" % (n, t))
        members = set(re.findall(r"`([^`]+)`", cells[1]))
        if not cells[2] or not cells[3]:
            errors.append("CHECKED.md:%d: %s has no source or no result" % (n, t))
        rows[t] = (n, members)

    for t in sorted(declared):
        if t not in rows:
            errors.append("%s: declared by the stand-ins, no row in CHECKED.md" % t)
            continue
        n, listed = rows[t]
        for m in sorted(declared[t] - listed):
            errors.append("CHECKED.md:%d: %s.%s is declared by the stand-ins but not listed" % (n, t, m))
        for m in sorted(listed - declared[t]):
            errors.append("CHECKED.md:%d: %s.%s is listed but the stand-ins do not declare it" % (n, t, m))
    for t in sorted(set(rows) - set(declared)):
        errors.append("CHECKED.md:%d: row for %s, which the stand-ins do not declare" % (rows[t][0], t))

    for e in errors:
        print(e)
    members = sum(len(v) for v in declared.values())
    if errors:
        print("stand-in table check FAILED (%d problems)" % len(errors))
        return 1
    print("stand-in table check: %d types, %d members, each with its row in CHECKED.md" % (len(declared), members))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
