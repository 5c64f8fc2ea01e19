"""What the tools' tests share: the checkout, the scratch folder (--scratch; the fixture runs of
make_runs.py for the tests that read them), the pardem-mpi binary (--binary) and running a tool.

ctest passes the options (tests.cmake); by hand, from the checkout:
    /usr/bin/python3 -m pytest tests/tools/test_stats.py
    /usr/bin/python3 -m pytest tests/tools/test_recompute.py --scratch build/tests/scratch-tools
"""
import os
import subprocess

import pytest

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def pytest_addoption(parser):
    parser.addoption("--scratch", default=os.path.join(SOURCE, "build", "tests", "scratch-tools"),
                     help="scratch folder (the fixture runs of make_runs.py; default build/tests/scratch-tools)")
    parser.addoption("--binary", default=os.path.join(SOURCE, "build", "bin", "pardem-mpi"),
                     help="the pardem-mpi binary (default build/bin/pardem-mpi)")


@pytest.fixture(scope="session")
def src():
    """The checkout."""
    return SOURCE


@pytest.fixture(scope="session")
def scratch(request):
    return os.path.abspath(request.config.getoption("--scratch"))


@pytest.fixture(scope="session")
def binary(request):
    return os.path.abspath(request.config.getoption("--binary"))


def run_tool(name, *args, env=None, check=True, tail=3000):
    """Runs tools/NAME ARGS with /usr/bin/python3, prints the ends of its output; returns the result."""
    cmd = ["/usr/bin/python3", os.path.join(SOURCE, "tools", name)] + list(args)
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    print(name, " ".join(args), "->", r.returncode)
    print(r.stdout[-tail:], r.stderr[-tail:])
    if check:
        assert r.returncode == 0, r.stderr
    return r


def text_files(top):
    """(path, text) of the text files under SOURCE/top, links and __pycache__ left out."""
    for d, dirs, names in os.walk(os.path.join(SOURCE, top)):
        dirs[:] = sorted(x for x in dirs if not os.path.islink(os.path.join(d, x)) and x != "__pycache__")
        for n in sorted(names):
            p = os.path.join(d, n)
            try:
                with open(p, encoding="utf-8") as f:
                    yield p, f.read()
            except (UnicodeDecodeError, OSError):
                continue


@pytest.fixture(scope="session")
def sources():
    """text_files: sources("tools") yields (path, text) of each text file under tools/."""
    return text_files


@pytest.fixture(scope="session")
def tool():
    """run_tool: tool("pardem-summary", RUN, ...) runs tools/pardem-summary."""
    return run_tool
