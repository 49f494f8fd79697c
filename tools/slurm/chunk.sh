#!/usr/bin/env bash
# One `furrow batch` process as a Slurm batch job: the setup job (--setup) or one task of the
# chunks' job array (furrow takes its chunk from SLURM_ARRAY_TASK_ID). submit.sh submits this
# file; you seldom run it yourself.
#
#   chunk.sh FURROW MANIFEST [furrow batch options...]
#
# sbatch copies this script into Slurm's spool when the job is submitted, so it runs from there:
# it must not look for anything next to itself ($0 is the spool's copy). Everything it needs
# comes in its arguments, with absolute paths.
#
# Its exit code is furrow's (0 done, 3 bad input, 4 device, 5 output, 6 cancelled): that is what
# `scontrol show job` reports as ExitCode=CODE:0, and what check.sh tells apart.
set -euo pipefail

if [ $# -lt 2 ]; then
  echo "usage: chunk.sh FURROW MANIFEST [furrow batch options...]" >&2
  exit 2
fi
furrow=$1
shift

# Who and where, first in the log: a resubmitted or requeued task is recognised by these lines
# (the test reads SLURM_ARRAY_TASK_ID=N). SLURM_RESTART_COUNT counts Slurm's own requeues (node
# failure, preemption).
echo "chunk.sh: job ${SLURM_JOB_ID:-none} (array job ${SLURM_ARRAY_JOB_ID:-none}), SLURM_ARRAY_TASK_ID=${SLURM_ARRAY_TASK_ID:-none}, restart ${SLURM_RESTART_COUNT:-0}, on $(hostname -s 2>/dev/null || uname -n) at $(date '+%F %T')"
echo "chunk.sh: GPUs: ${CUDA_VISIBLE_DEVICES:-${GPU_DEVICE_ORDINAL:-none assigned}}; CPUs: ${SLURM_CPUS_PER_TASK:-not set}"

args=("$@")
# furrow's threads default to all of the machine's cores; on a shared node that would oversubscribe
# the CPUs Slurm gave this task. So --cpus-per-task becomes --threads, unless given already.
if [ -n "${SLURM_CPUS_PER_TASK:-}" ]; then
  have_threads=0
  for a in "${args[@]}"; do
    case "$a" in --threads | --threads=*) have_threads=1 ;; esac
  done
  [ "$have_threads" -eq 1 ] || args+=(--threads "$SLURM_CPUS_PER_TASK")
fi
echo "chunk.sh: $furrow batch ${args[*]}"

# furrow runs as a child rather than by exec so that its exit code reaches the log. Slurm's
# SIGTERM (time limit, scancel, preemption) reaches furrow directly too, but a shell without a
# trap would die at once, and slurmstepd would then SIGKILL furrow in the middle of a frame: the
# trap keeps this shell alive (and forwards the signal, for `scancel --batch`), so that furrow
# ends its frame in hand and exits 6 (cancelled), which is worth a retry.
start=$SECONDS
"$furrow" batch "${args[@]}" &
pid=$!
signalled=0
trap 'signalled=1; kill -TERM "$pid" 2>/dev/null || true' TERM INT
rc=0
wait "$pid" || rc=$?
# A trapped signal interrupts `wait` (status 128+15); wait again for furrow's own exit code
# (bash keeps it even once furrow is gone).
while [ "$signalled" -eq 1 ]; do
  signalled=0
  rc=0
  wait "$pid" || rc=$?
done
case "$rc" in
  0) what="done" ;;
  3) what="bad input: a resubmission will fail the same way; fix the manifest or job first" ;;
  4) what="device failure: worth a resubmission (check.sh --resubmit)" ;;
  5) what="output failure: worth a resubmission once the disk is fine" ;;
  6) what="cancelled (SIGTERM: time limit or preemption): worth a resubmission; finished frames are kept" ;;
  *) what="failed" ;;
esac
echo "chunk.sh: furrow exited $rc after $((SECONDS - start)) s ($what) at $(date '+%F %T')"
exit "$rc"
