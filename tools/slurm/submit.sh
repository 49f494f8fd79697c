#!/usr/bin/env bash
# Submits a furrow batch (furrow batch MANIFEST, docs/jobs.md "Batches") to Slurm:
#
#   1. a setup job, `furrow batch MANIFEST --setup`: every take's setup made once, into the
#      setup cache (takes with the same examples and target share one);
#   2. ONE job array of N tasks, after the setup succeeded (afterok), task I making chunk I of N
#      (`furrow batch MANIFEST --chunks N`; furrow reads the chunk from SLURM_ARRAY_TASK_ID);
#   3. with --check, a checker job after the whole array, whatever its tasks' fate (afterany),
#      running check.sh: which chunks are incomplete, and each task's exit code.
#
#   tools/slurm/submit.sh MANIFEST [options] [-- furrow batch options, e.g. -d gpu]
#
# Options:
#   --chunks N            chunks (array tasks); default the manifest's "chunks", else 1
#   --throttle K          at most K tasks at once (--array=...%K)
#   --furrow PATH         the furrow executable (default $FURROW_BIN, else `furrow` on PATH)
#   --logs DIR            the jobs' logs (default slurm-logs next to the manifest):
#                         setup.JOBID.log, chunk.ARRAYJOB_TASK.log, check.JOBID.log
#   --partition P, --time T, --mem M, --cpus-per-task C   passed to sbatch (every job)
#   --gpus G              request G GPUs for the setup and each task (--gres=gpu:G); none unless
#                         asked
#   --sbatch ARG          any other sbatch option, for every job (repeatable): --sbatch=--account=x
#   --name NAME           job names' prefix (default the manifest's file name)
#   --array-indices LIST  only these array indices, e.g. 2,5 or 0-3 (a resubmission: the chunks
#                         check.sh found incomplete); no setup job then, unless --setup
#   --setup               a setup job even with --array-indices
#   --no-setup            no setup job (its cache is filled already); the array starts at once
#   --check               and the checker job (check.sh --job ARRAY)
#   --retries R           with --check: the checker resubmits the incomplete chunks (less those
#                         that exited 3), with a checker of its own, up to R times (default 0:
#                         the checker only reports)
#   --no-precheck         do not run `furrow batch MANIFEST --status` here before submitting
#   --dry-run             print the sbatch commands instead of running them
#
# Prints, on stdout, lines a script reads: setup_job=ID (when submitted), array_job=ID,
# check_job=ID (with --check), chunks=N, indices=LIST, logs=DIR. Everything else goes to stderr.
# Exit codes: 0 submitted; 2 bad usage; 3 the manifest is bad input (furrow batch --status said
# so, here, before anything was submitted; --no-precheck skips that); 1 sbatch failed (whatever
# this run had submitted is cancelled again).
#
# Why it is built as it is:
#  - The chunks of one batch are ONE job array, not N jobs: one id to wait on, to depend on and to
#    scancel, and a throttle (%K) that keeps a batch from taking the whole cluster.
#  - afterok on the setup, with --kill-on-invalid-dep=yes: when the setup fails (bad input, say),
#    the array is cancelled at once rather than pending forever (DependencyNeverSatisfied), and
#    the checker (afterany) still runs and says so.
#  - --requeue: Slurm runs a task again after a node failure (or preemption). That is safe because
#    furrow's frames are resumable: a rerun keeps every frame whose record is complete.
#    --open-mode=append keeps the first attempt's lines in the log of a requeued task.
#  - A task that fails (exit 4 device, 5 output, 6 cancelled by a time limit) is not retried by
#    Slurm: check.sh lists the incomplete chunks and `check.sh ... --resubmit` submits exactly
#    those indices again (a new, smaller array, --array-indices, no setup). Bad input (3) is
#    never worth that.
#  - Everything is given to the jobs with absolute paths: a job's node resolves nothing relative
#    to this shell's directory, and sbatch copies the job script (chunk.sh) into its spool.
#  - The checker gets the same resources and furrow options as the chunks. furrow's --status
#    itself needs no device (the frames' records do not name one), but the same furrow and
#    manifest paths must resolve there.
set -euo pipefail

prog=submit.sh
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)

usage() {
  sed -n '/^#   tools\/slurm\/submit.sh/,/^# Prints/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//' >&2
  exit 2
}
die() {
  echo "$prog: $*" >&2
  exit 2
}
is_count() { [[ $1 =~ ^[0-9]+$ ]] && [ "$((10#$1))" -ge 1 ]; }

manifest=
chunks=
throttle=
furrow=${FURROW_BIN:-}
logs=
name=
indices=
want_setup=
want_check=0
retries=0
precheck=1
dry_run=0
res=()    # sbatch options for every job: resources, partition, time, ...
extra=()  # furrow batch options for every job (after --)

# "--opt VALUE" and "--opt=VALUE" both: sets $val and shifts the caller's arguments by $shift_by.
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
  case "$1" in
    -h | --help) usage ;;
    --) shift; extra=("$@"); break ;;
    --chunks | --chunks=*) need_value "$@"; chunks=$val ;;
    --throttle | --throttle=*) need_value "$@"; throttle=$val ;;
    --furrow | --furrow=*) need_value "$@"; furrow=$val ;;
    --logs | --logs=*) need_value "$@"; logs=$val ;;
    --name | --name=*) need_value "$@"; name=$val ;;
    --partition | --partition=*) need_value "$@"; res+=("--partition=$val") ;;
    --time | --time=*) need_value "$@"; res+=("--time=$val") ;;
    --mem | --mem=*) need_value "$@"; res+=("--mem=$val") ;;
    --cpus-per-task | --cpus-per-task=*)
      need_value "$@"
      is_count "$val" || die "--cpus-per-task $val: expected a whole number from 1"
      res+=("--cpus-per-task=$val") ;;
    --gpus | --gpus=*)
      need_value "$@"
      is_count "$val" || die "--gpus $val: expected a whole number from 1"
      # --gres rather than --gpus-per-task: it works on every Slurm with GPUs configured as gres
      # (--gpus-per-task needs select/cons_tres), and one task a job is all we run.
      res+=("--gres=gpu:$val") ;;
    --sbatch | --sbatch=*) need_value "$@"; res+=("$val") ;;
    --array-indices | --array-indices=*) need_value "$@"; indices=$val ;;
    --setup) want_setup=1 ;;
    --no-setup) want_setup=0 ;;
    --check) want_check=1 ;;
    --retries | --retries=*)
      need_value "$@"
      [[ $val =~ ^[0-9]+$ ]] || die "--retries $val: expected a whole number"
      retries=$((10#$val)) ;;
    --no-precheck) precheck=0 ;;
    --dry-run) dry_run=1 ;;
    -*) die "unknown option $1 (--help lists them)" ;;
    *)
      [ -z "$manifest" ] || die "one manifest only (and $1?)"
      manifest=$1 ;;
  esac
  shift "$shift_by"
done
[ -n "$manifest" ] || usage
[ -f "$manifest" ] || die "no such manifest: $manifest"
# Absolute: the jobs run wherever Slurm puts them (the manifest's own paths are relative to it,
# so its folder is all that matters).
manifest="$(cd "$(dirname "$manifest")" && pwd -P)/$(basename "$manifest")"

# The executable, as an absolute path found here: the node need not have this shell's PATH.
[ -n "$furrow" ] || furrow=furrow
if [[ $furrow != */* ]]; then
  found=$(command -v "$furrow" 2>/dev/null) || die "'$furrow' is not on PATH: give --furrow PATH (or FURROW_BIN)"
  furrow=$found
fi
if [ ! -f "$furrow" ] || [ ! -x "$furrow" ]; then die "not an executable: $furrow"; fi
furrow="$(cd "$(dirname "$furrow")" && pwd -P)/$(basename "$furrow")"

# The chunk count: the tasks must agree with --status's and check.sh's, so it is fixed here and
# passed to every job explicitly (the manifest's "chunks" is read only as the default).
if [ -z "$chunks" ]; then
  if command -v jq >/dev/null 2>&1; then
    chunks=$(jq -r 'if (.chunks | type) == "number" then .chunks else 1 end' "$manifest") ||
      die "cannot read $manifest as JSON"
  elif command -v python3 >/dev/null 2>&1; then
    chunks=$(python3 -c 'import json,sys; c=json.load(open(sys.argv[1])).get("chunks"); print(c if isinstance(c,int) else 1)' "$manifest") ||
      die "cannot read $manifest as JSON"
  else
    die "neither jq nor python3 here to read the manifest's \"chunks\": give --chunks N"
  fi
fi
is_count "$chunks" || die "--chunks $chunks: expected a whole number from 1"
chunks=$((10#$chunks))
if [ -n "$throttle" ]; then is_count "$throttle" || die "--throttle $throttle: expected a whole number from 1"; fi

# The array's indices: all chunks, or those asked for (each below N: a task beyond would fail as
# bad usage, after queueing).
if [ -z "$indices" ]; then
  indices="0-$((chunks - 1))"
  [ -n "$want_setup" ] || want_setup=1
else
  [[ $indices =~ ^[0-9]+(-[0-9]+)?(,[0-9]+(-[0-9]+)?)*$ ]] ||
    die "--array-indices $indices: expected a list like 2,5 or 0-3,7"
  IFS=, read -ra parts <<<"$indices"
  for p in "${parts[@]}"; do
    lo=$((10#${p%-*})) hi=$((10#${p#*-}))
    [ "$lo" -le "$hi" ] || die "--array-indices: $p is an empty range"
    [ "$hi" -lt "$chunks" ] || die "--array-indices: $p is beyond the chunks 0-$((chunks - 1))"
  done
  # A resubmission: the setup cache is filled already.
  [ -n "$want_setup" ] || want_setup=0
fi
array_spec=$indices
[ -z "$throttle" ] || array_spec+="%$throttle"

[ -n "$name" ] || name=$(basename "$manifest" .json)
[ -n "$logs" ] || logs="$(dirname "$manifest")/slurm-logs"
# Slurm does not make a log's folder: a missing one loses the log (and, on some versions, fails
# the job without a word).
mkdir -p "$logs"
logs=$(cd "$logs" && pwd -P)

# Bad input fails every job the same way, after the queue's wait: find it here, in a fraction of
# a second (furrow reads the manifest and every job it names). Only exit 3 refuses: anything
# else may be this machine's business rather than the nodes' (a login node without the GPU that
# `-d gpu` asks for makes furrow exit 2; without any OpenCL device, 4), so it only warns.
if [ "$precheck" -eq 1 ]; then
  status_rc=0
  status_out=$("$furrow" batch "$manifest" --status --chunks "$chunks" "${extra[@]}" 2>&1) || status_rc=$?
  case "$status_rc" in
    0) echo "$prog: every frame is complete already (furrow batch --status); submitting anyway" >&2 ;;
    7) ;;
    3)
      echo "$status_out" >&2
      echo "$prog: furrow refuses the manifest as bad input (exit 3): nothing submitted" >&2
      exit 3 ;;
    *)
      echo "$status_out" | tail -n 5 >&2
      echo "$prog: warning: furrow batch --status exited $status_rc here; submitting anyway (if" \
        "the furrow options after -- are wrong, every job will fail the same way)" >&2 ;;
  esac
fi

# The jobs inherit this shell's environment (sbatch's default --export=ALL). An array task's
# variables, if this runs inside one (a checker resubmitting), must not leak into the new jobs.
unset SLURM_ARRAY_TASK_ID SLURM_ARRAY_JOB_ID SLURM_ARRAY_TASK_COUNT SLURM_ARRAY_TASK_MIN \
  SLURM_ARRAY_TASK_MAX SLURM_ARRAY_TASK_STEP

submitted=()
# On a failure half-way, the jobs already queued would run (or pend forever) without the rest.
cancel_submitted() {
  if [ ${#submitted[@]} -gt 0 ]; then
    echo "$prog: cancelling what was submitted: ${submitted[*]}" >&2
    scancel "${submitted[@]}" 2>/dev/null || true
  fi
}
on_exit() {
  local rc=$?
  [ "$rc" -eq 0 ] || cancel_submitted
}
trap on_exit EXIT

# sbatch ARGS...: the job id (--parsable prints "ID" or "ID;CLUSTER").
submit() {
  local out
  if [ "$dry_run" -eq 1 ]; then
    printf '%q ' sbatch "$@" >&2
    echo >&2
    echo "DRYRUN$((${#submitted[@]} + 1))"
    return 0
  fi
  out=$(sbatch --parsable "$@" </dev/null) || { echo "$prog: sbatch failed: sbatch $*" >&2; exit 1; }
  out=${out%%;*}
  [[ $out =~ ^[0-9]+$ ]] || { echo "$prog: sbatch printed no job id: $out" >&2; exit 1; }
  echo "$out"
}

common=(--open-mode=append "${res[@]}")
setup_job=
if [ "$want_setup" -eq 1 ]; then
  setup_job=$(submit "${common[@]}" --job-name="$name.setup" --requeue \
    --output="$logs/setup.%j.log" \
    "$here/chunk.sh" "$furrow" "$manifest" --setup "${extra[@]}")
  submitted+=("$setup_job")
  echo "setup_job=$setup_job"
fi

dep=()
[ -z "$setup_job" ] || dep=(--dependency="afterok:$setup_job" --kill-on-invalid-dep=yes)
array_job=$(submit "${common[@]}" "${dep[@]}" --job-name="$name.chunk" --requeue \
  --array="$array_spec" --output="$logs/chunk.%A_%a.log" \
  "$here/chunk.sh" "$furrow" "$manifest" --chunks "$chunks" "${extra[@]}")
submitted+=("$array_job")
echo "array_job=$array_job"

if [ "$want_check" -eq 1 ]; then
  # check.sh runs from Slurm's spool too: it is told where submit.sh is, for a resubmission.
  check_args=(--chunks "$chunks" --job "$array_job" --furrow "$furrow" --tools "$here")
  [ -z "$setup_job" ] || check_args+=(--setup-job "$setup_job")
  if [ "$retries" -gt 0 ]; then
    # The resubmission as this one: same logs, names, throttle and sbatch options, and a
    # checker with one retry fewer.
    check_args+=(--resubmit --logs "$logs" --name "$name" --check --retries "$((retries - 1))")
    [ -z "$throttle" ] || check_args+=(--throttle "$throttle")
    for r in "${res[@]}"; do check_args+=("--sbatch=$r"); done
  fi
  check_job=$(submit "${common[@]}" --job-name="$name.check" \
    --dependency="afterany:$array_job" --output="$logs/check.%j.log" \
    "$here/check.sh" "$manifest" "${check_args[@]}" -- "${extra[@]}")
  submitted+=("$check_job")
  echo "check_job=$check_job"
fi
echo "chunks=$chunks"
echo "indices=$indices"
echo "logs=$logs"
echo "$prog: submitted ${submitted[*]} for $manifest ($chunks chunk(s), indices $array_spec); logs in $logs" >&2
