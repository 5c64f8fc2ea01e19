"""Submits a pardem-mpi job to Slurm (docs/cluster.md): writes the batch script (from the template
jobs/slurm/pardem.sbatch) into the output directory, submits it with sbatch, prints the job ids.

usage: tools/pardem-submit JOB [--ranks N] [--nodes M] [--time HH:MM:SS] [--partition P]
         [--output DIR] [--set key=value ...] [--until-done | --chain K] [--array key=v1,v2,...]
         [--resume | --overwrite] [--lead SECONDS] [--binary PATH] [--dry-run | --local]

  --chain K        at most K jobs in all: a job stopped by the time limit (exit 75 after its
                   checkpoint) submits the next one (--dependency=afterany), which continues with
                   --restart latest; --until-done: until the run is done (at most 100 links)
  --array key=v1,v2,...  or key=A-B (integers): one task per value, each in DIR/key=value/ with
                   --set key=value, each chained on its own
  --resume         the output directory holds this run: continue it (--restart latest)
  --overwrite      replace another run's outputs in the output directory
  --lead SECONDS   how long before the time limit Slurm sends USR1 (default: from the checkpoint
                   cost of the job's particle count, see docs/cluster.md)
  --dry-run        print the script, submit nothing
  --local          no Slurm: run the same tasks one after another here (mpirun -np N), in the
                   same folders
Exit status: 0 submitted (or, --local, every task done), 1 sbatch failed or a local task
failed, 2 usage error or an output directory that holds another run.
"""
import argparse
import os
import re
import shlex
import subprocess
import sys
import tomllib
from importlib import resources

from . import paths

# Checkpoint cost measured on the 2-core development machine (docs/checkpoints.md,
# tools/bench/results/checkpoint-io.md): 180 bytes per particle + 33 per contact (3.5 contacts
# per particle in a dense packing: 296 bytes per particle), written at about 190 MB/s (180 MB in
# 0.94 s on 2 ranks).
BYTES_PER_PARTICLE = 296
WRITE_RATE = 190e6
SLURM_SIGNAL_RESOLUTION = 60  # Slurm may send the signal up to 60 s early (or late: its event loop)
STEP_AND_STARTUP = 30         # the step in progress, the signal's way through mpirun, slow file systems


def fail(msg, status=2):
    print("pardem-submit: " + msg, file=sys.stderr)
    sys.exit(status)


def parse_array(spec):
    if not spec:
        return "", []
    key, sep, values = spec.partition("=")
    if not sep or not key or not values:
        fail("--array needs key=v1,v2,... or key=A-B, got '%s'" % spec)
    m = re.fullmatch(r"(-?\d+)-(-?\d+)", values)
    vals = [str(v) for v in range(int(m.group(1)), int(m.group(2)) + 1)] if m else values.split(",")
    if not vals or any(not v or "/" in v for v in vals):
        fail("--array: empty or invalid value in '%s'" % spec)
    return key, vals


def job_info(path, sets):
    """The output directory and particle count of the job (with the --set overrides that touch them)."""
    try:
        with open(path, "rb") as f:
            job = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail("%s: %s" % (path, e))
    name = job.get("job", {}).get("name", os.path.splitext(os.path.basename(path))[0])
    out = job.get("job", {}).get("output", "run/" + name)
    count = job.get("particles", {}).get("count")
    for s in sets:
        k, _, v = s.partition("=")
        if k == "job.output":
            out = v.strip().strip('"')
        elif k == "particles.count":
            count = int(v)
    return name, out, count


def lead_time(count):
    if not count:
        return 120, "no particle count in the job (start_from): 120 s"
    write = count * BYTES_PER_PARTICLE / WRITE_RATE
    lead = SLURM_SIGNAL_RESOLUTION + STEP_AND_STARTUP + int(10 * write + 0.999)
    return lead, ("%d s resolution of Slurm's signal + %d s for the step, mpirun and the file system + 10 x the "
                  "checkpoint write (N = %d: %.0f MB at %.0f MB/s = %.2f s)"
                  % (SLURM_SIGNAL_RESOLUTION, STEP_AND_STARTUP, count, count * BYTES_PER_PARTICLE / 1e6,
                     WRITE_RATE / 1e6, write))


def holds_run(d):
    return os.path.isdir(d) and any(n == "run-id" or n == "timeseries.h5" or n.startswith("checkpoint-")
                                    for n in os.listdir(d))


def template():
    """The batch-script template jobs/slurm/pardem.sbatch, read as package data: in the checkout
    pardem_tools/data/pardem.sbatch is a symbolic link to it (one copy; an installed package holds
    the file itself, copied when it was built)."""
    return (resources.files(__package__) / "data" / "pardem.sbatch").read_text()


def script_text(a, name, out, key, values, lead, why):
    q = shlex.quote
    fields = {
        "NAME": name, "RANKS": str(a.ranks), "TIME": a.time, "LEAD": str(lead), "LEAD_WHY": why,
        "NODES_LINE": "#SBATCH --nodes=%d" % a.nodes if a.nodes else "# (no --nodes: Slurm chooses)",
        "PARTITION_LINE": "#SBATCH --partition=%s" % a.partition if a.partition else "# (default partition)",
        "LOGS": out, "BINARY": q(a.binary), "JOB": q(a.job), "OUTPUT": q(out),
        "SCRIPT": q(os.path.join(out, "pardem.sbatch")),
        "SETS": " ".join("--set %s" % q(s) for s in a.set), "OVERWRITE": "1" if a.overwrite else "0",
        "LINKS": str(0 if a.until_done else a.chain), "ARRAY_KEY": q(key) if key else '""',
        "ARRAY_VALUES": " ".join(q(v) for v in values),
    }
    text = template()
    for k, v in fields.items():
        text = text.replace("@%s@" % k, v)
    return text


def run_local(a, out, key, values):
    """The tasks one after another, with the batch script's restart rule."""
    env = dict(os.environ)
    status = 0
    for k, v in (enumerate(values) if key else [(None, None)]):
        d = os.path.join(out, "%s=%s" % (key, v)) if key else out
        sets = sum((["--set", s] for s in a.set), []) + (["--set", "%s=%s" % (key, v)] if key else [])
        os.makedirs(d, exist_ok=True)
        extra = ["--restart", "latest"] if any(n.startswith("checkpoint-") and n.endswith(".h5") for n in os.listdir(d)) \
            else (["--overwrite"] if a.overwrite else [])
        cmd = ["mpirun", "-np", str(a.ranks), a.binary, a.job, "--output", d] + sets + extra
        print("pardem-submit --local: " + " ".join(shlex.quote(c) for c in cmd), flush=True)
        r = subprocess.run(cmd, env=env)
        print("pardem-submit --local: %s: exit status %d" % (d, r.returncode), flush=True)
        status = status or r.returncode
    return 1 if status else 0


def main():
    ap = argparse.ArgumentParser(prog="pardem-submit", usage=__doc__.split("\n\n")[1].replace("usage: ", ""))
    ap.add_argument("job")
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--nodes", type=int, default=0)
    ap.add_argument("--time", default="01:00:00")
    ap.add_argument("--partition", default="")
    ap.add_argument("--output", default="")
    ap.add_argument("--set", action="append", default=[])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--until-done", action="store_true")
    g.add_argument("--chain", type=int, default=1)
    ap.add_argument("--array", default="")
    h = ap.add_mutually_exclusive_group()
    h.add_argument("--resume", action="store_true")
    h.add_argument("--overwrite", action="store_true")
    ap.add_argument("--lead", type=int, default=0)
    ap.add_argument("--binary", default=None)
    m = ap.add_mutually_exclusive_group()
    m.add_argument("--dry-run", action="store_true")
    m.add_argument("--local", action="store_true")
    a = ap.parse_args()
    if a.ranks < 1 or a.chain < 1:
        fail("--ranks and --chain must be at least 1")
    if not re.fullmatch(r"(\d+-)?\d+(:\d\d){0,2}", a.time):
        fail("--time: expected [D-]HH:MM:SS, got '%s'" % a.time)
    a.job = os.path.abspath(a.job)
    # default: the checkout's build (the one this package lies in, else the one around the current directory)
    a.binary = os.path.abspath(a.binary or os.path.join(paths.checkout("pardem-submit", "--binary"), "build", "bin",
                                                        "pardem-mpi"))
    name, out, count = job_info(a.job, a.set)
    out = os.path.abspath(a.output or out)
    key, values = parse_array(a.array)
    folders = [os.path.join(out, "%s=%s" % (key, v)) for v in values] if key else [out]
    if not (a.resume or a.overwrite or a.dry_run):
        taken = [d for d in folders if holds_run(d)]
        if taken:
            fail("%s holds a run already: continue it with --resume, or replace it with --overwrite" % taken[0])
    if a.local:
        return run_local(a, out, key, values)
    lead, why = (a.lead, "given with --lead") if a.lead else lead_time(count)
    text = script_text(a, name, out, key, values, lead, why)
    if a.dry_run:
        sys.stdout.write(text)
        return 0
    os.makedirs(out, exist_ok=True)
    script = os.path.join(out, "pardem.sbatch")
    with open(script, "w") as f:
        f.write(text)
    os.chmod(script, 0o755)
    cmd = ["sbatch", "--parsable"]
    if key:
        cmd += ["--array=0-%d" % (len(values) - 1), "--output=%s/slurm-%%A_%%a.out" % out]
    r = subprocess.run(cmd + [script], capture_output=True, text=True)
    if r.returncode != 0:
        fail("sbatch failed: " + (r.stderr.strip() or r.stdout.strip()), 1)
    job_id = r.stdout.strip().split(";")[0]
    print("pardem-submit: job %s%s: %s (script %s)" % (job_id, " (array of %d tasks)" % len(values) if key else "",
                                                       ", ".join(folders), script))
    print(job_id)
    return 0


if __name__ == "__main__":
    sys.exit(main())
