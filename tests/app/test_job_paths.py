#!/usr/bin/python3
"""What a job file may make pardem-mpi read and write (issue 34), through the real binary:
- petsc_options: each option that named a file (issue 34's table) and each other refused family
  (files and viewers, monitors, programs, error handling) exits 2 before anything is written,
  both with --check and with a real run, naming the key and the option; a file at the option's
  path keeps its bytes;
- PETSc reads nothing else: with PETSC_OPTIONS, PETSC_OPTIONS_YAML, ~/.petscrc, ./.petscrc and
  ./petscrc all naming files and another line search, no file appears and the minimised packing
  is the same bits as without them; the start-up report says the variables were ignored; the
  accepted options and solver_view run (the view lands in the output folder; the packing keeps
  its bits);
- start_from as /dev/zero, a named pipe, a directory, a sparse 2 GiB .csv and random bytes as
  .csv, a checkpoint whose header claims more particles than it holds, --restart as a pipe or a
  directory, and a job file that is a device or a pipe: each refused within seconds, with the
  largest resident set of any process under 200 MB;
- a run writes only inside its output folder (job.output, --set job.output, --output), and
  never writes over or removes what it reads (start_from among the outputs of its folder with
  --overwrite; a restart with --overwrite keeps its checkpoint); job.name '..' is refused.
usage: test_job_paths.py BINARY SOURCE_DIR SCRATCH_DIR"""
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import time

import h5py

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import check, finish  # noqa: E402

binary, source, work = (os.path.abspath(a) for a in sys.argv[1:4])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
job = os.path.join(work, "minimize.toml")
shutil.copy(os.path.join(source, "tests", "io", "jobs", "minimize.toml"), job)
LMVM = ["--set", "phase.pack.solver=lmvm", "--set", "phase.pack.migrate_distance=0.3"]
victim = os.path.join(work, "victim.txt")
VICTIM = b"a line of text that must survive\n"


def pardem(*args, np=1, cwd=work, env=None, job_file=job):
    """Runs pardem-mpi; the result has returncode, text, seconds and rss_mb, the largest resident
    set of the processes (GNU time's %M: its own fork is small, where this Python's would count).
    np=0: the binary alone (a singleton: mpirun takes 2 s more to report a failed rank). The
    seconds are printed, never checked (a test must pass at any machine speed): a read that
    hangs (a pipe nobody writes) is caught by the 300 s bound, a failure."""
    launch = ["mpirun", "-np", str(np), "--oversubscribe"] if np else []
    with tempfile.NamedTemporaryFile("r") as rss:
        t0 = time.time()
        r = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", rss.name] + launch + [binary, job_file] + list(args),
                           capture_output=True, text=True, cwd=cwd, env=env, timeout=300)
        r.seconds = time.time() - t0
        r.rss_mb = int(rss.read().split()[-1]) / 1024.0
    r.text = r.stdout + r.stderr
    return r


def digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest() if os.path.isfile(path) else None


def datasets(path):
    """Every dataset of an HDF5 file, as bytes."""
    with h5py.File(path) as f:
        out = {}
        f.visititems(lambda n, o: out.__setitem__(n, o[()].tobytes()) if isinstance(o, h5py.Dataset) else None)
        return out


def tree(root, skip=()):
    """(path, size, mtime, digest) of every file under root, except under the folders `skip`."""
    found = []
    for d, dirs, names in os.walk(root):
        dirs[:] = [x for x in dirs if os.path.join(d, x) not in skip]
        for n in names:
            p = os.path.join(d, n)
            if os.path.isfile(p):
                st = os.stat(p)
                found.append((p, st.st_size, st.st_mtime_ns, digest(p)))
    return sorted(found)


# ---------------------------------------------------------------------------- petsc_options
REFUSED = [  # (options with PATH for the victim, the option named in the message)
    ("-log_view :PATH", "-log_view"), ("-log_view ascii:PATH", "-log_view"), ("-tao_view ascii:PATH", "-tao_view"),
    ("-log_trace PATH", "-log_trace"), ("-history PATH", "-history"), ("-options_view ascii:PATH", "-options_view"),
    ("-malloc_view ascii:PATH", "-malloc_view"), ("-tao_monitor ascii:PATH", "-tao_monitor"),
    ("-tao_ls_monitor ascii:PATH", "-tao_ls_monitor"), ("-tao_converged_reason ascii:PATH", "-tao_converged_reason"),
    ("-tao_lmvm_mat_view ascii:PATH", "-tao_lmvm_mat_view"), ("-options_file PATH", "-options_file"),
    ("-viewer_binary_filename PATH", "-viewer_binary_filename"), ("-malloc_dump", "-malloc_dump"),
    ("-LOG_VIEW :PATH", "-LOG_VIEW"), ("--log_view :PATH", "--log_view"),
    ("-start_in_debugger noxterm", "-start_in_debugger"), ("-on_error_attach_debugger", "-on_error_attach_debugger"),
    ("-debugger_ranks 0", "-debugger_ranks"), ("-on_error_abort", "-on_error_abort"),
    ("-prefix_push tao_ -view ascii:PATH", "-prefix_push"), ("-tao_ls_type ascii:PATH", "-tao_ls_type ascii:"),
]
for options, named in REFUSED:
    text = options.replace("PATH", victim)
    for mode in ("--check", "run"):
        open(victim, "wb").write(VICTIM)
        out = os.path.join(work, "out-refused")
        r = pardem(*LMVM, "--set", 'phase.pack.petsc_options="%s"' % text, "--output", out,
                   *(["--check"] if mode == "--check" else []), np=0)
        check(r.returncode == 2 and "phase.pack.petsc_options: '%s" % named in r.text,
              "petsc_options %r refused (%s): exit %d" % (options, mode, r.returncode))
        check(open(victim, "rb").read() == VICTIM and not os.path.exists(out),
              "petsc_options %r (%s): the file at the path keeps its bytes, nothing written" % (options, mode))

# ------------------------------------------------------------- PETSc's other inputs: ignored
clean = os.path.join(work, "clean")
r = pardem(*LMVM, "--output", clean)
check(r.returncode == 0 and "PETSc: the options of petsc_options only" in r.text, "clean lmvm run, start-up report")
rc_dir, home = os.path.join(work, "rc"), os.path.join(work, "home")
os.makedirs(rc_dir)
os.makedirs(home)
picked = {k: os.path.join(work, "picked-" + k + ".txt") for k in ("home", "dot", "plain", "env", "yaml")}
for name, where in (("home", os.path.join(home, ".petscrc")), ("dot", os.path.join(rc_dir, ".petscrc")),
                    ("plain", os.path.join(rc_dir, "petscrc"))):
    open(where, "w").write("-history %s\n-log_view ascii:%s\n-tao_view ascii:%s\n-tao_ls_type armijo\n"
                           % ((picked[name],) * 3))
env = dict(os.environ, HOME=home, PETSC_OPTIONS="-tao_view ascii:%s -tao_ls_type unit" % picked["env"],
           PETSC_OPTIONS_YAML="tao_view: ascii:%s" % picked["yaml"])
rc_out = os.path.join(work, "with-rc")
r = pardem(*LMVM, "--output", rc_out, cwd=rc_dir, env=env)
check(r.returncode == 0, "lmvm run with PETSC_OPTIONS, PETSC_OPTIONS_YAML and three petscrc files")
check(not any(os.path.exists(p) for p in picked.values()), "no file that they name was written")
check("PETSC_OPTIONS, PETSC_OPTIONS_YAML set in the environment: ignored" in r.text,
      "the start-up report says the variables were ignored")
check(datasets(os.path.join(clean, "checkpoint-pack.h5")) == datasets(os.path.join(rc_out, "checkpoint-pack.h5")),
      "the minimised packing is the same bits as without them")

accepted = "-tao_ls_type more-thuente -tao_ls_max_funcs 40 -tao_lmvm_mat_lmvm_hist_size 7"
r = pardem(*LMVM, "--set", 'phase.pack.petsc_options="%s"' % accepted, "--output", os.path.join(work, "accepted"))
check(r.returncode == 0 and "was not used" not in r.text, "the accepted options run (%s)" % accepted)
viewed = os.path.join(work, "viewed")
r = pardem(*LMVM, "--set", "phase.pack.solver_view=true", "--output", viewed, np=2)
view = os.path.join(viewed, "minimize-pack-solver.txt")
check(r.returncode == 0 and os.path.isfile(view) and "type: lmvm" in open(view).read(),
      "solver_view writes the TAO view to minimize-pack-solver.txt in the output folder")
check(datasets(os.path.join(clean, "checkpoint-pack.h5")) == datasets(os.path.join(viewed, "checkpoint-pack.h5")),
      "with solver_view (on 2 ranks) the packing keeps its bits")

# ------------------------------------------------------------------ reads that cannot exhaust
start = os.path.join(work, "start.toml")
open(start, "w").write(open(job).read().split("[[phase]]")[0].replace("count = 100\n", 'start_from = "X"\n')
                       + '[[phase]]\nname = "rest"\nkind = "relax"\nduration = 0.001\n')
fifo, folder = os.path.join(work, "pipe.csv"), os.path.join(work, "folder.csv")
os.mkfifo(fifo)
os.makedirs(folder)
sparse = os.path.join(work, "sparse.csv")
with open(sparse, "wb") as f:
    f.truncate(2 << 30)
noise = os.path.join(work, "noise.csv")
open(noise, "wb").write(os.urandom(64 << 20))
lying = os.path.join(work, "lying.h5")
shutil.copy(os.path.join(clean, "checkpoint-pack.h5"), lying)
with h5py.File(lying, "r+") as f:
    f["state"].attrs["particles"] = 10 ** 11
CASES = [("/dev/zero", 2, "particles.start_from: /dev/zero is a character device, not a regular file"),
         (fifo, 2, "pipe.csv is a named pipe (FIFO), not a regular file"),
         (folder, 2, "folder.csv is a directory, not a regular file"),
         (sparse, 4, "sparse.csv:1: binary content: not a CSV particle file"),
         (noise, 4, "noise.csv:"),
         (lying, 4, "the header says 100000000000 particles and")]
for path, status, message in CASES:
    r = pardem("--set", 'particles.start_from="%s"' % path, "--output", os.path.join(work, "out-start"),
               job_file=start, np=0)
    check(r.returncode == status and message in r.text and r.rss_mb < 200,
          "start_from %s: exit %d in %.1f s, max RSS %.0f MB" % (os.path.basename(path), r.returncode, r.seconds,
                                                                 r.rss_mb))
for path in (fifo, folder):
    r = pardem("--restart", path, "--output", os.path.join(work, "out-restart"), np=0)
    check(r.returncode == 2 and "--restart %s: is a" % path in r.text,
          "--restart %s: exit %d" % (os.path.basename(path), r.returncode))
for path in ("/dev/zero", fifo):
    r = pardem(job_file=path, np=0)
    check(r.returncode == 2 and "%s: cannot open job file: is a" % path in r.text,
          "the job file %s: exit %d" % (path, r.returncode))
check(not os.path.exists(os.path.join(work, "out-start")) and not os.path.exists(os.path.join(work, "out-restart")),
      "the refused reads wrote nothing")
os.remove(sparse)
os.remove(noise)

# --------------------------------------------------------------- writes: the output folder only
area = os.path.join(work, "area")
os.makedirs(os.path.join(area, "inputs"))
inputs = os.path.join(area, "inputs")
shutil.copy(os.path.join(clean, "checkpoint-pack.h5"), os.path.join(inputs, "state.h5"))
shutil.copy(job, os.path.join(inputs, "job.toml"))
branch = os.path.join(inputs, "branch.toml")
open(branch, "w").write(open(start).read().replace('start_from = "X"', 'start_from = "state.h5"')
                        .replace("[[phase]]", "[output]\nparticle_files = true\nsnapshot_every = 1\n\n[[phase]]", 1))
for how, args, where in (("job.output", ["--set", 'job.output="%s"' % os.path.join(area, "a")], "a"),
                         ("--output", ["--output", os.path.join(area, "b")], "b"),
                         ("--set job.output relative", ["--set", 'job.output="c"'], "c")):
    jobfile = branch if how != "--output" else os.path.join(inputs, "job.toml")
    extra = LMVM + ["--set", "phase.pack.solver_view=true"] if jobfile != branch else []
    before = tree(area)
    r = pardem(*args, *extra, job_file=jobfile, cwd=area, np=2 if jobfile == branch else 1)
    out = os.path.join(area, where)
    check(r.returncode == 0 and os.path.isdir(out), "%s: the run (%s)" % (how, os.path.basename(jobfile)))
    check(tree(area, skip=(out,)) == before, "%s: nothing outside %s changed, the inputs keep their bytes" % (how, out))
r = pardem("--set", "job.name=..", "--output", os.path.join(work, "out-dots"), np=0)
check(r.returncode == 2 and "job.name: must not be '.' or '..'" in r.text, "job.name '..' is refused")

# start_from among the outputs of the folder: --overwrite would remove it, the run replace it.
own = os.path.join(work, "own")
check(pardem(*LMVM, "--output", own).returncode == 0, "a run into own/")
inside = os.path.join(own, "checkpoint-pack.h5")
kept = digest(inside)
r = pardem("--set", 'particles.start_from="%s"' % inside, "--output", own, "--overwrite", job_file=start, np=0)
check(r.returncode == 2 and "particles.start_from: %s is the output checkpoint-pack.h5" % inside in r.text,
      "start_from among the outputs of its output folder is refused, even with --overwrite")
check(digest(inside) == kept, "... and keeps its bytes")
# A restart into a folder of another run with --overwrite keeps the checkpoint it reads, however
# the path is spelt.
open(os.path.join(own, "run-id"), "w").write("0123456789abcdef\n")
fill = os.path.join(own, "checkpoint-fill.h5")
kept = digest(fill)
r = pardem(*LMVM, "--restart", "./own/checkpoint-fill.h5", "--output", own, "--overwrite")
check(r.returncode == 0 and digest(fill) == kept, "a restart with --overwrite keeps its checkpoint (exit %d)"
      % r.returncode)
# --restart latest reads only the regular checkpoint-*.h5 of the folder.
os.mkfifo(os.path.join(own, "checkpoint-step999999999999.h5"))
r = pardem(*LMVM, "--restart", "latest", "--output", own)
check(r.returncode == 0 and "checkpoint-step999999999999.h5 is a named pipe (FIFO), not a regular file, skipped"
      in r.text, "--restart latest skips a FIFO among the checkpoints (exit %d)" % r.returncode)

finish()
