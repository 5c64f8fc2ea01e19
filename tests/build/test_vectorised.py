#!/usr/bin/python3
"""The contact laws' batch loops are vectorised (contact/batch.hpp run_batch): each loop after a
`#pragma GCC ivdep` there must be reported "loop vectorized" by GCC, for every law, when the force loop
(src/forces/forces*.cpp, a unit per law) is compiled with the build's own flags. The staged law is fast only while
every stage runs on SIMD lanes, and a small change (a bool in a stage's result, for one) makes GCC 12
leave a stage scalar without a warning: -6 % pair time, measured (docs/performance.md, issue 15).
It needs GCC's vectoriser report: with another compiler it fails and says so (tools/install-deps
installs GCC with build-essential).
usage: test_vectorised.py SOURCE_DIR BINARY_DIR"""
import json
import os
import re
import shlex
import subprocess
import sys
import tempfile

src, build = sys.argv[1], sys.argv[2]
batch = os.path.join(src, "include", "pardem", "contact", "batch.hpp")
entries = json.load(open(os.path.join(build, "compile_commands.json")))
# The translation units that instantiate the pair loop: one per law (forces.cpp: linear,
# forces_hertz.cpp: Hertz-Mindlin, forces_rolling.cpp: either with rolling and torsion resistance).
units = [e for e in entries if re.search(r"src/forces/forces(_\w+)?\.cpp$", e["file"])]
if len(units) < 2:
    sys.exit("found %d pair-loop units (src/forces/forces*.cpp) in compile_commands.json" % len(units))


def command(entry):
    cmd = shlex.split(entry["command"]) if "command" in entry else entry["arguments"]
    return cmd[1:] if os.path.basename(cmd[0]) == "ccache" else cmd


cmd0 = command(units[0])
macros = subprocess.run([cmd0[0], "-dM", "-E", "-x", "c++", "/dev/null"], capture_output=True, text=True).stdout
if "#define __GNUC__" not in macros or "__clang__" in macros:
    sys.exit("%s is not GCC: this check reads GCC's -fopt-info-vec report; configure with g++ "
             "(build-essential, installed by tools/install-deps)" % cmd0[0])

# The loops of run_batch: the line after each `#pragma GCC ivdep  // loop: KIND` in batch.hpp.
lines = open(batch).read().split("\n")
loops = {k + 2: m.group(1) for k, l in enumerate(lines)
         for m in [re.match(r"#pragma GCC ivdep\s*// loop: (\w+)", l.strip())] if m}
if len(loops) < 2 or len(loops) != sum(1 for l in lines if l.strip().startswith("#pragma GCC ivdep")):
    sys.exit("the ivdep loops of %s are not all tagged '// loop: KIND': the test no longer matches the file" % batch)

# Which loops each unit reaches, and its instances of the pair loop: 2 damping (or 2 law) variants
# x 2 record variants. Each instance of a loop is reported vectorised at least once (epilogues add
# reports), and an instance GCC leaves scalar is reported "couldn't vectorize loop": either fails.
INSTANCES = 2 * 2
REACHES = {"forces.cpp": {"stage", "frictionless", "overlap"},
           "forces_hertz.cpp": {"stage", "frictionless", "overlap"},
           "forces_rolling.cpp": {"stage", "rolling", "overlap"}}
missing = []
with tempfile.TemporaryDirectory() as d:
    for entry in units:
        cmd = command(entry)
        report = os.path.join(d, "vec.txt")
        out = cmd.index("-o")
        args = cmd[:out] + ["-o", os.path.join(d, "unit.o")] + cmd[out + 2:] + ["-fopt-info-vec-all=" + report]
        r = subprocess.run(args, cwd=entry["directory"], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit("compiling %s failed:\n%s" % (entry["file"], r.stderr))
        counts, scalar = {}, set()
        text = open(report).read()
        for m in re.finditer(r"contact/batch\.hpp:(\d+):\d+: optimized: loop vectorized", text):
            counts[int(m.group(1))] = counts.get(int(m.group(1)), 0) + 1
        for m in re.finditer(r"contact/batch\.hpp:(\d+):\d+: missed: couldn't vectorize loop", text):
            scalar.add(int(m.group(1)))
        name = os.path.basename(entry["file"])
        for line, kind in sorted(loops.items()):
            if kind not in REACHES.get(name, set()):
                continue
            n = counts.get(line, 0)
            print("%s: batch.hpp:%d (%s) vectorised in %d reports (%d instances)%s"
                  % (name, line, kind, n, INSTANCES, ", and left scalar in one" if line in scalar else ""))
            if n < INSTANCES or line in scalar:
                missing.append("%s:%d" % (name, line))
if set(REACHES) - {os.path.basename(e["file"]) for e in units}:
    sys.exit("pair-loop units missing from the build: %s"
             % sorted(set(REACHES) - {os.path.basename(e["file"]) for e in units}))
if missing:
    sys.exit("run_batch loops not vectorised in every instance: %s (see gcc -fopt-info-vec-missed)" % missing)
print("every run_batch loop vectorised in every instance of %d units" % len(units))
