"""Where the pardem-mpi checkout is, for the tools' defaults (job files, the binary, run/ and
docs/ folders): the checkout this package lies in (tools/pardem_tools, run from the checkout or
installed with ``pip install -e tools``), else the first folder from the current directory upward
with CMakeLists.txt and jobs/ (the package installed elsewhere, run inside a checkout)."""
import os
import sys


def is_checkout(d):
    return os.path.isfile(os.path.join(d, "CMakeLists.txt")) and os.path.isdir(os.path.join(d, "jobs"))


def find_checkout(start=None):
    """The checkout's folder, or None."""
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
    if is_checkout(here):
        return here
    d = os.path.abspath(start or os.getcwd())
    while not is_checkout(d):
        if os.path.dirname(d) == d:
            return None
        d = os.path.dirname(d)
    return d


def checkout(tool, instead=""):
    """The checkout's folder; exits with status 2 (a usage error) and a clear message if there is none."""
    root = find_checkout()
    if root is None:
        print("%s: no pardem-mpi checkout found: run it inside one (a folder with CMakeLists.txt and jobs/, "
              "looked for from %s upward)%s" % (tool, os.getcwd(), ", or give " + instead if instead else ""),
              file=sys.stderr)
        sys.exit(2)
    return root
