#!/usr/bin/env bash
# A one-node Slurm cluster on localhost for tests: no systemd, no cgroups, as root.
# Everything (munge key and socket, slurm.conf, state, logs, PIDs) lives under
# $SLURM_CI_DIR; daemons run in the foreground as children of a keeper process and are
# stopped by their recorded PIDs, never by name.
#
#   source tests/farm/slurm_cluster.sh; slurm_up; ...; slurm_down
#
# After slurm_up, SLURM_CONF is exported for sbatch/squeue/scontrol (slurm_down puts back
# what it was). A folder that was there keeps its mode after slurm_down. Sourcing it changes
# none of the caller's shell options, and slurm_down removes only what slurm_up made:
# its subfolders, and $SLURM_CI_DIR itself only when slurm_up created it and it is then
# empty. Its own names start with _sc_ or _SC_, so none of the caller's variables change.

# The folder is read when slurm_up runs (SLURM_CI_DIR may be set after sourcing), and
# slurm_down works on the one slurm_up used.
_sc_dir() { echo "${_SC_UP_DIR:-${SLURM_CI_DIR:-/tmp/slurm-ci}}"; }
_SC_PARTS=(etc munge state spool log pid)
_SC_MADE_DIR=".slurm-cluster-made-this-folder"   # in $_SC_DIR: slurm_up created $_SC_DIR
_SC_MADE_PARTS=".slurm-cluster-made-its-parts"   # in $_SC_DIR: slurm_up created the _SC_PARTS
_SC_CTLD_PORT="${SLURM_CI_CTLD_PORT:-6817}"
_SC_SLURMD_PORT="${SLURM_CI_SLURMD_PORT:-6818}"

_sc_log() { echo "slurm_cluster: $*" >&2; }

# Stops one daemon by the PID in $_SC_DIR/pid/NAME, checking it is the process we started.
_sc_stop_pid() {
  local name="$1" file="$_SC_DIR/pid/$1" pid comm
  [ -f "$file" ] || return 0
  pid=$(cat "$file")
  comm=$(cat "/proc/$pid/comm" 2>/dev/null || true)
  if [ -n "$comm" ] && [ "$comm" = "$2" ]; then
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 1 50); do
      local stat
      stat=$(ps -o stat= -p "$pid" 2>/dev/null || true)
      { [ -z "$stat" ] || [[ "$stat" == Z* ]]; } && break
      sleep 0.1
    done
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  fi
  rm -f "$file"
}

slurm_down() {
  local _SC_DIR
  _SC_DIR=$(_sc_dir)
  [ -f "$_SC_DIR/$_SC_MADE_PARTS" ] || return 0  # nothing of ours here
  local mode
  mode=$(cat "$_SC_DIR/$_SC_MADE_PARTS" 2>/dev/null || true)
  if [ -f "$_SC_DIR/etc/slurm.conf" ] && [ -f "$_SC_DIR/pid/slurmctld" ]; then
    export SLURM_CONF="$_SC_DIR/etc/slurm.conf"
    scancel --quiet --user=root >/dev/null 2>&1 || true
    for _ in $(seq 1 50); do
      [ -z "$(squeue -h 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  _sc_stop_pid slurmd slurmd
  _sc_stop_pid slurmctld slurmctld
  _sc_stop_pid munged munged
  local p
  for p in "${_SC_PARTS[@]}"; do rm -rf "${_SC_DIR:?}/$p"; done
  rm -f "$_SC_DIR/$_SC_MADE_PARTS"
  if [ -f "$_SC_DIR/$_SC_MADE_DIR" ]; then
    rm -f "$_SC_DIR/$_SC_MADE_DIR"
    rmdir "$_SC_DIR" 2>/dev/null || true  # only when nothing else is left in it
  elif [ -n "$mode" ]; then
    chmod "$mode" "$_SC_DIR" 2>/dev/null || true  # the folder's own mode, as it was
  fi
  # SLURM_CONF as it was before slurm_up.
  if [ "${_SC_OLD_CONF+set}" = set ]; then
    if [ "$_SC_OLD_CONF" = "<unset>" ]; then unset SLURM_CONF; else export SLURM_CONF="$_SC_OLD_CONF"; fi
    unset _SC_OLD_CONF
  fi
  unset _SC_UP_DIR
}

_sc_port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

slurm_up() {
  local p _SC_DIR
  slurm_down
  _SC_DIR=$(realpath -m "$(_sc_dir)")  # absolute: slurm_down may run from another folder
  for p in "$_SC_CTLD_PORT" "$_SC_SLURMD_PORT"; do
    _sc_port_free "$p" || { _sc_log "port $p is in use (set SLURM_CI_CTLD_PORT / SLURM_CI_SLURMD_PORT)"; return 1; }
  done
  for p in "${_SC_PARTS[@]}"; do
    [ ! -e "$_SC_DIR/$p" ] || { _sc_log "$_SC_DIR/$p is in the way (not ours to remove): choose another SLURM_CI_DIR"; return 1; }
  done
  if [ ! -e "$_SC_DIR" ]; then
    mkdir -p "$_SC_DIR"
    : >"$_SC_DIR/$_SC_MADE_DIR"
    : >"$_SC_DIR/$_SC_MADE_PARTS"
  else
    stat -c %a "$_SC_DIR" >"$_SC_DIR/$_SC_MADE_PARTS"  # its mode, restored by slurm_down
  fi
  _SC_UP_DIR="$_SC_DIR"
  _SC_OLD_CONF="${SLURM_CONF-<unset>}"
  for p in "${_SC_PARTS[@]}"; do mkdir "$_SC_DIR/$p"; done
  chmod 0755 "$_SC_DIR" "$_SC_DIR/munge"  # munged needs its socket folder world-executable

  mungekey --create --keyfile="$_SC_DIR/munge/munge.key" >/dev/null 2>&1 || mungekey -c -k "$_SC_DIR/munge/munge.key"
  chmod 400 "$_SC_DIR/munge/munge.key"
  munged -F --key-file "$_SC_DIR/munge/munge.key" --socket "$_SC_DIR/munge/munge.sock" \
    --pid-file "$_SC_DIR/munge/munged.pid" --log-file "$_SC_DIR/log/munged.log" --seed-file "$_SC_DIR/munge/munge.seed" \
    >"$_SC_DIR/log/munged.out" 2>&1 &
  echo $! >"$_SC_DIR/pid/munged"
  local end=$((SECONDS + 15))
  until munge -S "$_SC_DIR/munge/munge.sock" -n 2>/dev/null | unmunge -S "$_SC_DIR/munge/munge.sock" >/dev/null 2>&1; do
    [ $SECONDS -lt $end ] || { _sc_log "munged did not come up"; cat "$_SC_DIR/log/munged.log" "$_SC_DIR/log/munged.out" >&2 || true; return 1; }
    sleep 0.05
  done

  cat >"$_SC_DIR/etc/slurm.conf" <<CONF
ClusterName=spindle-ci
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$_SC_CTLD_PORT
SlurmdPort=$_SC_SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$_SC_DIR/munge/munge.sock
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerParameters=batch_sched_delay=0
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$_SC_DIR/log/jobcomp.txt
MailProg=/bin/true
ReturnToService=2
SlurmdParameters=config_overrides
StateSaveLocation=$_SC_DIR/state
SlurmdSpoolDir=$_SC_DIR/spool
SlurmctldPidFile=$_SC_DIR/pid/slurmctld.pid
SlurmdPidFile=$_SC_DIR/pid/slurmd.pid
SlurmctldLogFile=$_SC_DIR/log/slurmctld.log
SlurmdLogFile=$_SC_DIR/log/slurmd.log
KillWait=5
MinJobAge=300
RequeueExit=75
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=ci Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$_SC_DIR/etc/slurm.conf"

  slurmctld -D -i -f "$SLURM_CONF" >"$_SC_DIR/log/slurmctld.out" 2>&1 &
  echo $! >"$_SC_DIR/pid/slurmctld"
  end=$((SECONDS + 20))
  until timeout 3 scontrol ping 2>/dev/null | grep -q UP; do
    [ $SECONDS -lt $end ] || { _sc_log "slurmctld did not come up"; tail -5 "$_SC_DIR/log/slurmctld.log" "$_SC_DIR/log/munged.log" >&2 || true; return 1; }
    sleep 0.1
  done

  slurmd -D -N localhost -f "$SLURM_CONF" >"$_SC_DIR/log/slurmd.out" 2>&1 &
  echo $! >"$_SC_DIR/pid/slurmd"
  end=$((SECONDS + 20))
  while [ $SECONDS -lt $end ]; do
    case "$(timeout 3 sinfo -h -N -n localhost -o %T 2>/dev/null)" in idle*|mixed*|allocated*) return 0 ;; esac
    sleep 0.1
  done
  _sc_log "the node did not become idle"
  tail -5 "$_SC_DIR/log/slurmd.log" >&2 || true
  return 1
}

# Waits until job $1 has left the queue, at most $2 seconds.
slurm_wait() {
  local job="$1" limit="${2:-120}" end=$((SECONDS + ${2:-120}))
  while [ $SECONDS -lt $end ]; do
    [ -z "$(squeue -h -j "$job" -t PD,R,CF,CG,S 2>/dev/null)" ] && return 0
    sleep 0.2
  done
  _sc_log "job $job still queued after $limit s"
  return 1
}
