#!/usr/bin/env python3
"""The module dependencies declared in src/CMakeLists.txt (build/pardem-modules.txt, one
"module: dep dep" line each) are the "uses" column of the module table in docs/architecture.md.
External libraries (Eigen) in that column are not modules and are ignored; "all" means every
module above the row. Usage: test_module_table.py docs/architecture.md build/pardem-modules.txt"""
import re
import sys


def declared(path):
    table = {}
    for line in open(path):
        if line.strip():
            name, _, deps = line.partition(":")
            table[name.strip()] = deps.split()
    return table


def documented(path, modules):
    table, above = {}, []
    for line in open(path):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 3 or cells[0] not in modules:
            continue
        name, uses = cells[0], cells[2]
        words = re.split(r"[,\s]+", uses)
        deps = list(above) if words == ["all"] else [w for w in words if w in modules]
        table[name] = deps
        above.append(name)
    return table


def main():
    cmake = declared(sys.argv[2])
    docs = documented(sys.argv[1], set(cmake))
    errors = []
    for name, deps in cmake.items():
        if name not in docs:
            errors.append(f"module {name}: no row in {sys.argv[1]}")
        elif sorted(docs[name]) != sorted(deps):
            errors.append(f"module {name}: CMake depends on {sorted(deps)}, the docs say "
                          f"{sorted(docs[name])}")
    for e in errors:
        print(e)
    print(f"{len(cmake)} modules checked, {len(errors)} mismatches")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
