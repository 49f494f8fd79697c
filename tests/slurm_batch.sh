#!/usr/bin/env bash
# ctest slurm.batch: a furrow batch through a real, throw-away Slurm (tools/slurm/local_slurm.sh)
# with tools/slurm/submit.sh and check.sh, end to end:
#
#   three small takes on Jerry (a and b share examples and target, so one setup; c has its own
#   target smoothing), 4 chunks; the setup job, then the array (throttled to 2) and the checker;
#   chunk 2 fails on its first attempt with a device failure (FURROW_FAULTS=launch:1, injected by
#   a furrow wrapper); check.sh must find exactly chunk 2 incomplete, Slurm must say its task
#   exited 4; check.sh --resubmit submits index 2 alone; then every frame of every take must
#   exist exactly once with its record, weights.csv whole, the setup made once and shared.
#
#   tests/slurm_batch.sh SRC_DIR FURROW_EXE
#
# Exit codes: 0 PASS; 1 FAIL; 77 SKIPPED (no Slurm or munge here, Slurm cannot start, or Jerry's
# data is absent: said loudly, never a silent pass); 2 bad usage.
# Knobs: SLURM_BATCH_TEST_WAIT (seconds to wait for each round of jobs, default 150),
# SLURM_BATCH_TEST_KEEP=1 (keep the temporary folder; it is always kept on a failure).
#
# local_slurm.sh was tried on Debian 12 (slurm-wlm 22.05.8, munge 0.5.15), as root and as a
# non-root user: sbatch, job arrays with a throttle, afterok/afterany dependencies, requeue,
# srun and sbatch --wait all work on its one node. Not verified there: a --time limit reached
# (TIMEOUT; 1 minute at least, too long for a test) and GPUs (none; --gpus is only passed on).
# Jobs start about 1 s after they become eligible (batch_sched_delay=0, sched_interval=2).
# Harmless noise in its logs: "mpi/pmix_v4 ... can not load PMIx library", "Could not open job
# state file", "Node reconfigured socket/core boundaries", munged's "Unauthorized credential for
# client UID=0". After its stop, the daemons can show as zombies (Z) for a few seconds until the
# container's init reaps them.
set -euo pipefail
trap 'exit 143' TERM
trap 'exit 130' INT
trap 'exit 129' HUP

if [ $# -ne 2 ]; then
  echo "usage: tests/slurm_batch.sh SRC_DIR FURROW_EXE" >&2
  exit 2
fi
src=$(cd "$1" && pwd -P)
furrow=$(cd "$(dirname "$2")" && pwd -P)/$(basename "$2")
tools=$src/tools/slurm
data=$src/../shared/data
wait_s=${SLURM_BATCH_TEST_WAIT:-150}
t0=$SECONDS

skip() {
  echo "SKIPPED: $*"
  exit 77
}
[ -x "$furrow" ] || { echo "FAIL: not an executable: $furrow"; exit 1; }
# examples/jerry.json names Jerry's meshes as ../../shared/data/jerry (from examples/).
[ -f "$data/jerry/bs_rest.obj" ] || skip "Jerry's data is not at $data/jerry"
for tool in sbatch scontrol squeue scancel; do
  command -v "$tool" >/dev/null 2>&1 || skip "$tool not found (Debian: apt-get install slurm-wlm munge)"
done

# Nothing of an enclosing Slurm job (CI that runs under Slurm) or of the caller's sbatch defaults
# (SBATCH_PARTITION, ...) may reach this cluster's jobs; nor a fault injection of the caller's.
while IFS= read -r v; do
  case "$v" in SLURM_* | SBATCH_* | SALLOC_* | SRUN_*) unset "$v" ;; esac
done < <(compgen -e)
unset FURROW_FAULTS FURROW_BIN

# Short: munged's socket path is at most 108 bytes and local_slurm.sh refuses a DIR of 80
# characters or more; a CI's TMPDIR can be long.
base=${TMPDIR:-/tmp}
if [ ${#base} -gt 40 ] || [ ! -d "$base" ] || [ ! -w "$base" ]; then base=/tmp; fi
tmp=$(mktemp -d "$base/fsb.XXXXXX")
sdir=$tmp/s
logs=$tmp/logs
started=0
result=FAIL
t_start=0 t_first=0 t_second=0

on_exit() {
  local rc=$?
  if [ "$started" -eq 1 ]; then
    # local_slurm.sh stop ends the daemons it started by their pid files (and whatever is left
    # of this DIR's cluster by what it holds), never by name.
    "$tools/local_slurm.sh" stop "$sdir" || echo "warning: local_slurm.sh stop $sdir failed" >&2
  fi
  echo "timings: Slurm start ${t_start} s, first round (setup, array, checker) ${t_first} s, resubmission ${t_second} s, total $((SECONDS - t0)) s"
  if [ "$result" = PASS ] && [ "${SLURM_BATCH_TEST_KEEP:-0}" != 1 ]; then
    rm -rf "$tmp"
  elif [ "$rc" -ne 77 ]; then
    echo "kept for a look: $tmp"
  else
    rm -rf "$tmp"
  fi
}
trap on_exit EXIT

fail() {
  echo "FAIL: $*"
  if [ -n "${SLURM_CONF:-}" ]; then
    echo "----- squeue -t all; scontrol show job -o"
    timeout 10 squeue -t all 2>&1 || true
    timeout 10 scontrol show job -o 2>&1 | grep -o 'JobId=[0-9]* \|ArrayTaskId=[^ ]*\|JobName=[^ ]*\|JobState=[^ ]*\|Reason=[^ ]*\| ExitCode=[^ ]*' |
      paste -s -d' ' | sed 's/JobId=/\nJobId=/g' || true
  fi
  for f in "$logs"/*.log; do
    [ -f "$f" ] || continue
    echo "----- last lines of $f"
    tail -n 12 "$f"
  done
  exit 1
}

# --- Slurm
cd "$tmp" # jobs without an --output (none here) would write slurm-ID.out into the cwd
s=$SECONDS
rc=0
"$tools/local_slurm.sh" start "$sdir" >"$tmp/local_slurm.txt" 2>&1 || rc=$?
t_start=$((SECONDS - s))
if [ "$rc" -eq 77 ]; then
  tail -n 40 "$tmp/local_slurm.txt"
  skip "Slurm cannot start here (local_slurm.sh exited 77; its reasons above)"
fi
started=1
if [ "$rc" -ne 0 ]; then
  cat "$tmp/local_slurm.txt"
  fail "local_slurm.sh start exited $rc"
fi
# shellcheck source=/dev/null
source "$sdir/env.sh"

# --- the batch: 13 frames in 4 chunks (0: a 1-3, 1: a 4-6, 2: b 7-9, 3: b 10 and c 11-13)
mkdir -p "$tmp/batch"
manifest=$tmp/batch/takes.json
cat >"$manifest" <<JSON
{
  "cache": {"folder": "cache"},
  "chunks": 4,
  "defaults": {"maps": {"size": 128, "sigmas": [1, 3, 9]}, "output": {"previews": false}},
  "takes": [
    {"name": "a", "job": "$src/examples/jerry.json", "frames": "1-6", "output": {"folder": "out/a"}},
    {"name": "b", "job": "$src/examples/jerry.json", "frames": "7-10", "output": {"folder": "out/b"}},
    {"name": "c", "job": "$src/examples/jerry.json", "frames": "11-13",
     "target": {"smooth": {"iterations": 5}}, "output": {"folder": "out/c"}}
  ]
}
JSON
declare -A first=([a]=1 [b]=7 [c]=11) last=([a]=6 [b]=10 [c]=13)

# The furrow the jobs run: chunk 2 fails its first attempt with a device failure (the first
# OpenCL launch fails, furrow exits 4). mkdir is atomic: exactly one attempt gets the fault.
wrapper=$tmp/furrow-wrapper
cat >"$wrapper" <<EOF
#!/usr/bin/env bash
if [ "\${SLURM_ARRAY_TASK_ID:-}" = 2 ] && mkdir "$tmp/fault-injected" 2>/dev/null; then
  echo "furrow-wrapper: FURROW_FAULTS=launch:1 for this attempt of chunk 2" >&2
  export FURROW_FAULTS=launch:1
fi
exec "$furrow" "\$@"
EOF
chmod +x "$wrapper"
export FURROW_BIN=$wrapper

final_states='COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED'
# Until every record of every job given (an array: one a task) is in a final state; a requeued
# task goes back to pending and is waited for.
wait_jobs() {
  local deadline=$((SECONDS + wait_s)) id out busy
  while :; do
    busy=
    for id in "$@"; do
      out=$(timeout 10 scontrol show job -o "$id" 2>/dev/null) || { busy+=" $id(unknown)"; continue; }
      if grep -o ' JobState=[A-Z_]*' <<<"$out" | grep -qvxE " JobState=($final_states)"; then
        busy+=" $id"
      fi
    done
    [ -n "$busy" ] || return 0
    [ "$SECONDS" -lt "$deadline" ] || fail "jobs not ended after ${wait_s} s:$busy"
    sleep 0.5
  done
}
# "STATE CODE:SIGNAL" of job $1 (a single job, or ARRAY_TASK); "unknown" when scontrol has no
# single record of it. (No fail here: it runs in $(...), where an exit would lose the message.)
job_end() {
  local out
  out=$(timeout 10 scontrol show job -o "$1" 2>/dev/null) || { echo unknown; return 0; }
  [ "$(wc -l <<<"$out")" -eq 1 ] || { echo unknown; return 0; }
  echo "$(sed -n 's/.* JobState=\([A-Z_]*\) .*/\1/p' <<<"$out") $(sed -n 's/.* ExitCode=\([0-9]*:[0-9]*\).*/\1/p' <<<"$out")"
}
expect_end() {
  local got
  got=$(job_end "$1")
  [ "$got" = "$2" ] || fail "job $1 ended '$got', expected '$2'"
}
value() { sed -n "s/^$1=//p" <<<"$2" | tail -n 1; }

# --- first round: setup, array (throttled), checker
s=$SECONDS
rc=0
sub=$("$tools/submit.sh" "$manifest" --logs "$logs" --throttle 2 --cpus-per-task 1 --check 2>"$tmp/submit.err") || rc=$?
cat "$tmp/submit.err"
[ "$rc" -eq 0 ] || fail "submit.sh exited $rc"
echo "$sub"
setup_job=$(value setup_job "$sub")
array_job=$(value array_job "$sub")
check_job=$(value check_job "$sub")
[[ $setup_job =~ ^[0-9]+$ && $array_job =~ ^[0-9]+$ && $check_job =~ ^[0-9]+$ ]] ||
  fail "submit.sh printed no setup_job=, array_job= and check_job= ids"
[ "$(value chunks "$sub")" = 4 ] || fail "submit.sh did not take the manifest's 4 chunks"
info=$(scontrol show job -o "$array_job")
grep -q 'ArrayTaskThrottle=2' <<<"$info" || fail "the array is not throttled to 2: $info"
wait_jobs "$setup_job" "$array_job" "$check_job"
t_first=$((SECONDS - s))

expect_end "$setup_job" "COMPLETED 0:0"
# The order the dependencies make: every task after the setup (afterok), the checker after every
# task (afterany). Slurm's times are ISO 8601 to the second: they compare as strings.
field() { timeout 10 scontrol show job -o "$1" | sed -n "s/.* $2=\([^ ]*\).*/\1/p"; }
setup_end=$(field "$setup_job" EndTime)
check_start=$(field "$check_job" StartTime)
for i in 0 1 2 3; do
  task_start=$(field "${array_job}_$i" StartTime) task_end=$(field "${array_job}_$i" EndTime)
  [[ ! $task_start < $setup_end ]] || fail "task $i started ($task_start) before the setup ended ($setup_end)"
  [[ ! $check_start < $task_end ]] || fail "the checker started ($check_start) before task $i ended ($task_end)"
done
for i in 0 1 3; do expect_end "${array_job}_$i" "COMPLETED 0:0"; done
# The device failure, as Slurm recorded it (no accounting here: scontrol's ExitCode).
expect_end "${array_job}_2" "FAILED 4:0"
[ -d "$tmp/fault-injected" ] || fail "the wrapper never injected the fault"
grep -q 'injected by FURROW_FAULTS' "$logs/chunk.${array_job}_2.log" ||
  fail "chunk 2's log does not show the injected failure"
grep -q 'furrow exited 4 ' "$logs/chunk.${array_job}_2.log" || fail "chunk 2's log does not say furrow exited 4"
# The checker ran after the array and found chunk 2 incomplete (exit 7).
expect_end "$check_job" "FAILED 7:0"
grep -qx 'incomplete=2' "$logs/check.$check_job.log" || fail "the checker job did not find exactly chunk 2 incomplete"
grep -qx "task ${array_job}_2: FAILED, ExitCode=4:0" "$logs/check.$check_job.log" ||
  fail "the checker job did not report task 2's exit code 4"

# check.sh by hand: exactly chunk 2 (b's frames 7-9) is incomplete.
rc=0
chk=$("$tools/check.sh" "$manifest" --chunks 4 --job "$array_job" 2>&1) || rc=$?
echo "$chk"
[ "$rc" -eq 7 ] || fail "check.sh exited $rc while chunk 2 is incomplete, expected 7"
[ "$(value incomplete "$chk")" = 2 ] || fail "check.sh did not find exactly chunk 2 incomplete"
grep -qx 'take b: 1 of 4 frame(s) complete; to make: 7-9' <<<"$chk" || fail "furrow's status of take b is not '1 of 4 ...; to make: 7-9'"
grep -qx "task ${array_job}_2: FAILED, ExitCode=4:0" <<<"$chk" || fail "check.sh did not report task 2's exit code 4"

# --- second round: index 2 alone, no setup job
s=$SECONDS
rc=0
re=$("$tools/check.sh" "$manifest" --chunks 4 --job "$array_job" --resubmit --logs "$logs" --cpus-per-task 1 2>&1) || rc=$?
echo "$re"
[ "$rc" -eq 7 ] || fail "check.sh --resubmit exited $rc, expected 7 (resubmitted, not complete yet)"
[ -z "$(value setup_job "$re")" ] || fail "the resubmission submitted a setup job"
array2=$(value array_job "$re")
[[ $array2 =~ ^[0-9]+$ ]] || fail "check.sh --resubmit printed no array_job= id"
[ "$(value indices "$re")" = 2 ] || fail "the resubmission is not of index 2 alone"
wait_jobs "$array2"
t_second=$((SECONDS - s))
tasks=$(scontrol show job -o "$array2" | grep -o ' ArrayTaskId=[^ ]*' | tr -d ' ')
[ "$tasks" = ArrayTaskId=2 ] || fail "the resubmitted array's tasks are '$tasks', expected ArrayTaskId=2 alone"
expect_end "${array2}_2" "COMPLETED 0:0"
log2=$logs/chunk.${array2}_2.log
grep -q 'SLURM_ARRAY_TASK_ID=2,' "$log2" || fail "the resubmitted task's log does not say SLURM_ARRAY_TASK_ID=2"
grep -q 'chunk 2 of 4 done' "$log2" || fail "the resubmitted task did not make chunk 2 of 4"
if grep -q 'furrow-wrapper: FURROW_FAULTS' "$log2"; then fail "the fault was injected again"; fi

# --- the outputs
rc=0
st=$("$furrow" batch "$manifest" --status --chunks 4 2>&1) || rc=$?
echo "$st"
[ "$rc" -eq 0 ] || fail "furrow batch --status exited $rc after the resubmission, expected 0"
grep -qx 'incomplete chunks: none' <<<"$st" || fail "furrow batch --status still lists incomplete chunks"
grep -qx '13 of 13 frame(s) complete' <<<"$st" || fail "furrow batch --status does not count 13 of 13 frames"
for t in a b c; do
  dir=$tmp/batch/out/$t/frames
  n=$((last[$t] - first[$t] + 1))
  for pattern in 'normal.*.exr' 'normal_ts.*.exr' 'mesh.*.obj' 'frame.*.json'; do
    got=$(find "$dir" -maxdepth 1 -type f -name "$pattern" | wc -l)
    [ "$got" -eq "$n" ] || fail "take $t: $got files $pattern, expected $n"
  done
  for ((f = first[$t]; f <= last[$t]; f++)); do
    for name in "normal.$(printf %04d "$f").exr" "normal_ts.$(printf %04d "$f").exr" \
      "mesh.$(printf %04d "$f").obj" "frame.$(printf %04d "$f").json"; do
      [ -s "$dir/$name" ] || fail "take $t: $name is missing or empty"
    done
  done
  # Half-written files of any run (temporaries are named .NAME.furrow-tmp.HOST.PID.N).
  left=$(find "$dir" -maxdepth 1 -name '*furrow-tmp*' | head -n 3)
  [ -z "$left" ] || fail "take $t: temporary files left among the frames: $left"
  [ -s "$dir/weights.csv" ] || fail "take $t: no weights.csv"
  rows=$(wc -l <"$dir/weights.csv")
  [ "$rows" -eq $((n + 1)) ] || fail "take $t: weights.csv has $rows lines, expected a header and $n rows"
  head -n 1 "$dir/weights.csv" | grep -q '^frame,' || fail "take $t: weights.csv's header is not 'frame,...'"
  frames=$(tail -n +2 "$dir/weights.csv" | cut -d, -f1 | tr '\n' ' ')
  [ "$frames" = "$(seq -s ' ' "${first[$t]}" "${last[$t]}") " ] || fail "take $t: weights.csv's frames are '$frames'"
done

# --- the setup: made once, by the setup job (b shared a's), and taken from the cache by chunks
setup_log=$logs/setup.$setup_job.log
grep -q 'take b: the setup of take a shared' "$setup_log" ||
  fail "the setup job's log does not say take b shared take a's setup"
for f in "$logs"/chunk.*.log; do
  grep -q 'from the setup cache' "$f" || fail "$f does not take its setup from the setup cache"
  if grep -q 'baked and extracted' "$f"; then fail "$f made the examples' setup again"; fi
done

result=PASS
echo "PASS: slurm batch: setup job, a 4-task array (chunk 2 failed with exit 4 on its first attempt, found by check.sh, resubmitted alone), every frame of 3 takes complete, in $((SECONDS - t0)) s"
