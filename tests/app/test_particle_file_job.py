#!/usr/bin/python3
"""A job that starts from a particle file (particles.start_from), CSV and LAMMPS data, read by the
ranks together, each its byte range (src/io/parallel_read.hpp): the outputs of a short compression
are bitwise the same on 1, 2 and 3 ranks, for either format; the ids are not dense and not in
file order, the files have comments and blank lines among the particles.
usage: test_particle_file_job.py BINARY SOURCE_DIR SCRATCH_DIR"""
import os
import random
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import check, finish  # noqa: E402

binary, source, work = sys.argv[1:4]
compare = os.path.join(source, "tools", "compare-outputs")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)

# 1000 spheres on a jittered lattice (no overlaps), random velocities, ids 7, 3, 1000, 12, ...
rng = random.Random(32)
L, n = 25.0, 10
ids = rng.sample(range(1, 100000), n ** 3)
atoms = []
for k, id_ in enumerate(ids):
    i, j, m = k % n, k // n % n, k // n // n
    x = [(c + 0.5) * L / n + rng.uniform(-0.2, 0.2) for c in (i, j, m)]
    v = [rng.gauss(0, 0.1) for _ in range(3)]
    w = [rng.gauss(0, 0.01) for _ in range(3)]
    atoms.append((id_, rng.uniform(0.8, 1.2), x, v, w))


def num(x):
    return repr(float(x))


with open(os.path.join(work, "start.csv"), "w") as f:
    f.write("# a starting state\n# box %s %s %s\nid,radius,x,y,z,vx,vy,vz,wx,wy,wz\n" % (L, L, L))
    for k, (id_, r, x, v, w) in enumerate(atoms):
        if k % 97 == 50:
            f.write("\n# a comment among the particles\n")
        f.write(",".join([str(id_), num(r)] + [num(c) for c in x + v + w]) + "\n")
with open(os.path.join(work, "start.data"), "w") as f:
    f.write("LAMMPS data file, atom_style sphere\n\n%d atoms\n1 atom types\n\n" % len(atoms))
    f.write("0 %s xlo xhi\n0 %s ylo yhi\n0 %s zlo zhi\n\nVelocities\n\n" % (L, L, L))
    for k, (id_, r, x, v, w) in enumerate(reversed(atoms)):  # (velocities first, in another order)
        f.write(" ".join([str(id_)] + [num(c) for c in v + w]) + ("   # one\n" if k % 89 == 3 else "\n"))
    f.write("\nAtoms # sphere\n\n")
    for k, (id_, r, x, v, w) in enumerate(atoms):
        f.write(" ".join([str(id_), "1", num(2 * r), "2000.0"] + [num(c) for c in x]) + " 0 0 0\n")
        if k % 101 == 7:
            f.write("\n")

JOB = """[job]
name = "from-file"
[particles]
start_from = "%s"
density = 2000.0
[contact]
kn = 1.0e5
kt = 2.0e4
gamma_n = 100.0
gamma_t = 20.0
mu = 0.1
[damping]
translational = 100.0
rotational = 20.0
[time]
dt_over_tc = 0.02
[neighbors]
skin = 0.2
[output]
every = 100
progress_seconds = 0.0
[[phase]]
name = "compress"
kind = "isotropic"
volume_fraction = 0.45
duration = 15.0
"""


def pardem(np_, job, out):
    cmd = ["mpirun", "-np", str(np_), "--oversubscribe", binary, job, "--output", os.path.join(work, out)]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=work)
    r.text = r.stdout + r.stderr
    return r


def same(a, b):
    d = subprocess.run([compare, os.path.join(work, a), os.path.join(work, b)], capture_output=True, text=True)
    print(d.stdout[-1500:])
    return d.returncode == 0


for start in ("start.csv", "start.data"):
    job = os.path.join(work, "job-%s.toml" % start.split(".")[1])
    open(job, "w").write(JOB % start)
    for np_ in (1, 2, 3):
        out = "%s-np%d" % (start, np_)
        r = pardem(np_, job, out)
        check(r.returncode == 0, "%s on %d ranks: the job runs (%s)" % (start, np_, r.text[-300:].strip().replace("\n", " | ")))
        if np_ > 1 and r.returncode == 0:
            check(same("%s-np1" % start, out), "%s: the outputs on %d ranks are bitwise those on 1" % (start, np_))
finish()
