#!/usr/bin/env bash
# A real, throw-away, single-node Slurm (Debian 12: slurm-wlm and munge, 22.05) on this machine,
# for tests that submit real jobs. It installs nothing: without the packages it says so and
# exits 77.
#
#   tools/slurm/local_slurm.sh start DIR   # config, munged, slurmctld and slurmd, all in DIR
#   source DIR/env.sh                      # SLURM_CONF for sbatch, squeue, scontrol, ...
#   tools/slurm/local_slurm.sh stop DIR    # cancels the jobs, stops the daemons it started
#   tools/slurm/local_slurm.sh status DIR  # exit 0 while all three daemons are alive
#
# Exit codes: 0 done; 2 bad usage; 77 Slurm cannot start here (the reason, and the last lines of
# the daemons' logs, are printed; whatever it had started is stopped again), so that a test can
# skip loudly.
#
# Knobs (environment): LOCAL_SLURM_TIMEOUT (seconds to wait for the node and for the smoke job,
# each; default 30), LOCAL_SLURM_CTLD_PORT and LOCAL_SLURM_SLURMD_PORT (default: the first free
# ports from 6817 and 6818 on).
#
# No accounting database: sacct does not work here. A finished job (array tasks included) stays
# visible to `scontrol show job` for MinJobAge (600 s here), with its ExitCode=code:signal.
set -euo pipefail

prog=$(basename "$0")
# munged, slurmctld and slurmd live in /usr/sbin, which a non-root user's PATH often lacks.
case ":$PATH:" in *:/usr/sbin:*) ;; *) PATH=$PATH:/usr/sbin:/sbin ;; esac
timeout_s=${LOCAL_SLURM_TIMEOUT:-30}
# Set only in the daemons' environment, never in env.sh: `stop` finds what is left of this DIR's
# daemons and their helpers by it (not by a process name, which could be someone else's), while
# the callers' own processes, which source env.sh, never carry it.
marker_var=LOCAL_SLURM_DAEMON_DIR

usage() {
  echo "usage: $prog start DIR | stop DIR | status DIR" >&2
  exit 2
}

log() { echo "$prog: $*" >&2; }

# --- shared by start and stop ------------------------------------------------------------------

# Whether process $1 exists and is not a zombie (a killed daemon can linger as one until its
# parent, often a container's init, reaps it; kill -0 still succeeds on a zombie).
alive() {
  local state
  state=$(awk '/^State:/ {print $2; exit}' "/proc/$1/status" 2>/dev/null) || return 1
  [ -n "$state" ] && [ "$state" != Z ] && [ "$state" != X ]
}

# The pid in DIR/NAME.pid if that process is alive and still the daemon NAME (a pid file can
# outlive its process, and the pid be reused by anything else).
live_pid() {
  local name=$1 file="$dir/$1.pid" pid comm
  [ -s "$file" ] || return 1
  pid=$(tr -dc 0-9 <"$file")
  [ -n "$pid" ] && alive "$pid" || return 1
  comm=$(cat "/proc/$pid/comm" 2>/dev/null) || return 1
  [ "$comm" = "$name" ] || return 1
  echo "$pid"
}

# Ends the pids after $1: SIGTERM, up to $1 seconds for them to go, then SIGKILL.
end_pids() {
  local grace=$(($1 * 10)) pid left i
  shift
  [ $# -gt 0 ] || return 0
  kill -TERM "$@" 2>/dev/null || true
  for ((i = 0; i < grace + 50; i++)); do
    left=()
    for pid in "$@"; do if alive "$pid"; then left+=("$pid"); fi; done
    [ ${#left[@]} -eq 0 ] && return 0
    if [ "$i" -eq "$grace" ]; then
      log "still alive $((grace / 10)) s after SIGTERM, sending SIGKILL: ${left[*]}"
      kill -KILL "${left[@]}" 2>/dev/null || true
    fi
    sleep 0.1
  done
  log "could not end: ${left[*]}"
  return 1
}

# Pids of what is left of this DIR's cluster once the daemons are gone: processes with our marker
# in their environment (the daemons and their helpers, such as slurmctld's slurmscriptd), or with
# one of DIR's logs open (slurmstepd, whose process title overwrites its environment), and all
# their descendants (the job steps such a slurmstepd ran). Found by what they hold, never by name;
# another user's /proc entries cannot be read, and are left alone, as they should be.
leftover_pids() {
  local proc pid stat ppid added=1
  local -A found=() parent_of=()
  # One grep and one find over all of /proc (a fork per process is slow on a busy CI machine).
  for proc in $(grep -lzxF "$marker_var=$dir" /proc/[0-9]*/environ 2>/dev/null) \
    $(find /proc/[0-9]*/fd -mindepth 1 -maxdepth 1 \( -lname "$dir/slurmd.log" -o \
      -lname "$dir/slurmctld.log" -o -lname "$dir/munge/munged.log" \) 2>/dev/null); do
    pid=${proc#/proc/}
    found[${pid%%/*}]=1
  done
  unset "found[$$]" "found[$BASHPID]"
  for proc in /proc/[0-9]*; do
    pid=${proc#/proc/}
    if read -r stat 2>/dev/null <"$proc/stat"; then
      stat=${stat##*) } # past "pid (comm) ", as comm may hold spaces
      ppid=${stat#* }
      parent_of[$pid]=${ppid%% *}
    fi
  done
  # Descendants: repeat until no process is added (trees are shallow).
  while [ "$added" -eq 1 ]; do
    added=0
    for pid in "${!parent_of[@]}"; do
      if [ -z "${found[$pid]:-}" ] && [ -n "${found[${parent_of[$pid]}]:-}" ]; then
        found[$pid]=1
        added=1
      fi
    done
  done
  for pid in "${!found[@]}"; do if alive "$pid"; then echo "$pid"; fi; done
}

do_stop() {
  local name pid pids=() rc=0 i
  # Running jobs first, while slurmctld and slurmd can still end them cleanly (their slurmstepd
  # would otherwise outlive slurmd). Bounded: a wedged controller must not hang the caller.
  if live_pid slurmctld >/dev/null && [ -f "$dir/slurm.conf" ]; then
    SLURM_CONF="$dir/slurm.conf" timeout 10 scancel --quiet --full --user="$(id -un)" 2>/dev/null || true
    for ((i = 0; i < 50; i++)); do
      [ -z "$(SLURM_CONF="$dir/slurm.conf" timeout 5 squeue -h -t running,completing -o %i 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  # All three at once: none needs another to shut down. (They go in well under a second, but
  # can linger as zombies until init reaps them: alive() does not count those.)
  for name in slurmd slurmctld munged; do
    if pid=$(live_pid "$name"); then pids+=("$pid"); fi
  done
  end_pids 10 "${pids[@]}" || rc=1
  # Whatever is left: a slurmstepd and its job after a daemon died, or a daemon whose pid file
  # was lost. A short grace: an orphaned slurmstepd ignores SIGTERM.
  mapfile -t pids < <(leftover_pids)
  if [ ${#pids[@]} -gt 0 ]; then
    log "ending leftover processes of $dir: ${pids[*]}"
    end_pids 2 "${pids[@]}" || rc=1
  fi
  rm -f "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munged.pid"
  return "$rc"
}

# --- start -------------------------------------------------------------------------------------

# What the logs say, for a failure's report.
diagnose() {
  local f
  for f in "$dir"/munge/munged.log "$dir"/*.stdout "$dir"/slurmctld.log "$dir"/slurmd.log "$dir"/smoke.out; do
    [ -s "$f" ] || continue
    echo "----- last lines of $f" >&2
    tail -n 25 "$f" >&2
  done
  if [ -f "$dir/slurm.conf" ] && live_pid slurmctld >/dev/null; then
    echo "----- sinfo; scontrol show node" >&2
    SLURM_CONF="$dir/slurm.conf" timeout 10 sinfo -N -l >&2 2>&1 || true
    SLURM_CONF="$dir/slurm.conf" timeout 10 scontrol show node >&2 2>&1 || true
  fi
}

# Slurm cannot start here: say why, stop what was started, exit 77.
cannot_start() {
  trap - EXIT
  log "Slurm cannot start here: $*"
  diagnose
  do_stop || true
  log "(exit 77: Slurm cannot start here; whatever was started is stopped again)"
  exit 77
}

# Any other failure during start (set -e) is also "cannot start", with the same report.
on_start_exit() {
  local rc=$1
  [ "$rc" -eq 0 ] && return 0
  cannot_start "unexpected failure (exit $rc) in $prog start"
}

# The first port from $1 on with nothing listening on localhost (bash's /dev/tcp connects, so
# a success means it is taken). $2: a port to skip.
free_port() {
  local port=$1
  while [ "$port" -lt $(($1 + 200)) ]; do
    if [ "$port" != "${2:-}" ] && ! (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
      echo "$port"
      return 0
    fi
    port=$((port + 1))
  done
  return 1
}

# Waits up to timeout_s for the command to succeed.
wait_for() {
  local deadline=$((SECONDS + timeout_s))
  until "$@"; do
    [ "$SECONDS" -lt "$deadline" ] || return 1
    sleep 0.2
  done
}

# Waits like wait_for, but gives up at once when daemon $1 has died or logged a fatal error:
# a doomed start then fails in a second, not after the whole timeout.
wait_daemon() {
  local name=$1 deadline=$((SECONDS + timeout_s))
  shift
  until "$@"; do
    # (slurmd logs a port it cannot bind as an error, not as fatal, and exits)
    grep -qsE 'fatal:|Unable to bind listen port' "$dir/$name.log" "$dir/$name.stdout" && return 1
    [ -s "$dir/$name.pid" ] && ! live_pid "$name" >/dev/null && return 1
    [ "$SECONDS" -lt "$deadline" ] || return 1
    sleep 0.2
  done
}

ctld_up() {
  SLURM_CONF="$dir/slurm.conf" timeout 5 scontrol ping 2>/dev/null | grep -q 'is UP'
}

node_idle() {
  local state
  state=$(SLURM_CONF="$dir/slurm.conf" timeout 5 sinfo -h -N -n "$node" -o %T 2>/dev/null) || return 1
  [ "$state" = idle ]
}

# Whether job $1 has ended (any final state; with $2, that state). scontrol still shows a
# finished job for MinJobAge seconds.
job_ended() {
  local state
  state=$(SLURM_CONF="$dir/slurm.conf" timeout 5 scontrol show job -o "$1" 2>/dev/null |
    sed -n 's/.* JobState=\([A-Z_]*\) .*/\1/p') || return 1
  case "$state" in
    COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE | PREEMPTED)
      [ -z "${2:-}" ] || [ "$state" = "$2" ] ;;
    *) return 1 ;;
  esac
}

do_start() {
  local tool user cpus mem_kb mem_mb ctld_port slurmd_port smoke_id smoke_out
  for tool in munged slurmctld slurmd sinfo sbatch scontrol squeue scancel timeout; do
    command -v "$tool" >/dev/null 2>&1 ||
      cannot_start "$tool not found (Debian: apt-get install slurm-wlm munge; munged and the slurm daemons are in /usr/sbin)"
  done
  # Something of ours already running in DIR: starting again would orphan it.
  if live_pid slurmctld >/dev/null || live_pid slurmd >/dev/null || live_pid munged >/dev/null; then
    log "daemons already running in $dir; run '$prog stop $dir' first"
    trap - EXIT # leave them be: they are not this run's to stop
    exit 2
  fi
  # Stale pid files of an earlier run in DIR would read as daemons that died at once, and its
  # logs' fatal errors as this run's.
  rm -f "$dir/munged.pid" "$dir/slurmctld.pid" "$dir/slurmd.pid" "$dir/slurmctld.log" \
    "$dir/slurmd.log" "$dir/munge/munged.log" "$dir"/*.stdout "$dir/smoke.out"

  user=$(id -un)
  # slurmctld insists that SlurmctldHost is this machine's short name; slurmd is given the
  # node's name with -N. The addresses are written down so that nothing needs DNS or /etc/hosts.
  node=$(hostname -s 2>/dev/null || uname -n)
  node=${node%%.*}
  cpus=$(nproc)
  mem_kb=$(awk '/^MemTotal:/ {print $2}' /proc/meminfo)
  # A bit below the total: slurmd drains a node that reports less memory than configured.
  mem_mb=$((mem_kb * 9 / 10 / 1024))
  ctld_port=${LOCAL_SLURM_CTLD_PORT:-$(free_port 6817)} || cannot_start "no free port for slurmctld"
  slurmd_port=${LOCAL_SLURM_SLURMD_PORT:-$(free_port 6818 "$ctld_port")} || cannot_start "no free port for slurmd"

  # munged checks ownership and permissions of its files' directories: a private one of ours.
  mkdir -p "$dir/munge" "$dir/state" "$dir/spool"
  chmod 0700 "$dir/munge" "$dir/state" "$dir/spool"
  rm -f "$dir/munge/munge.key"
  # A unix socket's path is limited to 108 bytes.
  [ ${#dir} -lt 80 ] || cannot_start "DIR's path is too long for munged's socket: $dir"

  # --- munge: its own key, socket, pid, log and seed, all in DIR/munge.
  if command -v mungekey >/dev/null 2>&1; then
    mungekey --create --bits=1024 --keyfile="$dir/munge/munge.key"
  else
    dd if=/dev/urandom of="$dir/munge/munge.key" bs=1 count=128 status=none
  fi
  chmod 0400 "$dir/munge/munge.key"
  # --force: munged refuses by default when the socket's directory is not searchable by all (ours
  # is 0700: only this user talks to it) and in some cases when run as root; both are fine here.
  # stdin/stdout/stderr away from the caller's: a daemon holding the caller's pipe open would make
  # a test runner that waits for the pipe's end hang.
  env "$marker_var=$dir" munged --force \
    --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munged.pid" --log-file="$dir/munge/munged.log" \
    --seed-file="$dir/munge/munged.seed" \
    </dev/null >>"$dir/munged.stdout" 2>&1 || cannot_start "munged failed to start"
  wait_for test -S "$dir/munge/munge.socket" || cannot_start "munged's socket did not appear"

  # --- slurm.conf: one node, one partition, no cgroups, no accounting, everything in DIR.
  cat >"$dir/slurm.conf" <<EOF
# Written by $prog for a throw-away single-node cluster; everything lives in $dir.
ClusterName=localslurm
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
# cred_expire also delays a requeued job's restart (default 120 s); 10 s is plenty on one host.
AuthInfo=socket=$dir/munge/munge.socket,cred_expire=10
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# Not /etc/slurm/plugstack.conf: no site plugins in a test cluster.
PlugStackConfig=$dir/plugstack.conf
# No cgroups: containers seldom let us have them.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
# No accounting database (so no sacct); finished jobs stay in scontrol for MinJobAge seconds.
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=600
SchedulerType=sched/backfill
# Batch jobs are scheduled at most every batch_sched_delay (default 3 s) after a submission: 0
# brings a job's start down to about 1 s, which matters for tests that chain many small jobs.
# A job whose BeginTime passes (a requeued one: cred_expire above) changes nothing that would
# wake a scheduler, so it waits for the periodic pass of the main scheduler (sched_interval,
# default 60 s); on one node passes every 2 s, main and backfill, cost nothing.
SchedulerParameters=batch_sched_delay=0,sched_interval=2,bf_interval=2
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
KillWait=5
# No mail from a test cluster (and no "MailProg is invalid" error without a mailer).
MailProg=/bin/true
InactiveLimit=0
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$node CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
  : >"$dir/plugstack.conf"
  # No cgroup.conf: with proctrack/linuxproc and task/none, 22.05's slurmd never reads one.
  cat >"$dir/env.sh" <<EOF
# source this for the Slurm started by $prog in $dir
export SLURM_CONF='$dir/slurm.conf'
EOF

  # --- the daemons. -c: a fresh controller, whatever state an earlier run left in DIR.
  env "$marker_var=$dir" slurmctld -f "$dir/slurm.conf" -c \
    </dev/null >>"$dir/slurmctld.stdout" 2>&1 || cannot_start "slurmctld failed to start"
  wait_daemon slurmctld ctld_up || cannot_start "slurmctld did not come up (its log is below)"
  env "$marker_var=$dir" slurmd -f "$dir/slurm.conf" -N "$node" \
    </dev/null >>"$dir/slurmd.stdout" 2>&1 || cannot_start "slurmd failed to start"
  wait_daemon slurmd node_idle || cannot_start "slurmd did not come up, or node $node is not idle (the logs are below)"

  # --- a trivial job, end to end (munge credentials, slurmstepd, output file). Polled rather
  # than `sbatch --wait`, whose own polling adds up to 10 s to a job that takes milliseconds.
  smoke_out="$dir/smoke.out"
  rm -f "$smoke_out"
  smoke_id=$(SLURM_CONF="$dir/slurm.conf" timeout 10 \
    sbatch --parsable --quiet --job-name=smoke --time=1 --chdir="$dir" --output="$smoke_out" \
    --wrap 'echo smoke-ok' </dev/null) || cannot_start "sbatch of the smoke job failed"
  wait_for job_ended "$smoke_id" || cannot_start "the smoke job $smoke_id did not end in ${timeout_s}s"
  job_ended "$smoke_id" COMPLETED || cannot_start "the smoke job $smoke_id ended but did not complete"
  grep -qx smoke-ok "$smoke_out" 2>/dev/null || cannot_start "the smoke job $smoke_id wrote no 'smoke-ok'"
  log "Slurm is up in $dir (node $node, $cpus CPUs, ports $ctld_port/$slurmd_port); source $dir/env.sh"
}

# --- main --------------------------------------------------------------------------------------

[ $# -eq 2 ] || usage
cmd=$1
case "$2" in
  *[[:space:]]*) log "DIR must not contain whitespace (it goes into slurm.conf): $2"; exit 2 ;;
esac
case "$cmd" in
  start)
    mkdir -p "$2"
    dir=$(cd "$2" && pwd -P)
    node=
    trap 'on_start_exit $?' EXIT
    do_start
    trap - EXIT
    ;;
  stop)
    [ -d "$2" ] || { log "no such directory: $2"; exit 0; }
    dir=$(cd "$2" && pwd -P)
    do_stop
    ;;
  status)
    dir=$(cd "$2" && pwd -P)
    live_pid munged >/dev/null && live_pid slurmctld >/dev/null && live_pid slurmd >/dev/null
    ;;
  *) usage ;;
esac
