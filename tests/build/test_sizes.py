#!/usr/bin/python3
"""tools/check-sizes: the tree is within its limits (no file in src/, include/ or tools/ over 400
lines, no function over 80), and the checker does catch what it is for (a long function, a long
file, a long member function, not a long table or comment; in Python a long def by its indented
body, nested or in a class or a script, not a short def with a long string or trailing comments)."""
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
py_body = "".join("    x += %d\n" % k for k in range(85))
py_string = '    s = """\n' + "text at column 0\n" * 90 + '"""\n'
py_comments = "    return 1\n" + "    # a note\n" * 90 + "\n\ndef g():\n    return 2\n"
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
    "tools C++": ({"tools/bench/f.cpp": "int f(int x) {\n" + body + "  return x;\n}\n"}, 1, "tools/bench/f.cpp:1: function f is 88"),
    "python def": ({"tools/a.py": "import os\n\n\ndef f(x):\n" + py_body + "    return x\n"}, 1, "tools/a.py:4: function f is 87"),
    "python method": ({"tools/b/c.py": "class C:\n    def m(self, x):\n" + py_body.replace("    ", "        ") +
                       "        return x\n"}, 1, "function m is 87"),
    "python script": ({"tools/run-x": "#!/usr/bin/python3\ndef main():\n" + py_body}, 1, "tools/run-x:2: function main is 86"),
    "python string": ({"tools/d.py": "def f():\n" + py_string + "    return s\n"}, 1, "function f is 94"),
    "python file": ({"tools/e.py": "x = 1\n" * 401}, 1, "tools/e.py: 401 lines"),
    "python short": ({"tools/g.py": 'T = """\n' + "def h():\n" * 90 + '"""\n\n\ndef f():\n' + py_comments}, 0, ""),
    "not python": ({"tools/h.sh": "#!/bin/bash\n" + "echo x\n" * 401, "tools/bench/results/r.py": "x = 1\n" * 401}, 0, ""),
}
for name, (files, want_rc, want_text) in cases.items():
    rc, out = check(tree_with(files))
    if rc != want_rc or want_text not in out:
        failures.append("%s: exit %d (expected %d), output:\n%s" % (name, rc, want_rc, out))
for f in failures:
    print("FAIL", f)
print("test_sizes: %d of %d checks failed" % (len(failures), len(cases) + 1))
sys.exit(1 if failures else 0)
