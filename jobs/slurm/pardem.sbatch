#!/bin/bash
# A pardem-mpi batch script for Slurm (docs/cluster.md). tools/pardem-submit fills in the @...@
# fields and writes the result to the output directory; to write your own, copy this file and
# replace them by hand (sbatch options given on the sbatch command line override these lines).
#
# What it does: runs pardem-mpi under mpirun in the background and forwards the USR1 that Slurm
# sends LEAD seconds before the time limit (--signal=B:USR1@LEAD: "B:" sends it to this batch
# shell only; without it only job steps are signalled, and mpirun started from the batch shell
# is not a job step). pardem-mpi finishes its step, writes a checkpoint and exits with 75; then
# this script submits the next link of the chain (afterany: the next link starts when this job
# has ended, whatever its state; afterok would never start after a requeue). Exit 0: the run is
# done, nothing more is submitted. Any other status: stop and keep the logs.
#SBATCH --job-name=@NAME@
#SBATCH --ntasks=@RANKS@
@NODES_LINE@
#SBATCH --time=@TIME@
@PARTITION_LINE@
#SBATCH --signal=B:USR1@@LEAD@
#SBATCH --output=@LOGS@/slurm-%j.out
#SBATCH --open-mode=append
# Lead time @LEAD@ s: @LEAD_WHY@

# Load what pardem-mpi was built with here (e.g. module load openmpi hdf5), if needed.

set -u
BINARY=@BINARY@
JOB=@JOB@
OUTPUT=@OUTPUT@
SCRIPT=@SCRIPT@
SETS=(@SETS@)
OVERWRITE=@OVERWRITE@  # 1: the first link may replace another run's outputs (--overwrite)
LINKS=@LINKS@          # links of the chain in all (0: until done, at most 100)
ARRAY_KEY=@ARRAY_KEY@  # a job array: one task per value, each in OUTPUT/KEY=VALUE/
ARRAY_VALUES=(@ARRAY_VALUES@)
LINK=${PARDEM_LINK:-1}
TASK=${PARDEM_TASK:-${SLURM_ARRAY_TASK_ID:-}}

OUT=$OUTPUT
if [[ -n $ARRAY_KEY ]]; then
  VALUE=${ARRAY_VALUES[$TASK]}
  OUT=$OUTPUT/$ARRAY_KEY=$VALUE
  SETS+=(--set "$ARRAY_KEY=$VALUE")
fi
mkdir -p "$OUT"

# Continue the folder's run if it has a checkpoint; a later link without one (its predecessor
# was stopped before the first checkpoint) starts again, replacing the partial outputs.
ARGS=()
if compgen -G "$OUT/checkpoint-*.h5" >/dev/null; then
  ARGS=(--restart latest)
elif ((LINK > 1 || OVERWRITE == 1)); then
  ARGS=(--overwrite)
fi

echo "pardem.sbatch: job ${SLURM_JOB_ID:-?} link $LINK${TASK:+ task $TASK} on $(hostname -s), ${SLURM_NTASKS:-@RANKS@} ranks, $(date -u +%FT%TZ): ${ARGS[*]:-fresh run} into $OUT"
forwarded=0
trap 'forwarded=1; echo "pardem.sbatch: USR1 (time limit near): forwarding it to mpirun $PID"; kill -USR1 $PID' USR1
mpirun -np @RANKS@ "$BINARY" "$JOB" --output "$OUT" "${SETS[@]}" "${ARGS[@]}" &
PID=$!
wait $PID
STATUS=$?
# The trap interrupts wait (status 128 + 10): wait again, for mpirun's own exit status.
while ((STATUS > 128 && forwarded == 1)); do
  forwarded=0
  wait $PID
  STATUS=$?
done
echo "pardem.sbatch: pardem-mpi exited with status $STATUS at $(date -u +%FT%TZ)"

case $STATUS in
  0)
    echo "pardem.sbatch: done"
    exit 0
    ;;
  75)
    if ((LINKS == 0 && LINK < 100 || LINK < LINKS)); then
      next=$(sbatch --parsable --dependency=afterany:$SLURM_JOB_ID --export=ALL,PARDEM_LINK=$((LINK + 1)),PARDEM_TASK=$TASK \
        --output="@LOGS@/slurm-%j.out" "$SCRIPT")
      echo "pardem.sbatch: checkpoint written; link $((LINK + 1)) submitted as job $next (afterany:$SLURM_JOB_ID)"
    else
      echo "pardem.sbatch: checkpoint written; the chain's $LINK links are used up: continue with tools/pardem-submit --resume"
    fi
    exit 75
    ;;
  *)
    echo "pardem.sbatch: stopped with status $STATUS: nothing more submitted; logs and outputs kept in $OUT (continue with tools/pardem-submit --resume once the cause is fixed)"
    exit "$STATUS"
    ;;
esac
