#!/usr/bin/python3
"""The contact law's batch loops are vectorised (contact/batch.hpp run_batch): each loop after a
`#pragma GCC ivdep` there must be reported "loop vectorized" by GCC when the force loop
(src/forces/forces.cpp) is compiled with the build's own flags. The staged law is fast only while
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
entry = next(e for e in entries if e["file"].endswith(os.path.join("src", "forces", "forces.cpp")))
cmd = shlex.split(entry["command"]) if "command" in entry else entry["arguments"]
if os.path.basename(cmd[0]) == "ccache":
    cmd = cmd[1:]
macros = subprocess.run([cmd[0], "-dM", "-E", "-x", "c++", "/dev/null"], capture_output=True, text=True).stdout
if "#define __GNUC__" not in macros or "__clang__" in macros:
    sys.exit("%s is not GCC: this check reads GCC's -fopt-info-vec report; configure with g++ "
             "(build-essential, installed by tools/install-deps)" % cmd[0])

# The loops of run_batch: the line after each `#pragma GCC ivdep` in batch.hpp.
lines = open(batch).read().split("\n")
loops = [k + 2 for k, l in enumerate(lines) if l.strip() == "#pragma GCC ivdep"]
if len(loops) < 2:
    sys.exit("found %d ivdep loops in %s: the test no longer matches the file" % (len(loops), batch))

with tempfile.TemporaryDirectory() as d:
    report = os.path.join(d, "vec.txt")
    out = cmd.index("-o")
    args = cmd[:out] + ["-o", os.path.join(d, "forces.o")] + cmd[out + 2:] + ["-fopt-info-vec-optimized=" + report]
    r = subprocess.run(args, cwd=entry["directory"], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("compiling forces.cpp failed:\n" + r.stderr)
    text = open(report).read()
done = {int(m.group(1)) for m in re.finditer(r"contact/batch\.hpp:(\d+):\d+: optimized: loop vectorized", text)}
missing = [n for n in loops if n not in done]
for n in loops:
    print("batch.hpp:%d %s" % (n, "vectorised" if n in done else "NOT vectorised"))
if missing:
    sys.exit("run_batch loops not vectorised at batch.hpp lines %s (see gcc -fopt-info-vec-missed)" % missing)
print("all %d run_batch loops vectorised" % len(loops))
