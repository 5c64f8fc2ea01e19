#!/usr/bin/python3
"""tools/check-sizes: the tree is within its limits (no file in src/ or include/ over 400 lines,
no function over 80), and the checker does catch what it is for (a long function, a long file,
a long member function, not a long table or comment)."""
import os
import subprocess
import sys
import tempfile

root = sys.argv[1]
tool = os.path.join(root, "tools", "check-sizes")


def check(tree):
    r = subprocess.run([sys.executable, tool, tree], capture_output=True, text=True)
    return r.returncode, r.stdout


def tree_with(files):
    d = tempfile.mkdtemp()
    for rel, text in files.items():
        os.makedirs(os.path.dirname(os.path.join(d, rel)), exist_ok=True)
        open(os.path.join(d, rel), "w").write(text)
    return d


body = "".join("  x += %d;\n" % k for k in range(85))
failures = []
rc, out = check(root)
if rc != 0:
    failures.append("the tree is over the limits:\n" + out)
cases = {
    "long function": ({"src/a/a.cpp": "namespace p {\nint f(int x) {\n" + body + "  return x;\n}\n}\n"}, 1, "function f is 88"),
    "long member": ({"include/p/a.hpp": "struct S {\n  int g(int x) const {\n" + body + "  return x;\n  }\n};\n"}, 1, "function g"),
    "long file": ({"src/a/b.cpp": "int v;\n" * 401}, 1, "401 lines"),
    "table": ({"src/a/c.cpp": "const int t[] = {\n" + "  1,\n" * 90 + "};\n"}, 0, ""),
    "comment": ({"src/a/d.cpp": "/*\n" + "{ f() {\n" * 90 + "*/\nint f() { return 0; }\n"}, 0, ""),
    "short": ({"src/a/e.cpp": "int f(int x) {\n  if (x) {\n    return 1;\n  }\n  return 0;\n}\n"}, 0, ""),
}
for name, (files, want_rc, want_text) in cases.items():
    rc, out = check(tree_with(files))
    if rc != want_rc or want_text not in out:
        failures.append("%s: exit %d (expected %d), output:\n%s" % (name, rc, want_rc, out))
for f in failures:
    print("FAIL", f)
print("test_sizes: %d of %d checks failed" % (len(failures), len(cases) + 1))
sys.exit(1 if failures else 0)
