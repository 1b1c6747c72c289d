#!/usr/bin/env bash
# A throw-away, single-node SLURM cluster on loopback, for testing the workflow's SLURM path.
#
#   cluster/slurm_local.sh up     [DIR]   install (if missing), configure and start; wait for an idle node
#   cluster/slurm_local.sh down   [DIR]   cancel this cluster's jobs, stop the daemons by their pid files
#   cluster/slurm_local.sh status [DIR]   show what runs
#   cluster/slurm_local.sh env    [DIR]   print the `export SLURM_CONF=...` clients need
#
# DIR (or $MPAC_SLURM_DIR, default /tmp/mpac-slurm) holds everything: munge key, socket and pid,
# slurm.conf, state, spool, pid and log files. Every command is safe to rerun.
#
# The one thing outside DIR: /etc/slurm/slurm.conf becomes a symlink to DIR/slurm.conf while the
# cluster is up (removed by `down`). Clients find the config through SLURM_CONF (`env`), but
# snakemake-executor-plugin-slurm-jobstep 0.6.1 strips every SLURM_* variable, SLURM_CONF too,
# before its srun inside the job; that srun then only finds the compiled-in default path.
# A real slurm.conf already there is never replaced: `up` stops with a message instead.
#
# Why these settings (see shared/SLURM_NOTES.md, seen working on Debian's slurm-wlm 22.05.8):
#   - proctrack/linuxproc + task/none: no cgroups, which containers often lack;
#   - select/cons_tres CR_Core: jobs share the node by core, so two 1-core jobs run at once;
#   - no accounting: there is no slurmdbd; clients must use squeue for job status (sacct is empty);
#   - SlurmdParameters=config_overrides: the node is not drained if the machine differs from
#     the CPUs/RealMemory written here.
# Needs root (slurmd runs jobs as their submitter; apt-get installs the packages).
set -euo pipefail

cmd="${1:-}"
DIR="${2:-${MPAC_SLURM_DIR:-/tmp/mpac-slurm}}"
PORT="${MPAC_SLURM_PORT:-6817}" # slurmctld; slurmd listens on PORT+1
CPUS="${MPAC_SLURM_CPUS:-2}"
MEM_MB="${MPAC_SLURM_MEM_MB:-8000}"
HOST="$(hostname -s)"

CONF="$DIR/slurm.conf"
ETC_CONF=/etc/slurm/slurm.conf
MUNGE_DIR="$DIR/munge"
MUNGE_SOCKET="$MUNGE_DIR/munge.socket"
export SLURM_CONF="$CONF"

log() { echo "slurm_local: $*" >&2; }

# True when the pid file names a live process.
alive() { [[ -s "$1" ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

install_packages() {
  if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null; then
    return
  fi
  log "installing slurm-wlm and munge (about a minute)"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
}

write_config() {
  mkdir -p "$DIR"/{state,spool,log} "$MUNGE_DIR"
  # munged runs as the `munge` user and refuses paths others can write; it must also be able to
  # reach its folder, so the scratch folder is opened for traversal (mkdtemp makes it 0700).
  chmod 755 "$DIR"
  chown munge:munge "$MUNGE_DIR"
  chmod 700 "$MUNGE_DIR"
  if [[ ! -s "$MUNGE_DIR/munge.key" ]]; then
    # A fresh random key for this cluster only; never the machine's /etc/munge key.
    dd if=/dev/urandom of="$MUNGE_DIR/munge.key" bs=1024 count=1 status=none
  fi
  chown munge:munge "$MUNGE_DIR/munge.key"
  chmod 400 "$MUNGE_DIR/munge.key"

  # Rewritten on every `up` (same content for the same settings), so a rerun repairs a bad file.
  cat >"$CONF" <<EOF
# Written by cluster/slurm_local.sh; single node on loopback.
ClusterName=mpaclocal
SlurmctldHost=${HOST}(127.0.0.1)
SlurmctldPort=${PORT}
SlurmdPort=$((PORT + 1))
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=${MUNGE_SOCKET}
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MailProg=/bin/true
ReturnToService=2
# squeue keeps finished jobs this long; the Snakemake plugin's squeue status needs >= 120 s.
MinJobAge=300
SlurmdParameters=config_overrides
StateSaveLocation=${DIR}/state
SlurmdSpoolDir=${DIR}/spool
SlurmctldPidFile=${DIR}/slurmctld.pid
SlurmdPidFile=${DIR}/slurmd.pid
SlurmctldLogFile=${DIR}/log/slurmctld.log
SlurmdLogFile=${DIR}/log/slurmd.log
NodeName=${HOST} NodeAddr=127.0.0.1 CPUs=${CPUS} RealMemory=${MEM_MB} State=UNKNOWN
PartitionName=local Nodes=${HOST} Default=YES MaxTime=INFINITE State=UP
EOF
  echo "export SLURM_CONF=$CONF" >"$DIR/env"
  link_etc_conf
}

link_etc_conf() {
  if [[ -e "$ETC_CONF" || -L "$ETC_CONF" ]] && [[ "$(readlink "$ETC_CONF")" != "$CONF" ]]; then
    if [[ ! -L "$ETC_CONF" ]]; then
      log "$ETC_CONF is a real SLURM config; not replacing it. Stop that installation first."
      exit 1
    fi
    # Another scratch cluster's link: only take it over once that cluster is down.
    local other_dir
    other_dir="$(dirname "$(readlink "$ETC_CONF")")"
    if alive "$other_dir/slurmctld.pid"; then
      log "$ETC_CONF links to a running cluster in $other_dir; run: $0 down $other_dir"
      exit 1
    fi
  fi
  mkdir -p "$(dirname "$ETC_CONF")"
  ln -sfn "$CONF" "$ETC_CONF"
}

start_munge() {
  if alive "$MUNGE_DIR/munged.pid"; then return; fi
  runuser -u munge -- munged --force \
    --socket="$MUNGE_SOCKET" --key-file="$MUNGE_DIR/munge.key" \
    --pid-file="$MUNGE_DIR/munged.pid" --log-file="$MUNGE_DIR/munged.log" \
    --seed-file="$MUNGE_DIR/munged.seed"
  # Prove the socket answers before SLURM depends on it.
  munge -S "$MUNGE_SOCKET" -n | unmunge -S "$MUNGE_SOCKET" >/dev/null
}

start_slurm() {
  if ! alive "$DIR/slurmctld.pid"; then slurmctld -f "$CONF"; fi
  if ! alive "$DIR/slurmd.pid"; then slurmd -f "$CONF"; fi
}

wait_idle() {
  local state=""
  for _ in $(seq 60); do
    state="$(sinfo -h -N -n "$HOST" -o %t 2>/dev/null || true)"
    case "$state" in
      idle | mix | alloc) log "node $HOST is $state (SLURM_CONF=$CONF)"; return ;;
      # A node remembered as down from an earlier run of this folder: bring it back.
      down* | drain* | drng*) scontrol update nodename="$HOST" state=resume 2>/dev/null || true ;;
    esac
    sleep 1
  done
  log "node never became idle (last state: '${state:-none}'); see $DIR/log/"
  tail -n 20 "$DIR"/log/*.log >&2 || true
  exit 1
}

stop_pid() { # pid-file name
  local f="$1" pid
  alive "$f" || { rm -f "$f"; return; }
  pid="$(cat "$f")"
  kill "$pid"
  for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$pid" 2>/dev/null; then log "$2 ($pid) ignored SIGTERM; SIGKILL"; kill -9 "$pid"; fi
  rm -f "$f"
}

down() {
  # Cancel this cluster's jobs first: with proctrack/linuxproc, job processes outlive slurmd.
  if alive "$DIR/slurmctld.pid"; then
    local ids
    ids="$(squeue -h -o %i 2>/dev/null || true)"
    if [[ -n "$ids" ]]; then
      # shellcheck disable=SC2086  # one id per word
      scancel $ids || true
      for _ in $(seq 30); do
        [[ -z "$(squeue -h -t running,completing -o %i 2>/dev/null)" ]] && break
        sleep 1
      done
    fi
  fi
  stop_pid "$DIR/slurmd.pid" slurmd
  stop_pid "$DIR/slurmctld.pid" slurmctld
  stop_pid "$MUNGE_DIR/munged.pid" munged
  if [[ -L "$ETC_CONF" && "$(readlink "$ETC_CONF")" == "$CONF" ]]; then rm -f "$ETC_CONF"; fi
  log "stopped ($DIR)"
}

case "$cmd" in
  up)
    install_packages
    write_config
    start_munge
    start_slurm
    wait_idle
    ;;
  down) down ;;
  status)
    for f in "$MUNGE_DIR/munged.pid" "$DIR/slurmctld.pid" "$DIR/slurmd.pid"; do
      if alive "$f"; then echo "$(basename "$f" .pid) running ($(cat "$f"))"; else echo "$(basename "$f" .pid) stopped"; fi
    done
    if alive "$DIR/slurmctld.pid"; then sinfo; squeue; fi
    ;;
  env) echo "export SLURM_CONF=$CONF" ;;
  *)
    echo "usage: $0 up|down|status|env [DIR]   (DIR defaults to \$MPAC_SLURM_DIR or /tmp/mpac-slurm)" >&2
    exit 2
    ;;
esac
