#!/usr/bin/env bash
# Which chunks of a furrow batch are not complete yet, from the frames' records (furrow batch
# MANIFEST --status), and, given the array job, how each of its tasks ended; with --resubmit,
# submits exactly the incomplete chunks again (submit.sh --array-indices LIST, no setup job).
#
#   tools/slurm/check.sh MANIFEST --chunks N [options] [--resubmit [submit.sh options]]
#                        [-- furrow batch options, e.g. -d gpu]
#
# Options:
#   --chunks N        the chunk count the batch was submitted with (required: chunk I of 4 and
#                     chunk I of 5 are different frames)
#   --furrow PATH     the furrow executable (default $FURROW_BIN, else `furrow` on PATH)
#   --job ID          the array job: print each task's state and exit code (scontrol; Slurm
#                     forgets a finished job after MinJobAge), and never resubmit a chunk whose
#                     task exited 3 (bad input: it would fail the same way)
#   --setup-job ID    the setup job: when it failed for good (exit 3), nothing is resubmitted;
#                     when it failed otherwise, the resubmission makes the setup again first
#   --tools DIR       where submit.sh is (default this script's folder; the checker job that
#                     submit.sh --check submits runs from Slurm's spool and is told)
#   --resubmit ...    resubmit the incomplete chunks; the arguments after it (up to --) go to
#                     submit.sh, e.g. --partition gpu --gpus 1 --time 1:00:00 --logs DIR
#
# Prints furrow's status, then lines a script reads: incomplete=LIST (empty when complete),
# permanent=LIST (the tasks that exited 3), running=LIST (tasks not ended yet: too early to
# check), and with --resubmit submit.sh's lines (array_job=ID, ...).
# Exit codes: 0 every frame complete; 7 incomplete (also after a resubmission: the frames are not
# made yet); 2 bad usage; 3 bad input (furrow's); 1 the resubmission failed; else furrow's.
#
# The status needs no device: furrow's frame records name the settings that made each frame,
# not the device, so a login node without the chunks' GPU reads them as the chunks do.
#
# What Slurm says of a finished job without an accounting database (no sacct: "Slurm accounting
# storage is disabled"; squeue of 22.05 has no exit-code field), checked on slurm-wlm 22.05.8:
# `scontrol show job -o ARRAY` prints one line per task (one line for tasks not started yet, as
# ArrayTaskId=0-3%2), with JobState= and ExitCode=CODE:SIGNAL: exit 4 -> FAILED 4:0, exit 0 ->
# COMPLETED 0:0, scancel (furrow finishing its frame on SIGTERM, exit 6) -> CANCELLED 6:0,
# SIGKILL -> FAILED 0:9, a dependency that failed -> CANCELLED 0:0 (Reason=
# DependencyNeverSatisfied, with --kill-on-invalid-dep). Every task has a JobId of its own, and
# the LAST task keeps the array's (JobId=ArrayJobId does not mean task 0): read ArrayTaskId=.
# A finished job stays visible for MinJobAge (default 300 s): after that only the frames'
# records tell, which is why furrow's --status is the truth here and the exit codes only a hint.
set -euo pipefail

prog=check.sh
tools=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)

# Self-contained, no sourced helpers: Slurm runs this script from a copy in its spool.
usage() {
  sed -n '/^#   tools\/slurm\/check.sh/,/^# Prints/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//' >&2
  exit 2
}
die() {
  echo "$prog: $*" >&2
  exit 2
}

manifest=
chunks=
furrow=${FURROW_BIN:-}
job=
setup_job=
resubmit=0
submit_args=()
extra=()

need_value() {
  if [[ $1 == *=* ]]; then
    val=${1#*=}
    shift_by=1
  else
    [ $# -ge 2 ] || die "$1 needs a value"
    val=$2
    shift_by=2
  fi
}

while [ $# -gt 0 ]; do
  shift_by=1
  if [ "$resubmit" -eq 1 ] && [ "$1" != -- ]; then
    submit_args+=("$1")
    shift
    continue
  fi
  case "$1" in
    -h | --help) usage ;;
    --) shift; extra=("$@"); break ;;
    --chunks | --chunks=*) need_value "$@"; chunks=$val ;;
    --furrow | --furrow=*) need_value "$@"; furrow=$val ;;
    --job | --job=*) need_value "$@"; job=$val ;;
    --setup-job | --setup-job=*) need_value "$@"; setup_job=$val ;;
    --tools | --tools=*) need_value "$@"; tools=$val ;;
    --resubmit) resubmit=1 ;;
    -*) die "unknown option $1 (--help lists them)" ;;
    *)
      [ -z "$manifest" ] || die "one manifest only (and $1?)"
      manifest=$1 ;;
  esac
  shift "$shift_by"
done
[ -n "$manifest" ] || usage
[ -f "$manifest" ] || die "no such manifest: $manifest"
if ! [[ $chunks =~ ^[0-9]+$ ]] || [ "$((10#$chunks))" -lt 1 ]; then
  die "--chunks N is required (the count the batch was submitted with), a whole number from 1"
fi
chunks=$((10#$chunks))
[ -n "$furrow" ] || furrow=furrow
if [[ $furrow != */* ]]; then
  found=$(command -v "$furrow" 2>/dev/null) || die "'$furrow' is not on PATH: give --furrow PATH (or FURROW_BIN)"
  furrow=$found
fi

# --- what the frames' records say (the truth: a task's exit code says nothing of frames that a
# later run made, or of records damaged since).
rc=0
status=$("$furrow" batch "$manifest" --status --chunks "$chunks" "${extra[@]}") || rc=$?
[ -z "$status" ] || echo "$status"
if [ "$rc" -ne 0 ] && [ "$rc" -ne 7 ]; then
  echo "$prog: furrow batch --status failed (exit $rc)" >&2
  exit "$rc"
fi
line=$(grep '^incomplete chunks: ' <<<"$status" | tail -n 1) ||
  { echo "$prog: furrow batch --status printed no 'incomplete chunks:' line" >&2; exit 1; }
incomplete=${line#incomplete chunks: }
[ "$incomplete" != none ] || incomplete=
if [ "$rc" -eq 0 ] && [ -n "$incomplete" ]; then
  echo "$prog: furrow says complete (exit 0) but lists incomplete chunks '$incomplete'" >&2
  exit 1
fi

# --- how the array's tasks ended, while Slurm still knows (scontrol: no accounting needed).
# "a,b-c%K" -> one index a line.
expand() {
  local part lo hi i
  local -a parts
  IFS=, read -ra parts <<<"${1%\%*}"
  for part in "${parts[@]}"; do
    lo=${part%-*} hi=${part#*-}
    for ((i = lo; i <= hi; i++)); do echo "$i"; done
  done
}
permanent=
running=
setup_failed=0
if [ -n "$setup_job" ]; then
  if sline=$(scontrol show job -o "$setup_job" 2>/dev/null) && [ -n "$sline" ]; then
    sstate=$(sed -n 's/.* JobState=\([A-Z_]*\).*/\1/p' <<<"$sline")
    scode=$(sed -n 's/.* ExitCode=\([0-9]*\):.*/\1/p' <<<"$sline")
    echo "setup job $setup_job: $sstate, exit code ${scode:-?}"
    case "$sstate" in
      COMPLETED) ;;
      PENDING | RUNNING | CONFIGURING | COMPLETING | REQUEUED | RESIZING | SUSPENDED) running=setup ;;
      *) if [ "${scode:-}" = 3 ]; then setup_failed=3; else setup_failed=1; fi ;;
    esac
  else
    echo "$prog: Slurm no longer knows the setup job $setup_job (MinJobAge passed?)" >&2
  fi
fi
if [ -n "$job" ]; then
  if lines=$(scontrol show job -o "$job" 2>/dev/null) && [ -n "$lines" ]; then
    while IFS= read -r l; do
      [[ $l =~ \ ArrayTaskId=([0-9,%-]+) ]] || continue
      ids=${BASH_REMATCH[1]}
      state=$(sed -n 's/.* JobState=\([A-Z_]*\).*/\1/p' <<<"$l")
      code=$(sed -n 's/.* ExitCode=\([0-9]*:[0-9]*\).*/\1/p' <<<"$l")
      for i in $(expand "$ids"); do
        echo "task ${job}_$i: $state, ExitCode=$code"
        case "$state" in
          PENDING | RUNNING | CONFIGURING | COMPLETING | REQUEUED | RESIZING | SUSPENDED)
            running+="${running:+,}$i" ;;
        esac
        [ "${code%%:*}" != 3 ] || permanent+="${permanent:+,}$i"
      done
    done <<<"$lines"
  else
    echo "$prog: Slurm no longer knows job $job (MinJobAge passed?): no exit codes" >&2
  fi
fi
echo "incomplete=$incomplete"
echo "permanent=$permanent"
echo "running=$running"
if [ -z "$incomplete" ]; then
  echo "$prog: every frame of every take is complete"
  exit 0
fi
echo "$prog: incomplete chunks (array indices): $incomplete"
[ -z "$running" ] || echo "$prog: warning: not ended yet: $running (too early to say)" >&2
[ -z "$permanent" ] || echo "$prog: exited 3 (bad input; not worth a resubmission): $permanent" >&2
[ "$resubmit" -eq 1 ] || exit 7

# --- the resubmission: the incomplete chunks, less those that failed for good.
if [ "$setup_failed" -eq 3 ]; then
  echo "$prog: the setup job failed with bad input (exit 3): nothing resubmitted; fix the manifest or jobs" >&2
  exit 7
fi
if [ -n "$running" ]; then
  echo "$prog: tasks are still running or pending ($running): nothing resubmitted" >&2
  exit 7
fi
again=
IFS=, read -ra inc <<<"$incomplete"
for i in "${inc[@]}"; do
  [[ ,$permanent, == *,$i,* ]] || again+="${again:+,}$i"
done
if [ -z "$again" ]; then
  echo "$prog: nothing worth resubmitting" >&2
  exit 7
fi
setup_opt=()
[ "$setup_failed" -eq 0 ] || setup_opt=(--setup)
echo "$prog: resubmitting chunks $again"
"$tools/submit.sh" "$manifest" --chunks "$chunks" --furrow "$furrow" --array-indices "$again" \
  "${setup_opt[@]}" "${submit_args[@]}" -- "${extra[@]}" || {
  echo "$prog: the resubmission failed" >&2
  exit 1
}
exit 7
