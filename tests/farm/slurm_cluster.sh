#!/usr/bin/env bash
# A one-node Slurm cluster on localhost for tests: no systemd, no cgroups, as root.
# Everything (munge key and socket, slurm.conf, state, logs, PIDs) lives under
# $SLURM_CI_DIR; daemons run in the foreground as children of a keeper process and are
# stopped by their recorded PIDs, never by name.
#
#   source tests/farm/slurm_cluster.sh; slurm_up; ...; slurm_down
#
# After slurm_up, SLURM_CONF is exported for sbatch/squeue/scontrol.
set -euo pipefail

W="${SLURM_CI_DIR:-/tmp/slurm-ci}"
CTLD_PORT="${SLURM_CI_CTLD_PORT:-6817}"
SLURMD_PORT="${SLURM_CI_SLURMD_PORT:-6818}"

_log() { echo "slurm_cluster: $*" >&2; }

# Stops one daemon by the PID in $W/pid/NAME, checking it is the process we started.
_stop_pid() {
  local name="$1" file="$W/pid/$1" pid comm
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
  if [ -f "$W/etc/slurm.conf" ] && [ -f "$W/pid/slurmctld" ]; then
    export SLURM_CONF="$W/etc/slurm.conf"
    scancel --quiet --user=root >/dev/null 2>&1 || true
    for _ in $(seq 1 50); do
      [ -z "$(squeue -h 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  _stop_pid slurmd slurmd
  _stop_pid slurmctld slurmctld
  _stop_pid munged munged
  rm -rf "$W"
}

_port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

slurm_up() {
  slurm_down
  for p in "$CTLD_PORT" "$SLURMD_PORT"; do
    _port_free "$p" || { _log "port $p is in use (set SLURM_CI_CTLD_PORT / SLURM_CI_SLURMD_PORT)"; return 1; }
  done
  mkdir -p "$W"/{etc,munge,state,spool,log,pid}
  chmod 0755 "$W" "$W/munge"  # munged needs its socket folder world-executable

  mungekey --create --keyfile="$W/munge/munge.key" >/dev/null 2>&1 || mungekey -c -k "$W/munge/munge.key"
  chmod 400 "$W/munge/munge.key"
  munged -F --key-file "$W/munge/munge.key" --socket "$W/munge/munge.sock" \
    --pid-file "$W/munge/munged.pid" --log-file "$W/log/munged.log" --seed-file "$W/munge/munge.seed" \
    >"$W/log/munged.out" 2>&1 &
  echo $! >"$W/pid/munged"
  local end=$((SECONDS + 15))
  until munge -S "$W/munge/munge.sock" -n 2>/dev/null | unmunge -S "$W/munge/munge.sock" >/dev/null 2>&1; do
    [ $SECONDS -lt $end ] || { _log "munged did not come up"; cat "$W/log/munged.log" "$W/log/munged.out" >&2 || true; return 1; }
    sleep 0.05
  done

  cat >"$W/etc/slurm.conf" <<CONF
ClusterName=spindle-ci
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$W/munge/munge.sock
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerParameters=batch_sched_delay=0
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$W/log/jobcomp.txt
MailProg=/bin/true
ReturnToService=2
SlurmdParameters=config_overrides
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/pid/slurmctld.pid
SlurmdPidFile=$W/pid/slurmd.pid
SlurmctldLogFile=$W/log/slurmctld.log
SlurmdLogFile=$W/log/slurmd.log
KillWait=5
MinJobAge=300
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=ci Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$W/etc/slurm.conf"

  slurmctld -D -i -f "$SLURM_CONF" >"$W/log/slurmctld.out" 2>&1 &
  echo $! >"$W/pid/slurmctld"
  end=$((SECONDS + 20))
  until timeout 3 scontrol ping 2>/dev/null | grep -q UP; do
    [ $SECONDS -lt $end ] || { _log "slurmctld did not come up"; tail -5 "$W/log/slurmctld.log" "$W/log/munged.log" >&2 || true; return 1; }
    sleep 0.1
  done

  slurmd -D -N localhost -f "$SLURM_CONF" >"$W/log/slurmd.out" 2>&1 &
  echo $! >"$W/pid/slurmd"
  end=$((SECONDS + 20))
  while [ $SECONDS -lt $end ]; do
    case "$(timeout 3 sinfo -h -N -n localhost -o %T 2>/dev/null)" in idle*|mixed*|allocated*) return 0 ;; esac
    sleep 0.1
  done
  _log "the node did not become idle"
  tail -5 "$W/log/slurmd.log" >&2 || true
  return 1
}

# Waits until job $1 has left the queue, at most $2 seconds.
slurm_wait() {
  local job="$1" limit="${2:-120}" end=$((SECONDS + ${2:-120}))
  while [ $SECONDS -lt $end ]; do
    [ -z "$(squeue -h -j "$job" -t PD,R,CF,CG,S 2>/dev/null)" ] && return 0
    sleep 0.2
  done
  _log "job $job still queued after $limit s"
  return 1
}
