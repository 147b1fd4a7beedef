#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, from Debian's slurm-wlm and munge packages, for
# trying scripts/slurm_sweep.sh and for CI (scripts/ci-slurm.sh). Run as root; no systemd needed.
#
#   scripts/slurm-local.sh start      # munged, slurmctld, slurmd; waits until the node is idle
#   export SLURM_CONF=/tmp/geardyn-slurm/etc/slurm.conf   # (what `slurm-local.sh env` prints)
#   sinfo; sbatch ...; squeue
#   scripts/slurm-local.sh stop       # cancels the jobs, stops the daemons, removes the directory
#
# Everything lives under $SLURM_LOCAL_DIR (default /tmp/geardyn-slurm): its own munge key, munged
# socket, slurm.conf, state, spool and logs, so it neither needs nor touches /etc/slurm,
# /etc/munge or a munged/slurmd that may already run here. Ports: $SLURM_LOCAL_PORT (slurmctld,
# default 6817) and the next one (slurmd). Both commands are idempotent: `start` on a running
# cluster only checks it, `stop` on none does nothing. Other commands: `status`, `env`.
#
# The configuration is the smallest that runs jobs anywhere: proctrack/linuxproc and task/none
# (no cgroups), no accounting database (no sacct; finished jobs stay in `scontrol show job` for
# MinJobAge), ReturnToService=2 and JobRequeue=1 (a killed batch job may be requeued). A requeued
# job waits cred_expire seconds before it starts again (Slurm's default 120; 10 here).
set -euo pipefail

DIR=${SLURM_LOCAL_DIR:-/tmp/geardyn-slurm}
PORT=${SLURM_LOCAL_PORT:-6817}
WAIT=${SLURM_LOCAL_TIMEOUT:-60}   # seconds to wait for a daemon / for the node to be idle
CONF=$DIR/etc/slurm.conf
MARK=$DIR/.geardyn-slurm-local  # only a directory holding this file is ever removed
HOST=$(hostname -s)
export SLURM_CONF=$CONF

say() { echo "slurm-local: $*" >&2; }
die() { say "error: $*"; exit 1; }

case "$DIR" in
  /*) ;;
  *) die "SLURM_LOCAL_DIR must be an absolute path (got '$DIR')" ;;
esac
[ "$DIR" != / ] || die "SLURM_LOCAL_DIR=/ is not allowed"

pid_of() {  # pid_of NAME: the pid in DIR/run/NAME.pid if that process is alive
  local f=$DIR/run/$1.pid p
  [ -s "$f" ] || return 1
  p=$(cat "$f")
  [[ $p =~ ^[0-9]+$ ]] && kill -0 "$p" 2>/dev/null && echo "$p"
}

node_state() { sinfo -h -n "$HOST" -o %T 2>/dev/null | head -1; }

# Print a log verbatim (the last lines) so that a daemon's own words reach the CI log.
show_log() {
  local f
  for f in "$@"; do
    [ -s "$f" ] || continue
    echo "----- ${f#"$DIR"/} (last 40 lines) -----" >&2
    tail -40 "$f" >&2
  done
}

# Wait up to WAIT seconds for a command to succeed.
wait_for() {
  local what=$1 t=0
  shift
  until "$@"; do
    t=$((t + 1))
    if [ "$t" -gt "$((WAIT * 5))" ]; then
      say "timed out after ${WAIT} s waiting for $what"
      return 1
    fi
    sleep 0.2
  done
}

start_munge() {
  local mdir=$DIR/munge rdir=$DIR/munge-run user=root force=()
  if pid_of munged >/dev/null; then return 0; fi
  getent passwd munge >/dev/null && user=munge
  # munged insists that its key and its directories belong to the user it runs as and are not
  # writable by others; the socket directory must be readable so that clients can reach it.
  mkdir -p "$mdir" "$rdir"
  chown "$user:" "$mdir" "$rdir"
  chmod 0700 "$mdir"
  chmod 0755 "$rdir"
  if [ ! -s "$mdir/munge.key" ]; then
    if command -v mungekey >/dev/null; then
      mungekey --create --keyfile="$mdir/munge.key" --force
    else
      dd if=/dev/urandom of="$mdir/munge.key" bs=1024 count=1 status=none
    fi
  fi
  chown "$user:" "$mdir/munge.key"
  chmod 0600 "$mdir/munge.key"
  [ "$user" = root ] && force=(--force)   # no munge user: munged refuses root without --force
  # munged writes its pid file in the run directory, which must then be writable by it.
  chown "$user:" "$DIR/run"
  say "starting munged as $user"
  if ! runuser -u "$user" -- munged "${force[@]}" --socket="$rdir/munge.socket" \
      --key-file="$mdir/munge.key" --log-file="$mdir/munged.log" \
      --pid-file="$DIR/run/munged.pid" --seed-file="$mdir/munged.seed" \
      2>"$DIR/log/munged.stderr"; then
    show_log "$DIR/log/munged.stderr" "$mdir/munged.log"
    die "munged did not start"
  fi
  wait_for "munged" pid_of munged >/dev/null || { show_log "$mdir/munged.log"; die "munged is not running"; }
  # A credential round trip through our socket proves the key and the socket.
  if ! munge -n -S "$rdir/munge.socket" | unmunge -S "$rdir/munge.socket" >/dev/null; then
    show_log "$mdir/munged.log"
    die "munge/unmunge through $rdir/munge.socket failed"
  fi
}

write_conf() {
  local cpus mem_mb
  cpus=$(nproc)
  mem_mb=$(awk '/^MemTotal:/ { printf "%d", $2 / 1024 }' /proc/meminfo)
  mkdir -p "$DIR/etc"
  cat >"$CONF" <<EOF
# Written by geardyn scripts/slurm-local.sh: a single-node cluster on $HOST.
ClusterName=geardyn-local
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/munge-run/munge.socket,cred_expire=10
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
MailProg=/bin/true
PlugStackConfig=$DIR/etc/plugstack.conf
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$DIR/log/jobcomp.log
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
JobRequeue=1
MinJobAge=900
KillWait=10
InactiveLimit=0
SlurmdTimeout=120
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
  : >"$DIR/etc/plugstack.conf"
}

start_daemon() {  # start_daemon slurmctld|slurmd ARGS...
  local name=$1
  shift
  if pid_of "$name" >/dev/null; then return 0; fi
  say "starting $name"
  if ! "$name" -f "$CONF" "$@" 2>"$DIR/log/$name.stderr" </dev/null; then
    show_log "$DIR/log/$name.stderr" "$DIR/log/$name.log"
    die "$name did not start"
  fi
  if ! wait_for "$name" pid_of "$name" >/dev/null; then
    show_log "$DIR/log/$name.stderr" "$DIR/log/$name.log"
    die "$name is not running"
  fi
}

# When slurmd does not come up (or the node does not register), run it once in the foreground
# with full verbosity: its own words say why (cgroups, hostname, hardware, credentials).
debug_slurmd() {
  say "slurmd -D -vvv for 10 s:"
  timeout 10 slurmd -f "$CONF" -D -vvv 2>&1 | tail -60 >&2 || true
}

node_idle() { case "$(node_state)" in idle | idle~ | mixed | allocated) return 0 ;; esac; return 1; }

cmd_start() {
  [ "$(id -u)" = 0 ] || die "run as root (slurmd launches jobs; munged and slurmctld need their directories)"
  local tool
  for tool in munged slurmctld slurmd sinfo scontrol; do
    command -v "$tool" >/dev/null || die "$tool not found: apt-get install slurm-wlm munge"
  done
  if [ -f "$MARK" ] && pid_of slurmctld >/dev/null && pid_of slurmd >/dev/null && node_idle; then
    say "already running in $DIR (node $HOST $(node_state))"
    return 0
  fi
  if [ -d "$DIR" ] && [ ! -f "$MARK" ] && [ -n "$(ls -A "$DIR")" ]; then
    die "$DIR exists and was not made by this script; set SLURM_LOCAL_DIR elsewhere"
  fi
  # Half up (a daemon died, a previous run was killed): start afresh.
  [ -f "$MARK" ] && cmd_stop
  mkdir -p "$DIR"
  touch "$MARK"
  mkdir -p "$DIR/run" "$DIR/log" "$DIR/state" "$DIR/spool"
  chmod 0755 "$DIR" "$DIR/run" "$DIR/log"
  start_munge
  write_conf
  # -c: a cold start, no saved state (there is none: stop removes it).
  start_daemon slurmctld -c
  if ! wait_for "slurmctld to answer" scontrol ping >/dev/null 2>&1; then
    show_log "$DIR/log/slurmctld.log"
    die "slurmctld does not answer"
  fi
  start_daemon slurmd || { debug_slurmd; exit 1; }
  # A node that was DOWN with a reason is returned by ReturnToService=2 once it registers.
  if ! wait_for "node $HOST to be idle" node_idle; then
    say "node: $(sinfo -h -n "$HOST" -o '%T %E' 2>&1)"
    show_log "$DIR/log/slurmctld.log" "$DIR/log/slurmd.log"
    cmd_stop_daemons
    debug_slurmd
    die "the node did not become idle"
  fi
  say "up in $DIR: node $HOST $(node_state), $(nproc) CPUs; export SLURM_CONF=$CONF"
}

stop_pid() {  # stop_pid NAME: TERM, then KILL after WAIT seconds
  local name=$1 p t=0
  p=$(pid_of "$name") || return 0
  kill -TERM "$p" 2>/dev/null || true
  while kill -0 "$p" 2>/dev/null; do
    t=$((t + 1))
    if [ "$t" -gt "$((WAIT * 5))" ]; then
      say "$name ($p) ignored SIGTERM for ${WAIT} s; SIGKILL"
      kill -KILL "$p" 2>/dev/null || true
      break
    fi
    sleep 0.2
  done
  say "stopped $name ($p)"
}

cmd_stop_daemons() {
  stop_pid slurmd
  stop_pid slurmctld
  stop_pid munged
}

cmd_stop() {
  if [ ! -d "$DIR" ]; then
    say "nothing to stop in $DIR"
    return 0
  fi
  [ -f "$MARK" ] || die "$DIR was not made by this script; not touching it"
  # Jobs outlive slurmd (their slurmstepd runs on its own): cancel them while slurmctld is up and
  # give them a moment to end, so that no job of this cluster is left running.
  local ids t=0
  if pid_of slurmctld >/dev/null && scontrol ping >/dev/null 2>&1; then
    ids=$(squeue -h -o %i 2>/dev/null | tr '\n' ' ')
    if [ -n "${ids// /}" ]; then
      say "cancelling the jobs still queued or running: $ids"
      # shellcheck disable=SC2086  # a list of job ids
      scancel $ids || true
      while [ -n "$(squeue -h -t R,CG -o %i 2>/dev/null)" ] && [ "$t" -lt 100 ]; do
        t=$((t + 1))
        sleep 0.2
      done
    fi
  fi
  cmd_stop_daemons
  rm -rf -- "$DIR"
  say "removed $DIR"
}

cmd_status() {
  local name
  for name in munged slurmctld slurmd; do
    if p=$(pid_of "$name"); then echo "$name: running ($p)"; else echo "$name: not running"; fi
  done
  if pid_of slurmctld >/dev/null; then sinfo; squeue; fi
}

case "${1:-}" in
  start) cmd_start ;;
  stop) cmd_stop ;;
  status) cmd_status ;;
  env) echo "export SLURM_CONF=$CONF" ;;
  *)
    echo "usage: $0 start|stop|status|env   (directory: \$SLURM_LOCAL_DIR, default /tmp/geardyn-slurm)" >&2
    exit 2
    ;;
esac
