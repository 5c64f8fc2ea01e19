"""The pass/fail bookkeeping of the Python tests that drive real processes (tests/app/*.py,
tests/slurm/test_slurm.py): every check prints one line, "ok   what" or "FAIL what", and the test
keeps going; finish() prints the count of failures and exits 1 if there was any, else 0.

A test imports it by its own location, so it works from any working directory and on a clean
clone (ctest runs `/usr/bin/python3 SOURCE/tests/<dir>/test_x.py ...`):
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
    from checks import check, finish  # noqa: E402
"""
import sys

failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)


def finish():
    print("%d failure(s)" % len(failures), flush=True)
    sys.exit(1 if failures else 0)
